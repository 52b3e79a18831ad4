"""The maps of a sweep: where a model stick-slips, how badly, and what a change does.

* :func:`stability_map`: the classification over two grid parameters, one cell per point, with
  the linear (Hopf) boundary of steady slip (:func:`hybridrill.stability.hopf_boundary`) and,
  with ``metric=``, a second panel of a continuous metric (the stick fraction, the severity, ...)
  with its colour bar and unit;
* :func:`difference_map`: two sweeps over the same grid (a controller off, then on) compared:
  where the classification changes, and the change of a metric, ``b - a``, on a diverging scale.

Uses matplotlib with the non-interactive Agg backend (figures are written to files).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["CLASS_COLOURS", "METRIC_UNITS", "SweepGrid", "read_grid", "stability_map",
           "difference_map"]  # fmt: skip

CLASS_COLOURS: Mapping[str, str] = {
    "steady_slip": "#2ca02c",
    "stick_slip": "#d62728",
    "stuck": "#7f0000",
    "irregular": "#ff7f0e",
    "unfinished": "#7f7f7f",
    "not_applicable": "#c6dbef",
}
"""Colours of the run classes in stability maps."""

METRIC_UNITS: Mapping[str, str] = {
    "stick_fraction": "stick fraction (fraction of the window, 1)",
    "severity": "severity (max - min)/(2 mean) of the bit speed (1)",
    "period": "stick-slip period (s)",
    "period_cv": "period's coefficient of variation (1)",
    "n_stick_phases": "stick onsets in the window (count)",
    "bit_speed_max": "largest bit speed (rad/s)",
    "bit_speed_min": "least bit speed (rad/s)",
    "bit_speed_mean": "mean bit speed (rad/s)",
    "speed_ratio": "largest bit speed over mean surface speed (1)",
    "torque_fluctuation_T_b": "bit torque fluctuation (max - min)/|mean| (1)",
    "torque_fluctuation_u": "top-drive torque fluctuation (max - min)/|mean| (1)",
}
"""The colour-bar label, with its unit, of each metric column of a sweep
(:data:`hybridrill.sweep.METRIC_COLUMNS`); another column is labelled by its name."""


@dataclass(frozen=True)
class SweepGrid:
    """A sweep's results file on its two grid parameters.

    Attributes
    ----------
    names : (str, str)
        The grid parameters (the first on the horizontal axis).
    xs, ys : numpy.ndarray
        Their values, in order.
    rows : dict
        ``(x, y) -> row`` (the row as read).
    """

    names: tuple[str, str]
    xs: np.ndarray
    ys: np.ndarray
    rows: dict[tuple[float, float], dict[str, str]]

    def values(self, column: str) -> np.ndarray:
        """The column as numbers on the grid, shape ``(len(ys), len(xs))`` (NaN where empty
        or missing)."""
        grid = np.full((len(self.ys), len(self.xs)), np.nan)
        for (x, y), row in self.rows.items():
            text = row.get(column, "")
            if text in ("True", "False"):
                text = "1" if text == "True" else "0"
            try:
                value = float(text)
            except ValueError:
                continue
            grid[np.searchsorted(self.ys, y), np.searchsorted(self.xs, x)] = value
        return grid

    def classes(self) -> np.ndarray:
        """The classification on the grid as the index of its class in :data:`CLASS_COLOURS`
        (an unknown one as ``unfinished``; NaN where missing)."""
        names = list(CLASS_COLOURS)
        grid = np.full((len(self.ys), len(self.xs)), np.nan)
        for (x, y), row in self.rows.items():
            c = row["classification"]
            i, j = np.searchsorted(self.ys, y), np.searchsorted(self.xs, x)
            grid[i, j] = names.index(c) if c in names else names.index("unfinished")
        return grid

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """The image's extent, each point the centre of its cell."""
        dx = (self.xs[1] - self.xs[0]) / 2 if len(self.xs) > 1 else 0.5
        dy = (self.ys[1] - self.ys[0]) / 2 if len(self.ys) > 1 else 0.5
        return (self.xs[0] - dx, self.xs[-1] + dx, self.ys[0] - dy, self.ys[-1] + dy)


def read_grid(results: str | os.PathLike) -> SweepGrid:
    """A results CSV of :class:`hybridrill.sweep.Sweep` as a :class:`SweepGrid`.

    Raises
    ------
    ValueError
        If the sweep is not over two parameters.
    """
    from .sweep import read_rows

    header, rows = read_rows(results, repair=False)
    axes = header[: header.index("status")]
    if len(axes) != 2:
        raise ValueError(f"a stability map needs a sweep over two parameters, got {axes}")
    x, y = axes
    table = {(float(r[x]), float(r[y])): r for r in rows}
    xs = np.array(sorted({k[0] for k in table}))
    ys = np.array(sorted({k[1] for k in table}))
    return SweepGrid((x, y), xs, ys, table)


def _classes(ax, grid: SweepGrid) -> list:
    """The classification panel; the legend's handles."""
    names = list(CLASS_COLOURS)
    cmap = matplotlib.colors.ListedColormap([CLASS_COLOURS[c] for c in names])
    ax.imshow(grid.classes(), origin="lower", cmap=cmap, vmin=-0.5, vmax=len(names) - 0.5,
              aspect="auto", extent=grid.extent, interpolation="nearest")  # fmt: skip
    return [matplotlib.patches.Patch(color=CLASS_COLOURS[c], label=c) for c in names]


def _boundary(ax, grid: SweepGrid, model, parameters) -> list:
    """The Hopf boundary ``Omega*(y)`` over the panel, for a sweep over ``Omega`` and a weight
    on bit (else nothing); the legend's handles."""
    from .stability import hopf_boundary

    if model is None or grid.names[0] != "Omega":
        return []
    xs, ys = grid.xs, grid.ys
    wobs = np.linspace(ys[0], ys[-1], 60)
    points = []
    for w in wobs:
        omega = hopf_boundary(model.automaton, w, (max(xs[0] / 4, 1e-3), xs[-1] * 2),
                              wob_parameter=grid.names[1], parameters=parameters)  # fmt: skip
        if omega is not None:
            points.append((omega, w))
    if not points:
        return []
    ax.plot(*zip(*points), "k-", lw=2)
    return [matplotlib.lines.Line2D([], [], color="k", lw=2, label="Hopf boundary (linear)")]


def _frame(ax, grid: SweepGrid, marks) -> None:
    for x, y, label in marks:
        ax.plot(x, y, "wo", ms=7, mec="k")
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(6, 4), fontsize=8)
    left, right, bottom, top = grid.extent
    ax.set_xlim(left, right)
    ax.set_ylim(bottom, top)
    ax.set_xlabel(grid.names[0])
    ax.set_ylabel(grid.names[1])


def _metric(fig, ax, grid: SweepGrid, values, metric: str, cmap: str, centred: bool) -> None:
    """A continuous panel of ``values`` with its colour bar and unit."""
    finite = values[np.isfinite(values)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if centred:
        reach = max(abs(low), abs(high)) or 1.0
        low, high = -reach, reach
    image = ax.imshow(np.ma.masked_invalid(values), origin="lower", cmap=cmap, vmin=low,
                      vmax=high if high > low else low + 1.0, aspect="auto", extent=grid.extent,
                      interpolation="nearest")  # fmt: skip
    bar = fig.colorbar(image, ax=ax)
    bar.set_label(METRIC_UNITS.get(metric, metric), fontsize=8)


def stability_map(
    results: str | os.PathLike,
    path: str | os.PathLike,
    *,
    model=None,
    parameters: Mapping[str, float] | None = None,
    boundary: bool = True,
    marks: Sequence[tuple[float, float, str]] = (),
    title: str = "",
    metric: str | None = None,
) -> None:
    """Draw the classification of a sweep over its two grid parameters, with the linear
    (Hopf) boundary of steady slip over it, and optionally a panel of a metric.

    Parameters
    ----------
    results : path-like
        A results CSV of :class:`hybridrill.sweep.Sweep` with two grid parameters (the first
        on the horizontal axis).
    path : path-like
        The PNG to write.
    model : Model, optional
        The swept model; with it, and axes ``Omega`` and a weight on bit, the boundary
        ``Omega*(Wob)`` of :func:`hybridrill.stability.hopf_boundary` is drawn (steady slip is
        linearly unstable to its left).
    parameters : mapping, optional
        The parameters the sweep fixed (``--set``), for the boundary.
    marks : sequence of (x, y, label)
        Points to mark (e.g. the paper's cases).
    metric : str, optional
        A column of the results (``stick_fraction``, ``severity``, ...) drawn in a second
        panel, with a colour bar labelled with its unit (:data:`METRIC_UNITS`); empty cells
        (a run without the metric) are left blank.

    Raises
    ------
    ValueError
        If the sweep is not over two parameters, or has no column ``metric``.
    """
    grid = read_grid(results)
    if metric is not None:
        _known(grid, metric)
    panels = 1 if metric is None else 2
    fig, axes = plt.subplots(1, panels, figsize=(8.5 if panels == 1 else 14.0, 5.2),
                             squeeze=False)  # fmt: skip
    ax = axes[0, 0]
    handles = _classes(ax, grid)
    if boundary:
        handles += _boundary(ax, grid, model, parameters)
    _frame(ax, grid, marks)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    x, y = grid.names
    ax.set_title(title or f"classification over {x} x {y} ({len(grid.rows)} runs from rest)")
    if metric is not None:
        ax = axes[0, 1]
        _metric(fig, ax, grid, grid.values(metric), metric, "viridis", centred=False)
        if boundary:
            _boundary(ax, grid, model, parameters)
        _frame(ax, grid, marks)
        ax.set_title(metric, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _known(grid: SweepGrid, metric: str) -> None:
    some = next(iter(grid.rows.values()), {})
    if metric not in some:
        columns = ", ".join(k for k in some if k not in grid.names)
        raise ValueError(f"the results have no column {metric!r}; they have: {columns}")


def difference_map(
    before: str | os.PathLike,
    after: str | os.PathLike,
    path: str | os.PathLike,
    *,
    metric: str = "stick_fraction",
    labels: tuple[str, str] = ("a", "b"),
    model=None,
    parameters: Mapping[str, float] | None = None,
) -> dict[str, int]:
    """Draw two sweeps over the same grid compared: where the classification changes from
    ``before`` to ``after``, and ``after - before`` of ``metric`` (a diverging scale centred on
    zero, blue where it falls), each panel with the Hopf boundary of ``model`` at
    ``parameters``.

    Parameters
    ----------
    before, after : path-like
        Results CSVs of two sweeps over the same two grid parameters and values (a controller
        off, then on: ``--set Kw=0.1``).
    path : path-like
        The PNG to write.
    metric : str
        The column compared (default ``stick_fraction``).
    labels : (str, str)
        What the two sweeps are (``("off", "on")``), for the titles.
    model, parameters : optional
        As for :func:`stability_map` (the command line passes this sweep's ``--set``).

    Returns
    -------
    dict
        ``{"points": n, "changed": n, "a -> b": n, ...}``: how many points changed class,
        and how.

    Raises
    ------
    ValueError
        If the sweeps are not over the same grid, or lack the metric.
    """
    a, b = read_grid(before), read_grid(after)
    if a.names != b.names or a.rows.keys() != b.rows.keys():
        raise ValueError(f"{before} and {after} are not sweeps over the same grid")
    _known(a, metric)
    _known(b, metric)
    names = list(CLASS_COLOURS)
    ca, cb = a.classes(), b.classes()
    changed = np.isfinite(ca) & np.isfinite(cb) & (ca != cb)
    counts: dict[str, int] = {"points": int(np.isfinite(ca).sum()), "changed": int(changed.sum())}
    for i, j in zip(*np.nonzero(changed)):
        key = f"{names[int(ca[i, j])]} -> {names[int(cb[i, j])]}"
        counts[key] = counts.get(key, 0) + 1
    fig, axes = plt.subplots(1, 2, figsize=(14.0, 5.2))
    ax = axes[0]
    shown = np.where(changed, cb, np.nan)  # the class after, where it changed
    cmap = matplotlib.colors.ListedColormap([CLASS_COLOURS[c] for c in names])
    ax.imshow(np.full_like(ca, 0.0), origin="lower", cmap="Greys", vmin=0.0, vmax=1.0,
              aspect="auto", extent=a.extent, interpolation="nearest")  # fmt: skip
    ax.imshow(np.ma.masked_invalid(shown), origin="lower", cmap=cmap, vmin=-0.5,
              vmax=len(names) - 0.5, aspect="auto", extent=a.extent,
              interpolation="nearest")  # fmt: skip
    handles = [matplotlib.patches.Patch(color=CLASS_COLOURS[c], label=f"now {c}") for c in names]
    handles += _boundary(ax, a, model, parameters)
    _frame(ax, a, ())
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    share = counts["changed"] / max(counts["points"], 1)
    ax.set_title(f"class changed from {labels[0]} to {labels[1]} at {counts['changed']} of "
                 f"{counts['points']} points ({100 * share:.0f} %; white: unchanged)",
                 fontsize=9)  # fmt: skip
    ax = axes[1]
    delta = b.values(metric) - a.values(metric)
    _metric(fig, ax, a, delta, metric, "coolwarm", centred=True)
    _boundary(ax, a, model, parameters)
    _frame(ax, a, ())
    finite = delta[np.isfinite(delta)]
    mean = float(finite.mean()) if finite.size else math.nan
    ax.set_title(f"{metric}: {labels[1]} - {labels[0]} (mean {mean:.3g})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return counts

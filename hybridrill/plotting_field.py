"""Figures of field strings: surface trends, profiles along the string, space-time maps.

Everything is drawn from the points a run stored (the solver's steps) and its mode trace, so
runs of the time-stepping solver draw as well as event-driven ones.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .analysis.field import stuck_mask  # noqa: E402
from .components.field import StringLayout  # noqa: E402
from .plotting import MODE_COLOURS  # noqa: E402
from .result import Result  # noqa: E402
from .signals import stored_rows, stored_signals  # noqa: E402

__all__ = [
    "plot_string_run",
    "plot_startup",
    "plot_profiles",
    "plot_space_time",
    "plot_stick_maps",
    "SHORT_CLASSES",
    "MAX_MAP_TIMES",
]

MAX_MAP_TIMES = 1500
"""The most times a space-time map draws (the stored points are thinned to as many)."""

RAD_S_TO_RPM = 30.0 / np.pi


def _save(fig, path: str | os.PathLike) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_startup(
    runs: Sequence[tuple[str, Result]],
    path: str | os.PathLike,
    *,
    aliases: Mapping[str, str],
    breakoff: float | None = None,
    title: str = "",
) -> None:
    """The start-up trends of surface torque ``tau_m`` and top-drive speed ``w_TD`` of
    several runs (``(label, result)``), one colour each; ``breakoff`` draws the break-off
    torque as a dotted line (the paper's Fig. 5)."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 5.6), sharex=True)
    for label, result in runs:
        times, values = stored_signals(result, ["tau_m", "w_TD"], None, aliases)
        (line,) = top.plot(times, values["tau_m"] / 1e3, lw=0.8, label=label)
        bottom.plot(times, values["w_TD"] * RAD_S_TO_RPM, lw=0.8, color=line.get_color())
    if breakoff is not None:
        top.axhline(breakoff / 1e3, ls=":", color="k", lw=0.8)
        top.annotate(
            "break-off torque",
            (0.01, breakoff / 1e3),
            xycoords=("axes fraction", "data"),
            va="bottom",
            fontsize=7,
        )
    top.set_ylabel("Surface torque τ_m (kN·m)")
    bottom.set_ylabel("Top-drive speed (rpm)")
    bottom.set_xlabel("Time (s)")
    top.legend(fontsize=8, loc="upper right")
    if title:
        top.set_title(title, fontsize=10)
    _save(fig, path)


def plot_string_run(model, result: Result, path: str | os.PathLike) -> None:
    """``hybridrill plot`` of a model with a ``[string]``: the surface torque, the top-drive
    and bit speeds (rpm), and the fraction of the string stuck, against time."""
    from .analysis.field import stuck_fraction

    layout = model.string
    torque = "tau_m" if "tau_m" in model.outputs else "pipe0.torque"
    lowest = layout.bottom or layout.last
    speeds = {"top drive": f"{layout.top}.omega", "bit": f"{lowest}.omega"}
    times, values = stored_signals(result, [torque, *speeds.values()], None, model.outputs)
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(8.0, 7.2), sharex=True)
    a.plot(times, values[torque] / 1e3, lw=0.8)
    a.axhline(
        layout.geometry.breakoff_torque(result.parameters.get("mu", 0.0)) / 1e3,
        ls=":",
        color="k",
        lw=0.8,
        label="break-off torque ∫Fc dx",
    )
    a.set_ylabel("Surface torque (kN·m)")
    a.legend(fontsize=8, loc="upper right")
    for label, name in speeds.items():
        b.plot(times, values[name] * RAD_S_TO_RPM, lw=0.8, label=label)
    b.set_ylabel("Speed (rpm)")
    b.legend(fontsize=8, loc="upper right")
    st, fraction = stuck_fraction(result, layout)
    c.step(np.append(st, result.t_final), np.append(fraction, fraction[-1]), where="post", lw=0.8)
    c.set_ylabel("Fraction of the string stuck")
    c.set_xlabel("Time (s)")
    c.set_xlim(result.t_start, result.t_final)
    a.set_title(
        f"{model.name}: {result.status} at t = {result.t_final:g} s, {len(layout.cells)} cells",
        fontsize=10,
    )
    _save(fig, path)


def _nearest(times: np.ndarray, wanted: float) -> int:
    return int(np.argmin(np.abs(times - wanted)))


def plot_profiles(
    result: Result,
    layout: StringLayout,
    at: Sequence[float],
    path: str | os.PathLike,
    *,
    title: str = "",
) -> None:
    """Torque and speed along the string at the stored points nearest to the times ``at``,
    the cells in ``stick`` marked (the paper's Figs. 6-7)."""
    cells = len(layout.cells)
    springs = [f"pipe{i}" for i in range(cells)]
    names = [*(f"{s}.torque" for s in springs), *(f"{c}.omega" for c in layout.cells)]
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.0, 4.2), sharey=True)
    depth_springs = np.concatenate([[0.0], (layout.x[:-1] + layout.x[1:]) / 2])
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.9, len(at)))
    for when, colour in zip(at, colours):
        window = (when - 0.5, when + 0.5)
        times, values = stored_signals(result, names, window)
        if not len(times):
            continue
        k = _nearest(times, when)
        torque = np.array([values[f"{s}.torque"][k] for s in springs])
        speed = np.array([values[f"{c}.omega"][k] for c in layout.cells]) * RAD_S_TO_RPM
        stuck = stuck_mask(result, layout, times[k : k + 1])[0]
        label = f"t = {times[k]:.2f} s"
        left.plot(torque / 1e3, depth_springs, color=colour, lw=0.9, label=label)
        right.plot(speed, layout.x, color=colour, lw=0.9, label=label)
        right.plot(speed[stuck], layout.x[stuck], "o", ms=2, color=MODE_COLOURS["stick"])
    left.set_xlabel("Torque (kN·m)")
    right.set_xlabel("Speed (rpm); stuck cells ●")
    left.set_ylabel("Measured depth (m)")
    left.invert_yaxis()
    left.legend(fontsize=7, loc="lower left")
    if title:
        fig.suptitle(title, fontsize=10)
    _save(fig, path)


def plot_space_time(
    result: Result,
    layout: StringLayout,
    path: str | os.PathLike,
    *,
    window: tuple[float, float] | None = None,
    title: str = "",
) -> None:
    """The string's speed over measured depth and time, the cells in ``stick`` drawn black."""
    trajectory = result.trajectory
    times = trajectory.times
    rows = stored_rows(result, window)
    rows = rows[np.unique(times[rows], return_index=True)[1]]  # one point per time
    if len(rows) > MAX_MAP_TIMES:
        rows = rows[np.linspace(0, len(rows) - 1, MAX_MAP_TIMES).astype(np.int64)]
    t = times[rows]
    columns = np.array([result.states.index(f"{c}.omega") for c in layout.cells])
    speed = trajectory.points[np.ix_(rows, columns)] * RAD_S_TO_RPM
    stuck = stuck_mask(result, layout, t)
    fig, ax = plt.subplots(figsize=(8.0, 4.4))
    extent = (t[0], t[-1], layout.geometry.length, 0.0)
    image = ax.imshow(
        speed.T, aspect="auto", extent=extent, cmap="viridis", interpolation="nearest"
    )
    ax.imshow(
        np.where(stuck.T, 1.0, np.nan),
        aspect="auto",
        extent=extent,
        cmap="gray_r",
        vmin=0.0,
        vmax=1.0,
        interpolation="nearest",
    )
    fig.colorbar(image, ax=ax, label="Speed (rpm)")
    ax.set_xlabel("Time (s)")
    ax.set_ylabel("Measured depth (m); stuck cells black")
    if title:
        ax.set_title(title, fontsize=10)
    _save(fig, path)


SHORT_CLASSES: Mapping[str, str] = {
    "steady_slip": "–",
    "stick_slip": "SS",
    "stuck": "X",
    "irregular": "irr",
    "unfinished": "?",
    "not_applicable": "n/a",
}
"""How a map marks each class in its cells."""


def plot_stick_maps(
    maps: Sequence[tuple[str, np.ndarray, np.ndarray]],
    rpm: np.ndarray,
    f_rat: np.ndarray,
    path: str | os.PathLike,
    *,
    title: str = "",
) -> None:
    """Maps side by side, one per ``(label, classes, stick_fraction)``: the bit's stick
    fraction in colour (0: no stick-slip), each cell marked with its class
    (:data:`SHORT_CLASSES`); ``[i, j]`` is ``rpm[i]``, ``f_rat[j]``."""
    fig, axes = plt.subplots(
        1, len(maps), figsize=(4.8 * len(maps) + 1.0, 4.4), squeeze=False, layout="constrained"
    )
    image = None
    for ax, (label, classes, stuck) in zip(axes[0], maps):
        image = ax.pcolormesh(_edges(f_rat), _edges(rpm), stuck, cmap="Reds", vmin=0.0, vmax=1.0)
        for i, r in enumerate(rpm):
            for j, f in enumerate(f_rat):
                dark = np.isfinite(stuck[i, j]) and stuck[i, j] > 0.55
                ax.text(
                    f,
                    r,
                    SHORT_CLASSES.get(classes[i, j], "?"),
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if dark else "black",
                )
        ax.set_xlabel("f_rat (kinetic / static friction)")
        ax.set_ylabel("Commanded speed (rpm)")
        ax.set_title(label, fontsize=9)
    if image is not None:
        fig.colorbar(image, ax=list(axes[0]), label="Bit stick fraction")
    legend = ", ".join(f"{mark} {name}" for name, mark in SHORT_CLASSES.items())
    fig.supxlabel(legend, fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges around grid centres (for pcolormesh)."""
    c = np.asarray(centres, dtype=float)
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])

"""The reproduction of Aarsnes & Shor (2018): a 2,500 m string off bottom, every cell on the wall.

:func:`reproduce` runs the synthetic case of ``examples/aarsnes2018.toml`` (shipped as
:mod:`hybridrill.models`' ``aarsnes2018.toml``) and draws

* ``fig5_startup.png``: the start-up of surface torque and top-drive speed at 10, 20 and
  60 rpm (the paper's Fig. 5), with the break-off torque ``integral Fc dx``;
* ``fig6_7_profiles.png``: torque and speed along the string around the first break-off at
  20 rpm (Figs. 6-7), the stuck cells marked;
* ``space_time.png``: the string's speed over depth and time at 20 rpm, stuck cells black;
* ``fig9_11_trends.png``: the break-off torque against ``mu``, the torque's swing against
  ``f_rat`` with the amplitude estimate ``tau_max (1 - 2 (1 - f_rat))``, and the period
  against ``rpm`` with the spec's estimate ``t_bu + t_fp`` (Figs. 9-11);
* ``map_rpm_f_rat.png``: the ``rpm`` x ``f_rat`` classification maps of the stiff PI and of
  an impedance-matching ("soft") controller, from sweeps (``map_stiff.csv``, ``map_soft.csv``);

and writes ``aarsnes2018.md``, the table of the runs' metrics beside the paper's analytic
results. Everything it reports is measured from these runs; nothing is fitted.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from importlib import resources
from typing import Any

import numpy as np
import scipy.linalg

from .analysis import model_metrics
from .components.field import FIELD_DEFAULTS, StringLayout, lumped
from .components.well import StringGeometry
from .io.modelfile import load_model
from .model import Model
from .result import Result

__all__ = [
    "FieldRun",
    "load_field_model",
    "run_field",
    "soft_gains",
    "fundamental_period",
    "period_estimate",
    "minimum_torque_estimate",
    "reproduce",
    "T_END",
]

MODEL_FILE = "aarsnes2018.toml"
T_END = 60.0
"""The paper's runs: 60 s from rest; the metrics over their second half."""


def load_field_model(**parameters: float) -> Model:
    """The synthetic case (``examples/aarsnes2018.toml``), built with ``parameters``."""
    path = resources.files("hybridrill.models").joinpath(MODEL_FILE)
    with resources.as_file(path) as file:
        return load_model(file, parameters=parameters)


@dataclass(frozen=True)
class FieldRun:
    """One run of the synthetic case."""

    label: str
    parameters: Mapping[str, float]
    model: Model
    result: Result
    metrics: Mapping[str, Any]


def run_field(
    label: str, structure: Mapping[str, float], t_end: float = T_END, **parameters: float
) -> FieldRun:
    """Run the synthetic case with ``structure`` (``cells``, ``MD``) and ``parameters`` for
    ``t_end`` from rest; its metrics over the second half."""
    model = load_field_model(**structure)
    result = model.simulate(parameters=parameters, t_end=t_end)
    metrics = model_metrics(model, result, (t_end / 2, t_end))
    return FieldRun(label, parameters, model, result, metrics)


def soft_gains(geometry: StringGeometry) -> dict[str, float]:
    """The impedance-matching ("soft") speed controller: ``kp`` the characteristic impedance
    ``Z = J sqrt(G rho)`` of the top section (498 N m s/rad for the synthetic pipe), and an
    integral gain ``ki = Z * 1 rad/s`` that restores the mean speed below the string's first
    natural frequency (1.42 rad/s here) without stiffening the top against its waves."""
    z = geometry.sections[0].impedance
    return {"kp": z, "ki": z * 1.0}


def fundamental_period(geometry: StringGeometry, cells: int = 1000) -> float:
    """The string's first natural period with its top held still (a stiff top drive) and its
    bottom free: from the eigenvalues of the lumped chain (independently of the simulator)."""
    parts = lumped(geometry, cells)
    k, J = parts["k"], parts["J"]
    stiffness = np.diag(np.append(k[1:], 0.0) + k) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    lowest = scipy.linalg.eigh(stiffness, np.diag(J), eigvals_only=True, subset_by_index=[0, 0])
    return float(2 * np.pi / np.sqrt(lowest[0]))


def period_estimate(geometry: StringGeometry, mu: float, f_rat: float, rpm: float) -> float:
    """The spec's period estimate ``t_bu + t_fp``: the build-up time ``Delta phi(0)/w_TD``,
    ``Delta phi(0) = 2 (1 - f_rat) integral_0^L tau_max(x)/(J G) dx`` with ``tau_max(x) =
    integral_x^L Fc``, plus :func:`fundamental_period`."""
    xs = np.linspace(0.0, geometry.length, 4001)
    tau = np.array([mu * geometry.friction(x, geometry.length) for x in xs])
    compliance = np.gradient([geometry.compliance(0.0, x) for x in xs], xs)
    twist = 2.0 * (1.0 - f_rat) * float(np.trapezoid(tau * compliance, xs))
    return twist / (rpm * np.pi / 30.0) + fundamental_period(geometry)


def minimum_torque_estimate(geometry: StringGeometry, mu: float, f_rat: float) -> float:
    """``tau_max (1 - 2 (1 - f_rat))``: where the surface torque swings down to."""
    return geometry.breakoff_torque(mu) * (1.0 - 2.0 * (1.0 - f_rat))


def _map(
    path: str, out: str, grids, fixed: Mapping[str, float], jobs: int, progress, t_end: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Run (or resume) the sweep of ``grids`` into ``out``; the axes' values, each point's
    class and the bit's stick fraction there."""
    from .sweep import Grid, Sweep, read_rows

    axes = [Grid(n, tuple(v)) for n, v in grids]
    sweep = Sweep(path, axes, out, fixed=dict(fixed), t_end=t_end, window=(t_end / 2, t_end))
    total = len(sweep.points())
    sweep.run(
        jobs,
        None,
        lambda done, _: progress(f"  map point {done} of {total}") if done % 6 == 0 else None,
    )
    _, rows = read_rows(out)
    (n0, v0), (n1, v1) = grids
    classes = np.full((len(v0), len(v1)), "unfinished", dtype=object)
    stuck = np.full((len(v0), len(v1)), np.nan)
    for row in rows:
        i, j = v0.index(float(row[n0])), v1.index(float(row[n1]))
        classes[i, j] = row.get("classification") or "unfinished"
        if row.get("stick_fraction"):
            stuck[i, j] = float(row["stick_fraction"])
    return np.array(v0), np.array(v1), classes, stuck


def reproduce(
    out: str = "figures/aarsnes2018",
    progress: Callable[[str], None] = print,
    *,
    cells: int = 1000,
    trend_cells: int = 500,
    map_cells: int = 200,
    map_rpm: Sequence[float] = (10.0, 20.0, 30.0, 40.0, 50.0, 60.0),
    map_f_rat: Sequence[float] = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0),
    jobs: int = 2,
    t_end: float = T_END,
) -> dict[str, FieldRun]:
    """Run the synthetic case, draw every figure into ``out`` and write the table.

    Parameters
    ----------
    out : str
    progress : callable
        Called with a line of text as each run ends.
    cells, trend_cells, map_cells : int
        Cells of the start-up runs (the figures), of the trends and of the maps' points.
    map_rpm, map_f_rat : sequence of float
        The maps' grid.
    jobs : int
        Worker processes of the maps' sweeps.
    t_end : float
        Every run's length (the metrics over its second half): the paper's 60 s.

    Returns
    -------
    dict of str to FieldRun
    """
    from .plotting_field import plot_profiles, plot_space_time, plot_startup, plot_stick_maps

    os.makedirs(out, exist_ok=True)
    runs: dict[str, FieldRun] = {}
    done: dict[tuple, FieldRun] = {}  # a setting that two figures share runs once

    def run(label: str, structure, **parameters) -> FieldRun:
        key = (
            tuple(sorted(structure.items())),
            tuple(sorted({**FIELD_DEFAULTS, **parameters}.items())),
        )
        if key in done:
            runs[label] = replace(done[key], label=label)
            return runs[label]
        runs[label] = done[key] = r = run_field(label, structure, t_end, **parameters)
        m = r.metrics
        progress(
            f"{label}: {r.result.status}, simulated in {r.result.timing['simulate_s']:.1f} s; "
            f"torque {m.get('torque_min', float('nan')):.0f} to "
            f"{m.get('torque_max', float('nan')):.0f} N m, {m.get('classification')}"
        )
        return r

    for rpm in (10.0, 20.0, 60.0):
        run(f"{rpm:g} rpm", {"cells": cells}, rpm=rpm)
    base = runs["20 rpm"]
    layout: StringLayout = base.model.string  # type: ignore[assignment]
    geometry = layout.geometry
    tau_max = geometry.breakoff_torque(FIELD_DEFAULTS["mu"])
    aliases = base.model.outputs
    figures = {
        "startup": os.path.join(out, "fig5_startup.png"),
        "profiles": os.path.join(out, "fig6_7_profiles.png"),
        "space_time": os.path.join(out, "space_time.png"),
        "trends": os.path.join(out, "fig9_11_trends.png"),
        "map": os.path.join(out, "map_rpm_f_rat.png"),
    }
    plot_startup(
        [(r.label, r.result) for r in runs.values()],
        figures["startup"],
        aliases=aliases,
        breakoff=tau_max,
        title=f"Start-up from rest, {cells} cells (Aarsnes & Shor 2018, Fig. 5)",
    )
    free = base.metrics.get("breakoff_time") or 8.0
    at = [free * 0.5, free, free + 0.5, free + 1.5, free + 3.0]
    plot_profiles(
        base.result,
        layout,
        at,
        figures["profiles"],
        title="Along the string at 20 rpm, around the first break-off (Figs. 6-7)",
    )
    plot_space_time(
        base.result,
        layout,
        figures["space_time"],
        window=(0.0, t_end),
        title="Speed along the string at 20 rpm; stuck cells black",
    )
    progress("wrote " + ", ".join(figures[k] for k in ("startup", "profiles", "space_time")))

    trend = {"cells": trend_cells}
    for mu in (0.2, 0.3, 0.4):
        run(f"mu {mu:g}", trend, rpm=20.0, mu=mu)
    for f_rat in (0.5, 0.6, 0.7, 0.8, 0.9, 1.0):
        run(f"f_rat {f_rat:g}", trend, rpm=20.0, f_rat=f_rat)
    for rpm in (10.0, 20.0, 40.0, 60.0):
        run(f"rpm {rpm:g} ({trend_cells} cells)", trend, rpm=rpm)
    _plot_trends(runs, geometry, figures["trends"], trend_cells, t_end)
    progress(f"wrote {figures['trends']}")

    path = str(resources.files("hybridrill.models").joinpath(MODEL_FILE))
    grids = [("rpm", list(map_rpm)), ("f_rat", list(map_f_rat))]
    maps = []
    soft = soft_gains(geometry)
    for label, file, fixed in (
        ("stiff PI (kp 38e3, ki 100e3)", "map_stiff.csv", {"cells": map_cells}),
        (
            f"soft: kp = Z = {soft['kp']:.0f}, ki = {soft['ki']:.0f}",
            "map_soft.csv",
            {"cells": map_cells, **soft},
        ),
    ):
        csv_path = os.path.join(out, file)
        progress(f"map of the {label} controller, {len(map_rpm) * len(map_f_rat)} points")
        rpm_values, f_values, classes, stuck = _map(
            path, csv_path, grids, fixed, jobs, progress, t_end
        )
        maps.append((label, classes, stuck))
    plot_stick_maps(
        maps,
        rpm_values,
        f_values,
        figures["map"],
        title=f"Stick-slip of the string off bottom ({map_cells} cells, window "
        f"{t_end / 2:g}-{t_end:g} s)",
    )
    progress(f"wrote {figures['map']}")
    table = _write_table(
        runs, geometry, os.path.join(out, "aarsnes2018.md"), maps, map_rpm, map_f_rat
    )
    progress(f"wrote {table}")
    return runs


def _plot_trends(
    runs: Mapping[str, FieldRun], geometry: StringGeometry, path: str, cells: int, t_end: float
):
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(12.0, 3.8))
    mus = [0.2, 0.3, 0.4]
    a.plot(
        mus,
        [runs[f"mu {m:g}"].metrics["breakoff_torque"] / 1e3 for m in mus],
        "o",
        label="start-up peak (20 rpm)",
    )
    grid = np.linspace(0.15, 0.45, 10)
    a.plot(grid, [geometry.breakoff_torque(m) / 1e3 for m in grid], "k:", label="∫Fc dx")
    a.set_xlabel("Friction factor μ")
    a.set_ylabel("Break-off torque (kN·m)")
    a.legend(fontsize=7)
    fr = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    highs = [runs[f"f_rat {f:g}"].metrics["torque_max"] / 1e3 for f in fr]
    lows = [runs[f"f_rat {f:g}"].metrics["torque_min"] / 1e3 for f in fr]
    b.plot(fr, highs, "^", label="max")
    b.plot(fr, lows, "v", label="min")
    grid = np.linspace(0.5, 1.0, 20)
    b.plot(
        grid,
        [minimum_torque_estimate(geometry, 0.3, f) / 1e3 for f in grid],
        "k:",
        label="τ_max(1 − 2(1 − f_rat))",
    )
    b.set_xlabel("f_rat")
    b.set_ylabel(f"Surface torque, {t_end / 2:g}-{t_end:g} s (kN·m)")
    b.legend(fontsize=7)
    rpms = [10.0, 20.0, 40.0, 60.0]
    periods = [runs[f"rpm {r:g} ({cells} cells)"].metrics["period"] for r in rpms]
    c.plot(rpms, [p if p is not None else np.nan for p in periods], "o", label="measured")
    grid = np.linspace(8.0, 62.0, 30)
    c.plot(grid, [period_estimate(geometry, 0.3, 0.65, r) for r in grid], "k:", label="t_bu + t_fp")
    c.set_xlabel("Commanded speed (rpm)")
    c.set_ylabel("Period (s)")
    c.legend(fontsize=7)
    fig.suptitle(f"Trends at {cells} cells (Aarsnes & Shor 2018, Figs. 9-11)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _number(value) -> str:
    return "-" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)


def _write_table(runs, geometry, path, maps, map_rpm, map_f_rat) -> str:
    keys = (
        "torque_max",
        "torque_min",
        "torque_mean",
        "period",
        "breakoff_torque",
        "stick_fraction",
        "stuck_fraction_mean",
        "classification",
    )
    lines = [
        "# Aarsnes & Shor (2018), synthetic case: hybridrill's runs",
        "",
        f"Break-off torque `integral Fc dx` at mu = 0.3: {geometry.breakoff_torque(0.3):.1f} N m; "
        f"minimum torque estimate `tau_max (1 - 2 (1 - f_rat))` at f_rat = 0.65: "
        f"{minimum_torque_estimate(geometry, 0.3, 0.65):.0f} N m; fundamental period with "
        f"the top held: {fundamental_period(geometry):.2f} s.",
        "",
        "| run | " + " | ".join(keys) + " | period estimate | simulate (s) |",
        "|---" * (len(keys) + 3) + "|",
    ]
    for run in runs.values():
        p = {**FIELD_DEFAULTS, **run.parameters}
        estimate = None
        if p["f_rat"] < 1:
            estimate = period_estimate(geometry, p["mu"], p["f_rat"], p["rpm"])
        cells = [_number(run.metrics.get(k)) for k in keys]
        lines.append(
            f"| {run.label} | "
            + " | ".join(cells)
            + f" | {_number(estimate)} | {run.result.timing['simulate_s']:.1f} |"
        )
    for label, classes, stuck in maps:
        lines += [
            "",
            f"## Map: {label}",
            "",
            "Each cell: the class of the run, and the bit's stick fraction over the window.",
            "",
            "| rpm \\ f_rat | " + " | ".join(f"{f:g}" for f in map_f_rat) + " |",
            "|---" * (len(map_f_rat) + 1) + "|",
        ]
        for i, rpm in enumerate(map_rpm):
            marks = [f"{c} ({f:.2f})" for c, f in zip(classes[i], stuck[i])]
            lines.append(f"| {rpm:g} | " + " | ".join(marks) + " |")
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("\n".join(lines) + "\n")
    with open(path.replace(".md", ".csv"), "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["run", *keys])
        for run in runs.values():
            writer.writerow([run.label, *(run.metrics.get(k) for k in keys)])
    return path

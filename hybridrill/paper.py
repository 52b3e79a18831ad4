"""The reproduction of Navarro-López & Suárez (2004): every case and every figure.

:data:`CASES` lists the paper's simulations (its table of results, restated in
``shared/spec/navarro2004-model.md``) with the paper's claims; :data:`FIGURES` lists its figures
and their panels. :func:`reproduce` runs every case from rest with the model files shipped in
:mod:`hybridrill.models` (the same files as ``examples/navarro2004*.toml``), draws every figure
with the bit's stick, transition and slip shaded, and writes a table (Markdown and CSV) of each
case: the paper's claim, hybridrill's classification and metrics, and whether they agree.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from .analysis import component_phases, model_metrics
from .io.modelfile import load_model
from .model import Model
from .plotting import Panel, plot_panels
from .result import Result
from .signals import signals
from .units import signal_units

__all__ = ["Case", "Figure", "CASES", "FIGURES", "CaseResult", "reproduce", "load_paper_model"]

SECTION_II = "navarro2004.toml"
SECTION_III = "navarro2004_harmonic.toml"


@dataclass(frozen=True)
class Case:
    """One simulation of the paper.

    Attributes
    ----------
    name : str
        The first figure that shows it (``"3.2"``).
    figures : str
        All the figures that show it.
    model : str
        The model file (in :mod:`hybridrill.models`).
    parameters : dict
        Parameter values set on the model file's defaults.
    setting : str
        The case in the paper's words.
    claim : str
        What the paper reports.
    stick_slip : bool
        Whether the paper reports stick-slip.
    """

    name: str
    figures: str
    model: str
    parameters: Mapping[str, float]
    setting: str
    claim: str
    stick_slip: bool


CASES: tuple[Case, ...] = (
    Case(
        "3.1",
        "3.1",
        SECTION_II,
        {"Omega": 17.0},
        "Ω = 17, Wob = 1",
        "no stick-slip (the bit settles to Ω)",
        False,
    ),
    Case(
        "3.2",
        "3.2-3.3",
        SECTION_II,
        {},
        "Ω = 16, Wob = 1",
        "stick-slip; large torque fluctuations; u oscillates",
        True,
    ),
    Case(
        "3.4",
        "3.4",
        SECTION_II,
        {"Wob0": 0.1472},
        "Ω = 16, Wob = 0.1472",
        "no stick-slip",
        False,
    ),
    Case(
        "5.1",
        "5.1-5.2",
        SECTION_II,
        {"Kw": 0.1},
        "Ω = 16, Wob0 = 1, Kw = 0.1",
        "stick-slip suppressed",
        False,
    ),
    Case(
        "5.3",
        "5.3-5.4",
        SECTION_II,
        {"ka": 0.01, "ca": 0.07},
        "Ω = 16, Wob = 1, ka = 0.01, ca = 0.07",
        "stick-slip suppressed; u and Tb smaller than with Kw",
        False,
    ),
    Case(
        "7.1",
        "7.1-7.2",
        SECTION_II,
        {"ka": 1e-5, "ca": 4e-5},
        "Ω = 16, Wob = 1, ka = 1e-5, ca = 4e-5",
        "stick-slip remains",
        True,
    ),
    Case(
        "7.3",
        "7.3-7.4",
        SECTION_II,
        {"ka": 0.01, "ca": 0.6},
        "Ω = 16, Wob = 1, ka = 0.01, ca = 0.6",
        "bit never stuck after breakaway",
        False,
    ),
    Case(
        "4.1",
        "4.1-4.2",
        SECTION_III,
        {"Omega": 5.0},
        "Section III law, Ω = 5, Wob0 = 10",
        "stick-slip, with backward bit motion at stick-to-slip",
        True,
    ),
    Case(
        "4.3",
        "4.3-4.4",
        SECTION_III,
        {"Omega": 20.0},
        "Section III law, Ω = 20, Wob0 = 10",
        "no stick-slip",
        False,
    ),
    Case(
        "6",
        "6",
        SECTION_III,
        {"Omega": 5.0, "Kw": 10.0},
        "Section III law, Ω = 5, Wob0 = 10, Kw = 10",
        "stick-slip cycles suppressed, ω_b still oscillates",
        False,
    ),
)
"""The paper's cases, as in the spec's table."""

START_UP = 2.0
"""Seconds of the start-up left out of the torque panels' y range: the PID starts saturated at
``umax`` = 20 N m (until t = 0.45 s) and its torque falls below 12 N m within 2 s, so the
range is set by what follows, not by that spike."""

SPEEDS = Panel(("omega_r", "omega_b"), "Velocity")
TORQUES = Panel(("T_b", "u"), "Control u, bit torque", settle=START_UP)
BIT_TORQUE = Panel(("T_b",), "Bit torque", settle=START_UP)
PORTRAIT = Panel(("T_b",), "T_b", against="omega_b", xlabel="ω_b")
WOB = Panel(("Wob",), "Weight on bit")


@dataclass(frozen=True)
class Figure:
    """One figure of the paper: the case it shows and its panels."""

    name: str
    case: str
    panels: tuple[Panel, ...]
    caption: str


def _with_inset(panel: Panel) -> Panel:
    return Panel(panel.signals, panel.ylabel, inset=PORTRAIT, settle=panel.settle)


FIGURES: tuple[Figure, ...] = (
    Figure("3.1", "3.1", (_with_inset(SPEEDS),), "ω_r, ω_b; T_b against ω_b inset"),
    Figure("3.2", "3.2", (SPEEDS,), "ω_r, ω_b"),
    Figure("3.3", "3.2", (BIT_TORQUE,), "T_b against time, stick-slip case"),
    Figure("3.4", "3.4", (SPEEDS,), "ω_r, ω_b"),
    Figure("4.1", "4.1", (SPEEDS,), "ω_r, ω_b"),
    Figure("4.2", "4.1", (TORQUES,), "T_b, u"),
    Figure("4.3", "4.3", (SPEEDS,), "ω_r, ω_b"),
    Figure("4.4", "4.3", (TORQUES,), "T_b, u"),
    Figure("5.1", "5.1", (SPEEDS,), "ω_r, ω_b with WOB feedback"),
    Figure("5.2", "5.1", (_with_inset(TORQUES),), "T_b, u; T_b against ω_b inset"),
    Figure("5.3", "5.3", (SPEEDS,), "ω_r, ω_b with a shock sub"),
    Figure("5.4", "5.3", (_with_inset(TORQUES),), "T_b, u; T_b against ω_b inset"),
    Figure("6", "6", (SPEEDS, TORQUES, WOB), "ω_r, ω_b; T_b, u; WOB"),
    Figure("7.1", "7.1", (SPEEDS,), "ω_r, ω_b, weak shock sub"),
    Figure("7.2", "7.1", (TORQUES,), "T_b, u"),
    Figure("7.3", "7.3", (SPEEDS,), "ω_r, ω_b, stiff damped shock sub"),
    Figure("7.4", "7.3", (TORQUES,), "T_b, u"),
)
"""The paper's figures."""


@dataclass
class CaseResult:
    """A case run by hybridrill, with its metrics and the checks of the paper's claim."""

    case: Case
    result: Result
    metrics: dict
    checks: list[tuple[str, bool]] = field(default_factory=list)

    @property
    def agrees(self) -> bool:
        """Whether hybridrill's stick-slip classification is the paper's."""
        return self.metrics.get("stick_slip") == self.case.stick_slip


def load_paper_model(name: str) -> Model:
    """A model file of the reproduction, from the installed package."""
    with resources.as_file(resources.files("hybridrill.models") / name) as path:
        return load_model(path)


def run_case(case: Case, models: dict[str, Model] | None = None) -> CaseResult:
    """Simulate one case from rest and measure it (over the second half of the run)."""
    models = {} if models is None else models
    if case.model not in models:
        models[case.model] = load_paper_model(case.model)
    model = models[case.model]
    result = model.simulate(parameters=dict(case.parameters))
    return CaseResult(case, result, model_metrics(model, result))


def _after_breakaway(run: CaseResult, name: str) -> np.ndarray:
    """``|signal|`` from the bit's first breakaway (its first slip) to the end of the run."""
    phases = component_phases(run.result.trace, "bit")
    start = next((p.t_start for p in phases if p.mode == "slip"), run.result.t_start)
    times = np.linspace(start, run.result.t_final, 20001)
    return np.abs(signals(run.result, [name], times)[name])


def _whole_run(run: CaseResult, name: str) -> np.ndarray:
    """A signal over the whole run, on a fine grid plus the solver's steps."""
    times = np.union1d(np.linspace(run.result.t_start, run.result.t_final, 40001), run.result.t)
    return signals(run.result, [name], times)[name]


def check_claims(runs: Mapping[str, CaseResult]) -> None:
    """Check the parts of the paper's claims beyond stick-slip, case by case."""
    for run in runs.values():
        run.checks.append((f"stick-slip {'yes' if run.case.stick_slip else 'no'}", run.agrees))
    r = runs["3.1"]
    omega = r.case.parameters["Omega"]
    settled = abs(r.result.final_state["bit.omega"] - omega)
    r.checks.append(
        (f"omega_b settles to Omega (|omega_b - Omega| = {settled:.1e} at the end)", settled < 1e-3)
    )
    r = runs["3.2"]
    swing_t = _swing(r, "bit.T_b")
    swing_u = _swing(r, "pid.torque")
    r.checks.append(
        (
            f"T_b swings by {swing_t:.2f} N m, u by {swing_u:.2f} N m in the second half",
            swing_t > 1.0 and swing_u > 1.0,
        )
    )
    feedback, sub = runs["5.1"], runs["5.3"]
    peaks = [
        (label, _after_breakaway(sub, name).max(), _after_breakaway(feedback, name).max())
        for label, name in (("u", "pid.torque"), ("T_b", "bit.T_b"))
    ]
    text = "; ".join(
        f"peak |{n}| after breakaway {a:.2f} with the shock sub, {b:.2f} with Kw"
        for n, a, b in peaks
    )
    sub.checks.append((text, all(a < b for _, a, b in peaks)))
    r = runs["7.3"]
    phases = component_phases(r.result.trace, "bit")
    first_slip = next((p.t_start for p in phases if p.mode == "slip"), None)
    stuck_after = [
        p.t_start
        for p in phases
        if p.mode == "stick" and first_slip is not None and p.t_start > first_slip
    ]
    r.checks.append(
        (f"stick phases after the first breakaway: {len(stuck_after)}", not stuck_after)
    )
    r = runs["4.1"]
    lowest = float(_whole_run(r, "bit.omega").min())
    r.checks.append((f"backward bit motion: min omega_b = {lowest:.3g} rad/s", lowest < 0))
    r = runs["6"]
    amplitude = r.metrics["bit_speed_max"] - r.metrics["bit_speed_min"]
    r.checks.append(
        (f"omega_b oscillates by {amplitude:.3f} rad/s in the second half", amplitude > 0)
    )


def _window_values(run: CaseResult, name: str) -> np.ndarray:
    t0, t1 = run.metrics["window"]
    times = np.linspace(t0, t1, 20001)
    return signals(run.result, [name], times)[name]


def _swing(run: CaseResult, name: str) -> float:
    values = _window_values(run, name)
    return float(values.max() - values.min())


def _number(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def write_tables(runs: Mapping[str, CaseResult], out: str) -> tuple[str, str]:
    """Write ``cases.md`` and ``cases.csv`` into ``out``; return their paths."""
    header = [
        "case",
        "figures",
        "setting",
        "paper",
        "paper_stick_slip",
        "hybridrill",
        "stick_fraction",
        "severity",
        "period",
        "bit_speed_max",
        "agree",
        "checks",
    ]
    rows = []
    for run in runs.values():
        m = run.metrics
        ours = "stick-slip" if m.get("stick_slip") else "no stick-slip"
        checks = "; ".join(f"{text} [{'agree' if ok else 'DISAGREE'}]" for text, ok in run.checks)
        rows.append(
            [
                run.case.name,
                run.case.figures,
                run.case.setting,
                run.case.claim,
                "yes" if run.case.stick_slip else "no",
                ours,
                f"{m['stick_fraction']:.3f}",
                _number(m["severity"]),
                _number(m["period"]),
                f"{m['bit_speed_max']:.2f}",
                "yes" if run.agrees else "NO",
                checks,
            ]
        )
    csv_path = os.path.join(out, "cases.csv")
    with open(csv_path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    md_path = os.path.join(out, "cases.md")
    with open(md_path, "w", encoding="utf-8") as handle:
        handle.write("# Navarro-López & Suárez (2004), reproduced by hybridrill\n\n")
        handle.write(
            "Every case from rest, 100 s; metrics over the second half of the run (50-100 s). "
            "`agree` compares the stick-slip classification; `checks` tests the rest of the "
            "paper's claim.\n\n"
        )
        handle.write("| " + " | ".join(header) + " |\n")
        handle.write("|" + "---|" * len(header) + "\n")
        for row in rows:
            handle.write("| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |\n")
    return md_path, csv_path


def reproduce(
    out: str = "figures", progress: Callable[[str], None] = print
) -> dict[str, CaseResult]:
    """Run every case, draw every figure into ``out``, and write the table of cases.

    Returns
    -------
    dict of str to CaseResult
        By case name.
    """
    os.makedirs(out, exist_ok=True)
    models: dict[str, Model] = {}
    runs: dict[str, CaseResult] = {}
    for case in CASES:
        runs[case.name] = run_case(case, models)
        m = runs[case.name].metrics
        progress(
            f"case {case.name:>4} ({case.setting}): "
            f"{'stick-slip' if m['stick_slip'] else 'no stick-slip'}, "
            f"stick fraction {m['stick_fraction']:.2f}; paper: "
            f"{'stick-slip' if case.stick_slip else 'no stick-slip'}"
        )
    check_claims(runs)
    for figure in FIGURES:
        run = runs[figure.case]
        model = models[run.case.model]
        path = os.path.join(out, f"fig{figure.name.replace('.', '_')}.png")
        title = f"Fig. {figure.name}: {run.case.setting} ({figure.caption})"
        units = signal_units(model)
        plot_panels(
            run.result, figure.panels, path, title=title, aliases=model.outputs, units=units
        )
        progress(f"wrote {path}")
    md_path, csv_path = write_tables(runs, out)
    progress(f"wrote {md_path} and {csv_path}")
    return runs

"""Analysis of runs: a component's own mode trace, and drillstring stick-slip metrics."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .result import Result
from .signals import signals
from .trace import ModeTrace

__all__ = ["Phase", "component_phases", "default_window", "drillstring_metrics"]


@dataclass(frozen=True)
class Phase:
    """A stretch of time during which one component stays in one mode."""

    mode: str
    t_start: float
    t_end: float

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


def component_phases(trace: ModeTrace, component: str) -> list[Phase]:
    """The mode trace of one component: the run's segments projected onto ``component``,
    consecutive segments in the same component mode merged, zero-duration visits dropped."""
    phases: list[Phase] = []
    for segment in trace:
        if segment.duration <= 0:
            continue
        mode = segment.label[component]
        if phases and phases[-1].mode == mode and phases[-1].t_end == segment.t_start:
            phases[-1] = Phase(mode, phases[-1].t_start, segment.t_end)
        else:
            phases.append(Phase(mode, segment.t_start, segment.t_end))
    return phases


def default_window(result: Result) -> tuple[float, float]:
    """The second half of the run."""
    return (0.5 * (result.t_start + result.t_final), result.t_final)


def drillstring_metrics(
    result: Result,
    window: tuple[float, float] | None = None,
    *,
    bit: str = "bit",
    speed: str = "omega_b",
    aliases: Mapping[str, str] | None = None,
    samples: int = 20001,
) -> dict:
    """Stick-slip metrics of a run over a time window, from the bit's mode trace and speed.

    Parameters
    ----------
    result : Result
        A run of a model with a Karnopp ``bit`` component (modes ``stick``, ``transition``,
        ``slip``), that kept its dense output.
    window : (float, float), optional
        ``(T0, T1)``; default :func:`default_window`.
    bit : str
        The bit component.
    speed : str
        The bit speed signal (a state, an output, or an alias in ``aliases``).
    aliases : mapping, optional
        The model's ``[outputs]``.
    samples : int
        Uniform samples of the window used for the speed extremes and mean (the solver's steps
        in the window are added to them).

    Returns
    -------
    dict
        ``stick_slip`` (the bit enters ``stick`` at least once in the window),
        ``stick_fraction`` (fraction of the window in ``stick``), ``bit_speed_max``,
        ``bit_speed_min``, ``bit_speed_mean``, ``severity`` (``(max - min)/(2*mean)``),
        ``period`` (mean time between stick onsets; ``None`` if fewer than two),
        ``n_stick_phases`` (stick onsets in the window), ``window``.
    """
    t0, t1 = default_window(result) if window is None else window
    t0, t1 = max(t0, result.t_start), min(t1, result.t_final)
    if not t1 > t0:
        raise ValueError(f"the window [{t0:g}, {t1:g}] holds no part of the run")
    phases = component_phases(result.trace, bit)
    onsets = [
        p.t_start
        for i, p in enumerate(phases)
        if p.mode == "stick" and i > 0 and phases[i - 1].mode != "stick" and t0 <= p.t_start <= t1
    ]
    stuck = sum(
        max(0.0, min(p.t_end, t1) - max(p.t_start, t0)) for p in phases if p.mode == "stick"
    )
    steps = result.t[(result.t >= t0) & (result.t <= t1)]
    times = np.union1d(np.linspace(t0, t1, samples), steps)
    omega = signals(result, [speed], times, aliases)[speed]
    mean = float(np.trapezoid(omega, times) / (t1 - t0))
    high, low = float(omega.max()), float(omega.min())
    return {
        "window": [float(t0), float(t1)],
        "stick_slip": bool(onsets),
        "stick_fraction": stuck / (t1 - t0),
        "bit_speed_max": high,
        "bit_speed_min": low,
        "bit_speed_mean": mean,
        "severity": (high - low) / (2 * mean) if mean != 0 else None,
        "period": float(np.mean(np.diff(onsets))) if len(onsets) >= 2 else None,
        "n_stick_phases": len(onsets),
    }


def model_metrics(model, result: Result, window: tuple[float, float] | None = None) -> dict:
    """:func:`drillstring_metrics` for a model with a ``bit`` component, else ``{}``.

    The bit speed is the model's ``omega_b`` output alias if it has one, else ``bit.omega``.
    Runs that kept no dense output, or stopped before the window, give ``{}``.
    """
    automaton = model.automaton
    if "bit" not in automaton.components or "bit.omega" not in automaton.states:
        return {}
    if not result.trajectory.pieces:
        return {}
    if any(piece.sol is None for piece in result.trajectory.pieces):
        return {}
    speed = "omega_b" if "omega_b" in model.outputs else "bit.omega"
    try:
        return drillstring_metrics(result, window, speed=speed, aliases=model.outputs)
    except ValueError:
        return {}

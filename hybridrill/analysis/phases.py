"""A component's own mode trace, and statistics of it.

A run's mode trace records the mode of every component; the *phases* of one component are the
trace projected onto it: consecutive segments in which that component stays in one mode merged,
visits of zero duration (an instantaneous cascade passing through) dropped.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Phase",
    "component_phases",
    "phases_from_segments",
    "stick_onsets",
    "trace_statistics",
]


@dataclass(frozen=True)
class Phase:
    """A stretch of time during which one component stays in one mode."""

    mode: str
    t_start: float
    t_end: float

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


def phases_from_segments(
    segments: Iterable[tuple[Mapping[str, str], float, float]], component: str
) -> list[Phase]:
    """Phases of ``component`` from ``(label, t_start, t_end)`` triples."""
    phases: list[Phase] = []
    for label, t_start, t_end in segments:
        if t_end <= t_start:
            continue
        mode = label[component]
        if phases and phases[-1].mode == mode and phases[-1].t_end == t_start:
            phases[-1] = Phase(mode, phases[-1].t_start, t_end)
        else:
            phases.append(Phase(mode, t_start, t_end))
    return phases


def component_phases(trace, component: str, stuck: Collection[str] | None = None) -> list[Phase]:
    """The phases of ``component`` in a run's :class:`~hybridrill.trace.ModeTrace` (from its
    columns: :meth:`~hybridrill.trace.ModeTrace.component`).

    Parameters
    ----------
    trace : ModeTrace
    component : str
    stuck : collection of str, optional
        The component's stuck modes: with them, each phase is ``stick`` (in one of them) or
        ``moving`` (in another mode), so that :func:`stick_onsets` and
        :func:`trace_statistics` measure sticking in any of them.
    """
    visits = trace.component(component)
    modes = visits.modes
    if stuck is not None:
        modes = ["stick" if mode in stuck else "moving" for mode in modes]
    labels = ({component: mode} for mode in modes)
    return phases_from_segments(
        zip(labels, visits.t_start.tolist(), visits.t_end.tolist()), component
    )


def stick_onsets(phases: list[Phase], stick: str = "stick") -> list[float]:
    """The times the component enters ``stick`` from another mode (not a start in it)."""
    return [
        p.t_start
        for i, p in enumerate(phases)
        if p.mode == stick and i > 0 and phases[i - 1].mode != stick
    ]


def trace_statistics(phases: list[Phase], window: tuple[float, float] | None = None) -> dict:
    """Time in each mode, dwell statistics, transition counts and stick onsets of phases.

    Parameters
    ----------
    phases : list of Phase
        One component's phases (:func:`component_phases`).
    window : (float, float), optional
        Restrict to ``[T0, T1]``: time in mode is each phase's overlap with it, transitions and
        stick onsets are those that happen in it, dwell statistics use the complete phases
        inside it.

    Returns
    -------
    dict
        ``time_in_mode`` ``{mode: time}``, ``fraction_in_mode``, ``dwell``
        ``{mode: {count, mean, min, max, std}}`` (complete phases only: the first and last
        phases of the run, cut by its start and end, are left out), ``transitions``
        ``{from: {to: count}}``, ``stick_onsets`` (times) and ``period``
        ``{mean, std, cv}`` of the intervals between stick onsets (``None`` if fewer than two).
    """
    if not phases:
        return {
            "time_in_mode": {},
            "fraction_in_mode": {},
            "dwell": {},
            "transitions": {},
            "stick_onsets": [],
            "period": None,
        }
    t0, t1 = window if window is not None else (phases[0].t_start, phases[-1].t_end)
    time_in: dict[str, float] = {}
    for p in phases:
        overlap = max(0.0, min(p.t_end, t1) - max(p.t_start, t0))
        time_in[p.mode] = time_in.get(p.mode, 0.0) + overlap
    inside = [p for p in phases[1:-1] if t0 <= p.t_start and p.t_end <= t1]
    dwell = {}
    for mode in sorted({p.mode for p in inside}):
        durations = np.array([p.duration for p in inside if p.mode == mode])
        dwell[mode] = {
            "count": int(durations.size),
            "mean": float(durations.mean()),
            "min": float(durations.min()),
            "max": float(durations.max()),
            "std": float(durations.std()),
        }
    transitions: dict[str, dict[str, int]] = {}
    for a, b in zip(phases, phases[1:]):
        if t0 <= b.t_start <= t1:
            row = transitions.setdefault(a.mode, {})
            row[b.mode] = row.get(b.mode, 0) + 1
    onsets = [t for t in stick_onsets(phases) if t0 <= t <= t1]
    period = None
    if len(onsets) >= 2:
        intervals = np.diff(onsets)
        mean = float(intervals.mean())
        period = {"mean": mean, "std": float(intervals.std()), "cv": float(intervals.std() / mean)}
    span = t1 - t0
    return {
        "time_in_mode": time_in,
        "fraction_in_mode": {m: v / span for m, v in time_in.items()} if span > 0 else {},
        "dwell": dwell,
        "transitions": transitions,
        "stick_onsets": onsets,
        "period": period,
    }

"""Metrics of a field string's run: the surface torque, the bit's sticking, how much of the
string is stuck (Aarsnes & Shor 2018).

Everything here reads the run's mode trace and the points it stored (the solver's steps), so
it works alike on the event-driven and on the time-stepping solver, with or without dense
output.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..components.field import StringLayout
from ..result import Result
from ..signals import stored_signals
from .phases import component_phases, trace_statistics
from .window import clip_window

__all__ = [
    "string_metrics",
    "stuck_fraction",
    "stuck_mask",
    "breakoff",
    "oscillation_period",
    "first_release",
    "STRING_METRICS",
    "PERIOD_HYSTERESIS",
]

STRING_METRICS = (
    "torque_max",
    "torque_min",
    "torque_mean",
    "period",
    "period_cv",
    "breakoff_torque",
    "breakoff_time",
    "stick_slip",
    "stick_fraction",
    "n_stick_phases",
    "bit_speed_max",
    "bit_speed_min",
    "bit_speed_mean",
    "severity",
    "stuck_fraction_mean",
    "stuck_fraction_max",
)
"""The keys of :func:`string_metrics` besides ``window``, in the order a sweep writes them."""

PERIOD_HYSTERESIS = 0.25
"""An oscillation's cycle begins where the signal rises through its mean plus this fraction of
its half range, having been below the mean minus as much."""


def stuck_fraction(result: Result, layout: StringLayout) -> tuple[np.ndarray, np.ndarray]:
    """The fraction of the string's cells in ``stick`` against time.

    Returns
    -------
    times, fraction : numpy.ndarray
        A step function: ``fraction[k]`` holds from ``times[k]`` to ``times[k + 1]`` (the run's
        start, then every transition of a cell).
    """
    trace = result.trace
    cells, where_stuck = _stick_modes(result, layout)
    stick = np.full(len(trace.initial), -1, dtype=np.int64)
    stick[cells] = where_stuck
    rows = trace.transition_table
    of_cells = np.isin(rows[:, 0], cells)
    source, target = rows[of_cells, 1], rows[of_cells, 3]
    where = stick[rows[of_cells, 0]]
    change = (target == where).astype(np.int64) - (source == where).astype(np.int64)
    initial = int(np.sum(trace.initial[cells] == stick[cells]))
    times = np.concatenate([[trace.t_start], trace.transition_times[of_cells]])
    counts = initial + np.concatenate([[0], np.cumsum(change)])
    return times, counts / len(layout.cells)


def _stick_modes(result: Result, layout: StringLayout) -> tuple[np.ndarray, np.ndarray]:
    """The instance of each cell in the run's layout, and the number of its mode ``stick``
    (-1 for a cell without one: a vertical stretch)."""
    naming = result.trace.naming
    index = {name: i for i, name in enumerate(naming.names)}
    cells = np.array([index[c] for c in layout.cells], dtype=np.int64)
    stick = []
    for i in cells.tolist():
        modes = [naming.mode_name(i, m) for m in range(len(naming.part(i).modes))]
        stick.append(modes.index("stick") if "stick" in modes else -1)
    return cells, np.array(stick, dtype=np.int64)


def stuck_mask(result: Result, layout: StringLayout, times: np.ndarray) -> np.ndarray:
    """Whether each cell is in ``stick`` at each of ``times`` (right-continuous): shape
    ``(len(times), cells)``."""
    cells, stick = _stick_modes(result, layout)
    return result.trace.vectors_at(np.asarray(times, dtype=float))[:, cells] == stick[None, :]


def _time_average(times: np.ndarray, values: np.ndarray, t0: float, t1: float) -> float:
    """The mean over ``[t0, t1]`` of the step function ``values`` (from ``times`` on)."""
    edges = np.clip(np.append(times, np.inf), t0, t1)
    return float(np.sum(values * np.diff(edges)) / (t1 - t0))


def breakoff(
    times: np.ndarray, torque: np.ndarray, free: float | None
) -> tuple[float, float] | None:
    """The break-off torque of a start-up from rest: ``(time, torque)`` of the largest surface
    torque before the bottom of the string breaks free (at ``free``, the first time the lowest
    cell leaves ``stick``); ``None`` if it never does."""
    if free is None:
        return None
    before = np.flatnonzero(times <= free)
    if not len(before):
        return None
    k = int(before[np.argmax(torque[before])])
    return float(times[k]), float(torque[k])


def first_release(result: Result, component: str) -> float | None:
    """The first time ``component`` leaves ``stick`` (``None`` if it never does)."""
    visits = result.trace.component(component)
    for mode, end in zip(visits.modes[:-1], visits.t_end[:-1].tolist()):
        if mode == "stick":
            return end
    return None


def oscillation_period(times: np.ndarray, values: np.ndarray) -> tuple[float, float, int] | None:
    """The mean and the coefficient of variation of the intervals between the cycles of a
    signal (each rising through its mean with the hysteresis :data:`PERIOD_HYSTERESIS`), and
    how many cycles began; ``None`` below two cycles."""
    if len(values) < 3:
        return None
    high, low = float(values.max()), float(values.min())
    mean = float(np.trapezoid(values, times) / (times[-1] - times[0]))
    band = PERIOD_HYSTERESIS * (high - low) / 2
    if not band > 0:
        return None
    starts, armed = [], False
    above, below = values > mean + band, values < mean - band
    for k in np.flatnonzero(above | below).tolist():
        if below[k]:
            armed = True
        elif armed:
            starts.append(float(times[k]))
            armed = False
    if len(starts) < 2:
        return None
    gaps = np.diff(starts)
    return float(gaps.mean()), float(gaps.std() / gaps.mean()), len(starts)


def string_metrics(
    result: Result,
    layout: StringLayout,
    window: tuple[float, float] | None = None,
    *,
    torque: str = "tau_m",
    aliases: Mapping[str, str] | None = None,
) -> dict:
    """Stick-slip metrics of a field string's run over a time window.

    Parameters
    ----------
    result : Result
    layout : StringLayout
        Where the cells are (``Model.string``).
    window : (float, float), optional
        ``(T0, T1)``; default the second half of the run.
    torque : str
        The surface torque signal (the motor torque ``tau_m`` of ``examples/aarsnes2018.toml``).
    aliases : mapping, optional
        The model's ``[outputs]``.

    Returns
    -------
    dict
        ``window``; the surface torque's ``torque_max``, ``torque_min``, ``torque_mean`` (N m)
        over the window, and the period of its cycles, ``period`` (s) and ``period_cv`` (their
        coefficient of variation; :func:`oscillation_period`, ``None`` without an
        oscillation); ``breakoff_torque`` and ``breakoff_time``, the largest torque of the
        start-up before the bottom breaks free (:func:`breakoff`, whatever the window); the
        bit's (the bottom component's, or the lowest cell's) ``stick_slip`` (it sticks in the
        window), ``stick_fraction`` and ``n_stick_phases`` (its entries into ``stick``: a cell
        in a band as wide as ``w_c`` enters it several times a cycle, so the cycles are
        counted on the torque), ``bit_speed_max``, ``bit_speed_min``, ``bit_speed_mean`` and
        ``severity`` (``(max - min)/(2 mean)``): the keys
        :func:`~hybridrill.analysis.classify` reads; ``stuck_fraction_mean`` and
        ``stuck_fraction_max``, the fraction of the cells in ``stick`` (:func:`stuck_fraction`)
        over the window.
    """
    t0, t1 = clip_window(result, window)
    lowest = layout.bottom or layout.last
    speed = f"{lowest}.omega"
    times, values = stored_signals(result, [torque, speed], None, aliases)
    inside = (times >= t0) & (times <= t1)
    if inside.sum() < 2:
        raise ValueError(f"the window [{t0:g}, {t1:g}] holds fewer than two stored points")
    tw, tau, w = times[inside], values[torque][inside], values[speed][inside]
    mean_tau = float(np.trapezoid(tau, tw) / (tw[-1] - tw[0]))
    mean_w = float(np.trapezoid(w, tw) / (tw[-1] - tw[0]))
    period = oscillation_period(tw, tau)
    first = breakoff(times, values[torque], first_release(result, lowest))
    bit = trace_statistics(component_phases(result.trace, lowest), (t0, t1))
    onsets = bit["stick_onsets"]
    st, fraction = stuck_fraction(result, layout)
    return {
        "window": [float(t0), float(t1)],
        "torque_max": float(tau.max()),
        "torque_min": float(tau.min()),
        "torque_mean": mean_tau,
        "period": period[0] if period else None,
        "period_cv": period[1] if period else None,
        "breakoff_torque": first[1] if first else None,
        "breakoff_time": first[0] if first else None,
        "stick_slip": bool(onsets),
        "stick_fraction": bit["fraction_in_mode"].get("stick", 0.0),
        "n_stick_phases": len(onsets),
        "bit_speed_max": float(w.max()),
        "bit_speed_min": float(w.min()),
        "bit_speed_mean": mean_w,
        "severity": float((w.max() - w.min()) / (2 * mean_w)) if mean_w != 0 else None,
        "stuck_fraction_mean": _time_average(st, fraction, t0, t1),
        "stuck_fraction_max": float(fraction[(st <= t1) & (np.append(st[1:], np.inf) > t0)].max()),
    }

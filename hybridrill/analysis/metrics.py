"""Drillstring stick-slip metrics of a run, and its classification."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..result import Result
from ..signals import evaluate, signals
from .field import string_metrics
from .phases import component_phases, stick_onsets, trace_statistics
from .window import clip_window, default_window

__all__ = [
    "CLASSES",
    "STEADY_SEVERITY",
    "PERIODIC_CV",
    "default_window",
    "drillstring_metrics",
    "classify",
    "model_metrics",
    "return_map",
    "Recorder",
]

CLASSES = ("steady_slip", "stick_slip", "stuck", "irregular", "unfinished")
"""The classes of a run (see :func:`classify`)."""

STEADY_SEVERITY = 0.05
"""Largest severity of a run classified ``steady_slip``."""

PERIODIC_CV = 0.05
"""Largest coefficient of variation of the stick-onset intervals of a ``stick_slip`` run."""


def _extremes_and_mean(values: np.ndarray, times: np.ndarray) -> tuple[float, float, float]:
    mean = float(np.trapezoid(values, times) / (times[-1] - times[0]))
    return float(values.max()), float(values.min()), mean


def _fluctuation(values: np.ndarray, times: np.ndarray) -> float | None:
    high, low, mean = _extremes_and_mean(values, times)
    return (high - low) / abs(mean) if mean != 0 else None


def drillstring_metrics(
    result: Result,
    window: tuple[float, float] | None = None,
    *,
    bit: str = "bit",
    speed: str = "omega_b",
    surface_speed: str | None = None,
    torques: Mapping[str, str] | None = None,
    aliases: Mapping[str, str] | None = None,
    samples: int = 20001,
) -> dict:
    """Stick-slip metrics of a run over a time window, from the bit's phases and signals.

    Parameters
    ----------
    result : Result
        A run of a model with a Karnopp ``bit`` component (modes ``stick``, ``transition``,
        ``slip``) that kept its dense output.
    window : (float, float), optional
        ``(T0, T1)``; default :func:`default_window`.
    bit : str
        The bit component.
    speed : str
        The bit speed signal (a state, an output, or an alias in ``aliases``).
    surface_speed : str, optional
        The surface (rotary table) speed, for the bit-to-surface speed ratio.
    torques : mapping, optional
        ``{name: signal}`` of torques whose fluctuation to report (``torque_fluctuation_NAME``).
    aliases : mapping, optional
        The model's ``[outputs]``.
    samples : int
        Uniform samples of the window for extremes, means and fluctuations (the solver's steps
        in the window are added to them).

    Returns
    -------
    dict
        ``window``; ``stick_slip`` (the bit enters ``stick`` at least once in the window),
        ``stick_fraction`` (fraction of the window in ``stick``), ``n_stick_phases`` (stick
        onsets in the window), ``period`` (mean time between them; ``None`` if fewer than two)
        and ``period_cv`` (their coefficient of variation); ``bit_speed_max``,
        ``bit_speed_min``, ``bit_speed_mean``, ``severity`` (``(max - min)/(2*mean)``);
        ``speed_ratio`` (``bit_speed_max`` over the mean surface speed), and
        ``torque_fluctuation_NAME`` (``(max - min)/|mean|``) for each of ``torques``.
    """
    t0, t1 = clip_window(result, window)
    steps = result.t[(result.t >= t0) & (result.t <= t1)]
    times = np.union1d(np.linspace(t0, t1, samples), steps)
    names = [speed, *([surface_speed] if surface_speed else []), *(torques or {}).values()]
    values = signals(result, list(dict.fromkeys(names)), times, aliases)
    return _metrics(result, (t0, t1), bit, times, values, speed, surface_speed, torques)


def _metrics(result, window, bit, times, values, speed, surface_speed, torques) -> dict:
    """The metrics from the bit's phases and the signals sampled over the window."""
    t0, t1 = window
    stats = trace_statistics(component_phases(result.trace, bit), (t0, t1))
    onsets = stats["stick_onsets"]
    high, low, mean = _extremes_and_mean(values[speed], times)
    metrics = {
        "window": [float(t0), float(t1)],
        "stick_slip": bool(onsets),
        "stick_fraction": stats["fraction_in_mode"].get("stick", 0.0),
        "n_stick_phases": len(onsets),
        "period": stats["period"]["mean"] if stats["period"] else None,
        "period_cv": stats["period"]["cv"] if stats["period"] else None,
        "bit_speed_max": high,
        "bit_speed_min": low,
        "bit_speed_mean": mean,
        "severity": (high - low) / (2 * mean) if mean != 0 else None,
    }
    if surface_speed:
        _, _, surface = _extremes_and_mean(values[surface_speed], times)
        metrics["speed_ratio"] = high / surface if surface != 0 else None
    for name, signal in (torques or {}).items():
        metrics[f"torque_fluctuation_{name}"] = _fluctuation(values[signal], times)
    return metrics


def classify(result: Result, metrics: Mapping) -> str:
    """The class of a run, one of :data:`CLASSES`:

    * ``unfinished``: the run stopped early (status ``zeno`` or ``failed``), or has no metrics;
    * ``stuck``: the bit is in ``stick`` for the whole window;
    * ``stick_slip``: the bit enters ``stick`` in the window, at regular intervals (coefficient
      of variation at most :data:`PERIODIC_CV`, or a single onset);
    * ``steady_slip``: the bit never sticks in the window and its speed varies by at most
      :data:`STEADY_SEVERITY` of its mean (``severity``);
    * ``irregular``: anything else (sticking at irregular intervals, or large oscillations
      without sticking).
    """
    if result.status != "completed" or not metrics:
        return "unfinished"
    if metrics["stick_fraction"] >= 1.0 - 1e-12:
        return "stuck"
    if metrics["n_stick_phases"] >= 1:
        cv = metrics["period_cv"]
        return "stick_slip" if cv is None or cv <= PERIODIC_CV else "irregular"
    if metrics["stick_fraction"] == 0.0 and metrics["severity"] is not None:
        return "steady_slip" if metrics["severity"] <= STEADY_SEVERITY else "irregular"
    return "irregular"


def _choice(model) -> tuple[str, str | None, dict[str, str]] | None:
    """The bit speed, surface speed and torques a model's metrics use (``None``: no bit)."""
    automaton = model.automaton
    if "bit" not in automaton.components or "bit.omega" not in automaton.states:
        return None
    known = {*model.outputs, *automaton.states, *automaton.output_names}

    def pick(alias: str, flat: str) -> str | None:
        return alias if alias in model.outputs else flat if flat in known else None

    torques = {n: pick(a, f) for n, a, f in (("T_b", "T_b", "bit.T_b"), ("u", "u", "pid.torque"))}
    return (
        "omega_b" if "omega_b" in model.outputs else "bit.omega",  # a state: checked above
        pick("omega_r", "table.omega"),
        {n: s for n, s in torques.items() if s is not None},
    )


def model_metrics(
    model, result: Result, window: tuple[float, float] | None = None, recorder=None
) -> dict:
    """:func:`drillstring_metrics`, the ``classification`` and the ``return_map`` for a model
    with a Karnopp ``bit`` component; :func:`~hybridrill.analysis.string_metrics` and the
    ``classification`` for a model with a ``[string]`` (its surface torque the alias
    ``tau_m``, else the torque of the string's top spring ``pipe0``); else ``{}``.

    The signals are the model's aliases ``omega_b``, ``omega_r``, ``T_b`` and ``u`` where it has
    them, else ``bit.omega``, ``table.omega``, ``bit.T_b`` and ``pid.torque`` where they exist.
    A run that kept no dense output is measured from the :class:`Recorder` that observed it
    (``{}`` without one); a window that holds no part of the run gives ``{}``.
    """
    if getattr(model, "string", None) is not None:
        return _string_metrics(model, result, window)
    choice = _choice(model)
    if choice is None:
        return {}
    speed, surface, torques = choice
    try:
        if recorder is not None:
            metrics = recorder.metrics(result)
        elif result.trajectory.interpolants is None:  # no dense output kept
            return {}
        else:
            metrics = drillstring_metrics(
                result,
                window,
                speed=speed,
                surface_speed=surface,
                torques=torques,
                aliases=model.outputs,
            )
    except ValueError:  # the window holds no part of the run
        return {}
    metrics["classification"] = classify(result, metrics)
    metrics["return_map"] = return_map(result, (metrics["window"][0], metrics["window"][1]))
    return metrics


def _string_metrics(model, result: Result, window) -> dict:
    torque = "tau_m" if "tau_m" in model.outputs else "pipe0.torque"
    try:
        metrics = string_metrics(result, model.string, window, torque=torque, aliases=model.outputs)
    except ValueError:  # the window holds no part of the run
        return {}
    metrics["classification"] = classify(result, metrics)
    return metrics


class Recorder:
    """Samples a run's signals as it goes, for the metrics of a run that keeps no trajectory.

    Pass it as ``observe=`` to :meth:`Model.simulate <hybridrill.model.Model.simulate>` (with
    ``dense=False``): it samples each segment's dense output before the simulator drops it, and
    keeps only the samples. Then ``model_metrics(model, result, recorder=recorder)`` gives the
    metrics of :func:`drillstring_metrics` from the same samples: for a run that completes, the
    same numbers; for one that stops early, over the second half of what it ran, from the
    samples it has there (the solver's steps and a uniform grid over the planned run).

    Parameters
    ----------
    model : Model
        A model with a Karnopp ``bit`` component.
    parameters : mapping, optional
        The parameter values the run uses (those passed to ``simulate``).
    t_end : float, optional
        The run's end time (default: the model's); the default window is the second half.
    window : (float, float), optional
    samples : int
        As for :func:`drillstring_metrics`.
    """

    def __init__(
        self,
        model,
        parameters=None,
        t_end: float | None = None,
        window=None,
        samples: int = 20001,
    ):
        choice = _choice(model)
        if choice is None:
            raise ValueError("a Recorder needs a model with a Karnopp bit component")
        self.speed, self.surface, self.torques = choice
        self.model = model
        self.parameters = {**model.automaton.parameters, **(parameters or {})}
        t_end = model.t_end if t_end is None else t_end
        self.window = window
        planned = window or (0.5 * (model.t_start + t_end), t_end)
        # the samples of the planned window (those of drillstring_metrics), and as many over
        # the whole run, for a run that stops early and is measured over its own second half
        self.grid = np.union1d(
            np.linspace(planned[0], planned[1], samples),
            np.linspace(model.t_start, t_end, samples),
        )
        self._samples = samples
        self.names = list(
            dict.fromkeys(
                [self.speed, *([self.surface] if self.surface else []), *self.torques.values()]
            )
        )
        self._times: list[np.ndarray] = []
        self._values: list[dict[str, np.ndarray]] = []
        self._last = None  # the last segment: its end time belongs to the next one

    def __call__(self, piece) -> None:
        if self._last is not None:
            self._sample(self._last, closed=False)
        self._last = piece

    def _sample(self, piece, closed: bool) -> None:
        a, b = piece.t_start, piece.t_end
        inside = (self.grid >= a) & ((self.grid <= b) if closed else (self.grid < b))
        steps = piece.t[(piece.t >= a) & ((piece.t <= b) if closed else (piece.t < b))]
        times = np.union1d(self.grid[inside], steps)
        if times.size == 0:
            return
        states = np.asarray(piece.sol(times)).reshape(len(self.model.automaton.states), -1)
        values = evaluate(
            self.model.automaton,
            self.parameters,
            self.names,
            times,
            states,
            [piece.mode] * len(times),
            self.model.outputs,
        )
        self._times.append(times)
        self._values.append(values)

    def metrics(self, result: Result) -> dict:
        """The metrics of the finished run ``result`` (that this recorder observed)."""
        if self._last is not None:
            self._sample(self._last, closed=True)
            self._last = None
        t0, t1 = clip_window(result, self.window)
        times = np.concatenate(self._times) if self._times else np.empty(0)
        # the samples drillstring_metrics would take: its grid over the window, and the steps
        grid = np.linspace(t0, t1, self._samples)
        keep = (times >= t0) & (times <= t1)
        keep &= np.isin(times, grid) | np.isin(times, result.t)
        if keep.sum() < 2:
            raise ValueError("the run has no samples in the window")
        values = {n: np.concatenate([v[n] for v in self._values])[keep] for n in self.names}
        return _metrics(
            result, (t0, t1), "bit", times[keep], values, self.speed, self.surface, self.torques
        )


def return_map(result: Result, window: tuple[float, float], bit: str = "bit") -> dict | None:
    """The limit-cycle return map at stick onset: the state at each stick onset in the window,
    and how much it still changes from one onset to the next (relative to its size)."""
    phases = component_phases(result.trace, bit)
    onsets = [t for t in stick_onsets(phases) if window[0] <= t <= window[1]]
    if len(onsets) < 2:
        return None
    trace = result.trace  # the visit an onset starts: the last one that starts then
    first = np.searchsorted(trace.event_times, onsets, side="right").tolist()
    points = np.array([trace[k].x_start for k in first])
    # angles grow without bound; the return map compares the other states
    keep = [i for i, name in enumerate(result.states) if not name.endswith("phi")]
    points = points[:, keep]
    changes = np.linalg.norm(np.diff(points, axis=0), axis=1) / max(
        float(np.linalg.norm(points, axis=1).max()), 1e-300
    )
    return {
        "n_points": int(len(points)),
        "last_change": float(changes[-1]),
        "converged": bool(changes[-1] < 1e-3),
    }

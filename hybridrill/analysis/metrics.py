"""Drillstring stick-slip metrics of a run, and its classification."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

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
    "stick_modes",
    "Recorder",
]

CLASSES = ("steady_slip", "stick_slip", "stuck", "irregular", "unfinished", "not_applicable")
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
    speed: str | None = "omega_b",
    stuck: Sequence[str] = ("stick",),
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
        The bit component (any component with stuck modes: ``main`` for a raw automaton).
    speed : str or None
        The bit speed signal (a state, an output, or an alias in ``aliases``); ``None``: the
        speed keys are ``None``.
    stuck : sequence of str
        The component's stuck modes: the bit is stuck while in any of them.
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
        ``window``; ``stick_slip`` (the bit enters a stuck mode at least once in the window),
        ``stick_fraction`` (fraction of the window stuck), ``n_stick_phases`` (stick
        onsets in the window), ``period`` (mean time between them; ``None`` if fewer than two)
        and ``period_cv`` (their coefficient of variation); ``bit_speed_max``,
        ``bit_speed_min``, ``bit_speed_mean``, ``severity`` (``(max - min)/(2*mean)``);
        ``speed_ratio`` (``bit_speed_max`` over the mean surface speed), and
        ``torque_fluctuation_NAME`` (``(max - min)/|mean|``) for each of ``torques``.
    """
    t0, t1 = clip_window(result, window)
    steps = result.t[(result.t >= t0) & (result.t <= t1)]
    times = np.union1d(np.linspace(t0, t1, samples), steps)
    choice = _Choice(bit, tuple(stuck), speed, surface_speed, dict(torques or {}))
    values = signals(result, choice.names, times, aliases)
    return _metrics(result, (t0, t1), choice, times, values)


@dataclass(frozen=True)
class _Choice:
    """What a model's stick-slip metrics measure: a component's stuck modes and the signals."""

    component: str
    stuck: tuple[str, ...]
    speed: str | None
    surface: str | None
    torques: dict[str, str]

    @property
    def names(self) -> list[str]:
        """The signals to sample."""
        speeds = [s for s in (self.speed, self.surface) if s]
        return list(dict.fromkeys([*speeds, *self.torques.values()]))


def _metrics(result, window, choice: _Choice, times, values) -> dict:
    """The metrics from the stuck component's phases and the signals sampled over the window."""
    t0, t1 = window
    phases = component_phases(result.trace, choice.component, choice.stuck)
    stats = trace_statistics(phases, (t0, t1))
    onsets = stats["stick_onsets"]
    high: float | None = None
    low: float | None = None
    mean: float | None = None
    severity = None
    if choice.speed is not None:
        high, low, mean = _extremes_and_mean(values[choice.speed], times)
        severity = (high - low) / (2 * mean) if mean != 0 else None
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
        "severity": severity,
    }
    if choice.surface:
        _, _, surface = _extremes_and_mean(values[choice.surface], times)
        metrics["speed_ratio"] = high / surface if surface != 0 and high is not None else None
    for name, signal in choice.torques.items():
        metrics[f"torque_fluctuation_{name}"] = _fluctuation(values[signal], times)
    return metrics


def classify(result: Result, metrics: Mapping) -> str:
    """The class of a run, one of :data:`CLASSES`:

    * ``unfinished``: the run stopped early (status ``zeno`` or ``failed``);
    * ``not_applicable``: a completed run without metrics (a model with no stuck modes, a
      window outside the run);
    * ``stuck``: the bit is in ``stick`` for the whole window;
    * ``stick_slip``: the bit enters ``stick`` in the window, at regular intervals (coefficient
      of variation at most :data:`PERIODIC_CV`, or a single onset);
    * ``steady_slip``: the bit never sticks in the window and its speed varies by at most
      :data:`STEADY_SEVERITY` of its mean (``severity``);
    * ``irregular``: anything else (sticking at irregular intervals, or large oscillations
      without sticking).
    """
    if result.status != "completed":
        return "unfinished"
    if not metrics:
        return "not_applicable"
    if metrics["stick_fraction"] >= 1.0 - 1e-12:
        return "stuck"
    if metrics["n_stick_phases"] >= 1:
        cv = metrics["period_cv"]
        return "stick_slip" if cv is None or cv <= PERIODIC_CV else "irregular"
    if metrics["stick_fraction"] == 0.0 and metrics["severity"] is not None:
        return "steady_slip" if metrics["severity"] <= STEADY_SEVERITY else "irregular"
    return "irregular"


def stick_modes(model) -> tuple[str, tuple[str, ...]] | None:
    """The component and the stuck modes a model's stick-slip metrics use.

    Parameters
    ----------
    model : Model

    Returns
    -------
    (str, tuple of str) or None
        The ``[analysis] stick_modes`` of the model file; by default, ``("bit", ("stick",))``
        for a model with a Karnopp ``bit`` component (and its state ``bit.omega``), and
        ``("main", ("stick",))`` for a raw automaton with a mode ``stick``. ``None``: the
        model has no stuck modes (its runs are classified ``not_applicable``), or it has a
        ``[string]`` (measured by :func:`~hybridrill.analysis.string_metrics`).
    """
    if getattr(model, "string", None) is not None:
        return None
    automaton, analysis = model.automaton, model.analysis
    if analysis.stick_modes is not None:
        if not analysis.stick_modes or analysis.component is None:
            return None
        return analysis.component, analysis.stick_modes
    if "bit" in automaton.components and "bit.omega" in automaton.states:
        return "bit", ("stick",)
    if automaton.components == ("main",) and "stick" in getattr(automaton, "modes", {}):
        return "main", ("stick",)
    return None


def _choice(model) -> _Choice | None:
    """The stuck modes, speed, surface speed and torques a model's metrics use (``None``:
    no stuck modes)."""
    stuck = stick_modes(model)
    if stuck is None:
        return None
    component, modes = stuck
    automaton = model.automaton
    known = {*model.outputs, *automaton.states, *automaton.output_names}

    def pick(alias: str, flat: str) -> str | None:
        return alias if alias in model.outputs else flat if flat in known else None

    own = "omega" if component == "main" else f"{component}.omega"
    speed = model.analysis.speed or pick("omega_b", own)
    torques = {n: pick(a, f) for n, a, f in (("T_b", "T_b", "bit.T_b"), ("u", "u", "pid.torque"))}
    return _Choice(
        component,
        modes,
        speed,
        pick("omega_r", "table.omega"),
        {n: s for n, s in torques.items() if s is not None},
    )


def model_metrics(
    model, result: Result, window: tuple[float, float] | None = None, recorder=None
) -> dict:
    """:func:`drillstring_metrics`, the ``classification`` and the ``return_map`` for a model
    with stuck modes (:func:`stick_modes`: a Karnopp ``bit`` component, a raw automaton's
    ``stick``, or those of its ``[analysis]`` table); :func:`~hybridrill.analysis.string_metrics`
    and the ``classification`` for a model with a ``[string]`` (its surface torque the alias
    ``tau_m``, else the torque of the string's top spring ``pipe0``); else ``{}`` (which
    :func:`classify` calls ``not_applicable``).

    The speed is ``[analysis] speed`` if the model file names one, else the alias ``omega_b``,
    else the state ``omega`` of the stuck component (``bit.omega``; ``omega`` in a raw
    automaton), else none (the speed keys are ``None``). The other signals are the model's
    aliases ``omega_r``, ``T_b`` and ``u`` where it has them, else ``table.omega``, ``bit.T_b``
    and ``pid.torque`` where they exist.
    A run that kept no dense output is measured from the :class:`Recorder` that observed it
    (``{}`` without one); a window that holds no part of the run gives ``{}``.
    """
    if getattr(model, "string", None) is not None:
        return _string_metrics(model, result, window)
    choice = _choice(model)
    if choice is None:
        return {}
    try:
        if recorder is not None:
            metrics = recorder.metrics(result)
        elif result.trajectory.interpolants is None:  # no dense output kept
            return {}
        else:
            metrics = drillstring_metrics(
                result,
                window,
                bit=choice.component,
                speed=choice.speed,
                stuck=choice.stuck,
                surface_speed=choice.surface,
                torques=choice.torques,
                aliases=model.outputs,
            )
    except ValueError:  # the window holds no part of the run
        return {}
    metrics["classification"] = classify(result, metrics)
    span = (metrics["window"][0], metrics["window"][1])
    metrics["return_map"] = return_map(result, span, choice.component, choice.stuck)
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
        A model with stuck modes (:func:`stick_modes`).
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
            raise ValueError("a Recorder needs a model with stuck modes (a Karnopp bit)")
        self.choice = choice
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
        self.names = choice.names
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
        return _metrics(result, (t0, t1), self.choice, times[keep], values)


def return_map(
    result: Result,
    window: tuple[float, float],
    bit: str = "bit",
    stuck: Sequence[str] = ("stick",),
) -> dict | None:
    """The limit-cycle return map at stick onset: the state at each stick onset (entry into
    one of the ``stuck`` modes of component ``bit``) in the window, and how much it still
    changes from one onset to the next (relative to its size)."""
    phases = component_phases(result.trace, bit, stuck)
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

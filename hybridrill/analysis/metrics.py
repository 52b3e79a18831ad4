"""Drillstring stick-slip metrics of a run, and its classification."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..batch import Batch, Measured, measure_many
from ..engine import measure as M
from ..result import Result
from .field import string_metrics
from .meter import finish, measure_piece, measure_run, meter_spec, model_struct
from .window import default_window

__all__ = [
    "CLASSES",
    "STEADY_SEVERITY",
    "PERIODIC_CV",
    "default_window",
    "drillstring_metrics",
    "classify",
    "model_metrics",
    "measure_points",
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
) -> dict:
    """Stick-slip metrics of a run over a time window, from the bit's phases and signals.

    Measured from the run's own records (:mod:`hybridrill.engine.measure`): the stuck
    phases from its transitions, the signals' extremes and time averages from its steps'
    interpolants (exact extremes, not those of a grid; exact integrals of the states).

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

    Returns
    -------
    dict
        ``window``; ``stick_slip`` (the bit enters a stuck mode at least once in the window),
        ``stick_fraction`` (fraction of the window stuck), ``n_stick_phases`` (stick
        onsets in the window), ``period`` (mean time between them; ``None`` if fewer than two)
        and ``period_cv`` (their coefficient of variation); ``bit_speed_max``,
        ``bit_speed_min`` (the supremum and infimum of the speed over the window),
        ``bit_speed_mean`` (its time average), ``severity`` (``(max - min)/(2*mean)``);
        ``speed_ratio`` (``bit_speed_max`` over the mean surface speed), and
        ``torque_fluctuation_NAME`` (``(max - min)/|mean|``) for each of ``torques``.
    """
    choice = _Choice(bit, tuple(stuck), speed, surface_speed, dict(torques or {}))
    return _metrics(measure_run(result, choice.spec(result.automaton, aliases), window), choice)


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
        """The signals to measure."""
        speeds = [s for s in (self.speed, self.surface) if s]
        return list(dict.fromkeys([*speeds, *self.torques.values()]))

    @property
    def extremes(self) -> list[bool]:
        """Whether each of :attr:`names` needs its extremes (the surface speed: its mean
        only)."""
        wanted = {self.speed, *self.torques.values()}
        return [name in wanted for name in self.names]

    def spec(self, automaton, aliases: Mapping[str, str] | None = None):
        """The meter's :class:`~hybridrill.batch.MeterSpec` of this choice."""
        return meter_spec(automaton, self.component, self.stuck, self.names, self.extremes, aliases)


def _metrics(measured: Measured, choice: _Choice) -> dict:
    """The metrics from what a meter measured (:func:`measure_run`, :func:`measure_points`):
    the one place they are made."""
    t0, t1 = measured.window
    span = t1 - t0
    raw = measured.values
    n = int(raw[M.OUT_ONSETS])
    signals = {}
    for k, name in enumerate(choice.names):
        top, bottom, integral = raw[M.OUT_SIGNALS + 3 * k : M.OUT_SIGNALS + 3 * k + 3].tolist()
        signals[name] = (top, bottom, integral / span)
    high: float | None = None
    low: float | None = None
    mean: float | None = None
    severity = None
    if choice.speed is not None:
        high, low, mean = signals[choice.speed]
        severity = (high - low) / (2 * mean) if mean != 0 else None
    metrics = {
        "window": [float(t0), float(t1)],
        "stick_slip": n > 0,
        "stick_fraction": float(raw[M.OUT_STUCK]) / span,
        "n_stick_phases": n,
        "period": float(raw[M.OUT_PERIOD]) if n >= 2 else None,
        "period_cv": float(raw[M.OUT_CV]) if n >= 2 else None,
        "bit_speed_max": high,
        "bit_speed_min": low,
        "bit_speed_mean": mean,
        "severity": severity,
    }
    if choice.surface:
        surface = signals[choice.surface][2]
        metrics["speed_ratio"] = high / surface if surface != 0 and high is not None else None
    for name, signal in choice.torques.items():
        top, bottom, average = signals[signal]
        metrics[f"torque_fluctuation_{name}"] = (
            (top - bottom) / abs(average) if average != 0 else None
        )
    return metrics


def _return_map(measured: Measured) -> dict | None:
    """The return map at stick onset from what a meter measured (see :func:`return_map`)."""
    raw = measured.values
    points = int(raw[M.OUT_POINTS])
    if points < 2:
        return None
    change = float(raw[M.OUT_CHANGE])
    return {"n_points": points, "last_change": change, "converged": change < 1e-3}


def classify(result: Result, metrics: Mapping) -> str:
    """The class of a run (see :func:`classification`)."""
    return classification(result.status, metrics)


def classification(status: str, metrics: Mapping) -> str:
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
    if status != "completed":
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
            measured = recorder.measured(result)
        elif result.trajectory.interpolants is None:  # no dense output kept
            return {}
        else:
            measured = measure_run(result, choice.spec(model.automaton, model.outputs), window)
    except ValueError:  # the window holds no part of the run
        return {}
    return _complete(_metrics(measured, choice), result.status, measured)


def _complete(metrics: dict, status: str, measured: Measured) -> dict:
    """``metrics`` with the ``classification`` and the ``return_map``."""
    metrics["classification"] = classification(status, metrics)
    metrics["return_map"] = _return_map(measured)
    return metrics


def measure_points(
    model,
    parameter_sets,
    t_end: float | None = None,
    window: tuple[float, float] | None = None,
    **settings: object,
) -> tuple[list[dict | None], Batch]:
    """:func:`model_metrics` of many points of a model with stuck modes, run and measured in
    compiled batches (:func:`hybridrill.batch.measure_many`): no trajectory or trace is made.

    Parameters
    ----------
    model : Model
        A model with stuck modes (:func:`stick_modes`), without a ``[string]``.
    parameter_sets : sequence of mapping
    t_end, window, **settings
        As for :meth:`Model.simulate <hybridrill.model.Model.simulate>` and
        :func:`model_metrics` (the compiled backend's event-driven solver).

    Returns
    -------
    metrics : list of dict or None
        Each point's metrics, the same as ``model_metrics(model, model.simulate(...),
        window)``; ``None`` for a run that stopped early (simulate it for its diagnosis).
    batch : Batch
        The runs' ends, events, steps and time.

    Raises
    ------
    ValueError
        If the model has no stuck modes or has a ``[string]``.
    ModelError
        As :func:`hybridrill.batch.measure_many`.
    """
    choice = _choice(model)
    if choice is None or getattr(model, "string", None) is not None:
        raise ValueError("measure_points needs a model with stuck modes (a Karnopp bit)")
    for point in parameter_sets:
        model._unstructural(point)
    with model._in_file():
        batch = measure_many(
            model.automaton,
            model._t_end(t_end),
            parameter_sets,
            choice.spec(model.automaton, model.outputs),
            window,
            t_start=model.t_start,
            options=model.options(**settings),
        )
    out: list[dict | None] = []
    for measured, completed in zip(batch.measured, batch.completed.tolist()):
        metrics = _complete(_metrics(measured, choice), "completed", measured)
        out.append(metrics if completed else None)
    return out, batch


def _string_metrics(model, result: Result, window) -> dict:
    torque = "tau_m" if "tau_m" in model.outputs else "pipe0.torque"
    try:
        metrics = string_metrics(result, model.string, window, torque=torque, aliases=model.outputs)
    except ValueError:  # the window holds no part of the run
        return {}
    metrics["classification"] = classify(result, metrics)
    return metrics


class Recorder:
    """Measures a run's signals as it goes, for the metrics of a run that keeps no trajectory.

    Pass it as ``observe=`` to :meth:`Model.simulate <hybridrill.model.Model.simulate>` (with
    ``dense=False``): the meter of :func:`model_metrics` reads each segment's steps and dense
    output before the simulator drops them, and keeps only its numbers. Then
    ``model_metrics(model, result, recorder=recorder)`` gives the metrics from them and from
    the run's trace: the same numbers as the dense run's. The window is ``window``, else the
    second half of the planned span (``t_start`` to ``t_end``), cut to the part of it the run
    reached (a run that stops before the window has no metrics).

    Parameters
    ----------
    model : Model
        A model with stuck modes (:func:`stick_modes`).
    parameters : mapping, optional
        The parameter values the run uses (those passed to ``simulate``).
    t_end : float, optional
        The run's end time (default: the model's).
    window : (float, float), optional
    """

    def __init__(self, model, parameters=None, t_end: float | None = None, window=None):
        choice = _choice(model)
        if choice is None:
            raise ValueError("a Recorder needs a model with stuck modes (a Karnopp bit)")
        from ..engine.layout import layout_of

        self.choice = choice
        self.model = model
        self.spec = choice.spec(model.automaton, model.outputs)
        self.layout = layout_of(model.automaton)
        values = {**model.automaton.parameters, **(parameters or {})}
        self.mo = model_struct(model.automaton, values)
        t_end = model.t_end if t_end is None else t_end
        self.window = window or (0.5 * (model.t_start + t_end), t_end)
        self.meter = None
        self.arrays: dict[str, np.ndarray] = {}

    def __call__(self, piece) -> None:
        if self.meter is None:
            self.meter, self.arrays = self._meter(piece.sol.trajectory.interpolants.coef.shape[1])
        self.arrays["m"][:] = self.layout.mode_vector(piece.mode)  # its outputs' modes
        measure_piece(self.mo, self.meter, piece)

    def _meter(self, rows: int):
        from ..batch import new_meter_of

        m0 = self.layout.mode_vector(self.model.automaton.initial_mode)
        return new_meter_of(self.layout, self.spec, self.window, m0, self.model.t_start, rows)

    def measured(self, result: Result) -> Measured:
        """What the meter measured of the finished run ``result`` (that it observed): the
        signals from the segments, the stuck phases from the run's trace."""
        t0, t1 = self.window
        t1 = min(t1, result.t_final)
        if not t1 > max(t0, result.t_start):
            raise ValueError("the run has no part of the window")
        if self.meter is None:  # no segment
            self.meter, self.arrays = self._meter(1)
        rows = self.arrays["hc"].shape[1]
        out = finish(self.mo, self.meter, result.t_final, self.spec, self.layout.n_x, rows)
        phases = measure_run(result, self.spec, (t0, t1), phases_only=True)
        out[: M.OUT_SIGNALS] = phases.values[: M.OUT_SIGNALS]
        return Measured(phases.window, out)


def return_map(
    result: Result,
    window: tuple[float, float],
    bit: str = "bit",
    stuck: Sequence[str] = ("stick",),
) -> dict | None:
    """The limit-cycle return map at stick onset: the state at each stick onset (entry into
    one of the ``stuck`` modes of component ``bit``) in the window (the state after the events
    at that instant), without the states whose name ends in ``phi`` (angles grow without
    bound); ``n_points``, ``last_change`` (the distance between the last two points over the
    largest norm of a point) and ``converged`` (``last_change < 1e-3``); ``None`` with fewer
    than two onsets."""
    spec = meter_spec(result.automaton, bit, stuck, [], [])
    return _return_map(measure_run(result, spec, window, phases_only=True))

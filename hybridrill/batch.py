"""Many points of one model, run and measured in compiled batches: only the numbers come back.

:func:`measure_many` prepares each point as :func:`hybridrill.simulate` does (its parameter
values checked, the components' constraints tested), then runs the points in batches, each
batch one call of :func:`hybridrill.engine.batch.run_batch`: the compiled event loop runs
the points one after the other on one run structure, and a meter
(:mod:`hybridrill.engine.measure`) measures each run from its records as it goes. No
trajectory, trace or :class:`~hybridrill.result.Result` is made. What the numbers mean is
:func:`hybridrill.analysis.metrics.model_metrics`'s to say (it makes the metrics of a finished
run from the same meter).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .automaton import Automaton
from .engine import dense, ready
from .engine import state as S
from .engine.layout import layout_of
from .errors import ModelError
from .interrupts import checking, requested
from .options import COMPILED_METHODS, SimulationOptions, check_span, with_settings
from .simulate import _span, _values

__all__ = ["BATCH", "MeterSpec", "Measured", "Batch", "measure_many", "new_meter_of"]

BATCH = 64
"""Points per compiled call (between two, a Ctrl-C is looked at)."""


@dataclass(frozen=True)
class MeterSpec:
    """What a meter measures, as the engine's indices.

    Attributes
    ----------
    component : int
        The instance whose stuck phases are measured.
    stuck : tuple of bool
        Per mode of that instance, whether it is stuck.
    signals : tuple of (int, int, bool)
        ``(STATE or OUTPUT, index, extremes)`` (:func:`hybridrill.engine.measure.new_meter`).
    keep : tuple of bool
        Per state, whether it is part of the return map.
    """

    component: int
    stuck: tuple[bool, ...]
    signals: tuple[tuple[int, int, bool], ...]
    keep: tuple[bool, ...]


@dataclass(frozen=True)
class Measured:
    """What a meter measured of one run: the window and the numbers of
    :func:`~hybridrill.engine.measure.meter_finish`."""

    window: tuple[float, float]
    values: np.ndarray


@dataclass(frozen=True)
class Batch:
    """The runs of :func:`measure_many`, one entry per point.

    Attributes
    ----------
    measured : list of Measured
        Each point's numbers (over the planned window cut to its run).
    completed : numpy.ndarray of bool
        Whether each run completed (else it stopped: run it with :func:`hybridrill.simulate`
        for its diagnosis).
    t_final : numpy.ndarray
    n_events, n_steps : numpy.ndarray
    seconds : float
        The wall-clock time of the runs.
    """

    measured: list[Measured]
    completed: np.ndarray
    t_final: np.ndarray
    n_events: np.ndarray
    n_steps: np.ndarray
    seconds: float


def new_meter_of(layout, spec: MeterSpec, window, m0, t_start: float, rows: int):
    """A meter of ``spec`` and its arrays by name (:func:`hybridrill.engine.measure.new_meter`)."""
    from .engine.measure import new_meter

    return new_meter(layout, spec.component, spec.stuck, spec.signals, spec.keep, window, m0,
                     t_start, rows)  # fmt: skip


def measure_many(
    automaton: Automaton,
    t_end: float,
    parameter_sets: Sequence[Mapping[str, float]],
    spec: MeterSpec,
    window: tuple[float, float] | None = None,
    *,
    t_start: float = 0.0,
    options: SimulationOptions | None = None,
    batch: int = BATCH,
    **settings: object,
) -> Batch:
    """Run one automaton for many parameter points on the compiled backend, measuring each run
    as it goes.

    Parameters
    ----------
    automaton : Automaton
    t_end : float
    parameter_sets : sequence of mapping
        The points: each the parameter values that override the defaults.
    spec : MeterSpec
        What to measure.
    window : (float, float), optional
        The window of every point (default: the second half of ``[t_start, t_end]``); a run
        that stops early is measured over the part of it that it ran.
    t_start, options, **settings
        As for :func:`hybridrill.simulate` (the backend must be ``compiled``, the solver
        event-driven); the same for every point.
    batch : int
        Points per compiled call.

    Returns
    -------
    Batch

    Raises
    ------
    ModelError
        For a bad value in any point (before any run), or settings the batch cannot run
        (another backend, time stepping, a wall-clock limit).
    hybridrill.interrupts.Interrupt
        If ``SIGINT`` or ``SIGTERM`` arrived under :func:`hybridrill.interrupts.handled`
        (looked at between two batches): no result.
    """
    import time

    from .engine.batch import run_batch
    from .engine.measure import OUT_SIGNALS

    options = with_settings(options, settings)
    t_start, t_end = _span(t_start, t_end)
    check_span(options, t_start, t_end)
    if options.backend != "compiled" or options.solver != "events":
        raise ModelError("measure_many runs the compiled backend's event-driven solver only")
    if math.isfinite(options.max_wall_s):
        raise ModelError("measure_many has no wall-clock limit per point (max_wall_s)")
    layout = layout_of(automaton)
    P = np.empty((len(parameter_sets), layout.n_p))
    for k, point in enumerate(parameter_sets):  # every point checked before any run
        values = _values(automaton.parameters, automaton.parameters, point, "parameter")
        if not automaton.constraints_hold(values):
            automaton.check_parameter_values(values)
        P[k] = layout.parameters(values)
    states = _values(automaton.states, automaton.initial_state, None, "state")
    x0 = np.array([states[s] for s in automaton.states])
    m0 = layout.mode_vector(automaton.initial_mode)
    t0, t1 = (0.5 * (t_start + t_end), t_end) if window is None else window
    t0, t1 = max(t0, t_start), min(t1, t_end)
    if not t1 > t0:
        raise ModelError(f"the window [{t0:g}, {t1:g}] holds no part of the runs")
    rows = dense.ROWS[options.method]
    sf, si = S.settings(options, t_end, COMPILED_METHODS.index(options.method), True, layout)
    si[S.SI_DENSE] = 1  # the meter reads the interpolants
    model, _ = S.model(layout, P[0] if len(P) else layout.parameters(automaton.parameters))
    fresh_model, _ = S.model(layout, P[0] if len(P) else layout.parameters(automaton.parameters))
    run, _ = S.run(layout, model, options, rows, sf, si)
    fresh, A = S.run(layout, fresh_model, options, rows, sf, si)
    A["x"][:] = x0
    A["m"][:] = m0
    A["F"][S.F_T] = t_start
    A["I"][S.I_PHASE] = S.P_ENTER
    meter, _ = new_meter_of(layout, spec, (t0, t1), m0, t_start, rows)
    n = len(P)
    out = np.empty((n, OUT_SIGNALS + 3 * len(spec.signals)))
    info = np.zeros((n, 4), dtype=np.int64)
    times = np.empty(n)
    start = time.perf_counter()
    with checking():
        for a in range(0, n, max(batch, 1)):
            b = min(a + max(batch, 1), n)
            with ready("compiled"):
                run_batch(run, fresh, fresh_model, P[a:b], meter, spec.component, m0, t_start,
                          t0, t1, out[a:b], info[a:b], times[a:b])  # fmt: skip
            if requested():  # leaving checking() raises it (hybridrill.interrupts.Interrupt)
                break
    seconds = time.perf_counter() - start
    measured = [Measured((t0, min(t1, float(times[k]))), out[k]) for k in range(n)]
    return Batch(
        measured=measured,
        completed=info[:, 0] == S.FINISHED,
        t_final=times,
        n_events=info[:, 2],
        n_steps=info[:, 3],
        seconds=seconds,
    )

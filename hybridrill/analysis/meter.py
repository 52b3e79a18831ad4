"""The meter of a model's stick-slip metrics: what it measures, and measuring a finished run.

The metrics (:mod:`hybridrill.analysis.metrics`) are made from what a meter
(:mod:`hybridrill.engine.measure`) measured, and a meter reads a run's records: those of a
finished run's columns here (:func:`measure_run`), those of runs under way in a compiled batch
(:func:`hybridrill.batch.measure_many`), those of each segment of a run that keeps no
trajectory (:class:`~hybridrill.analysis.metrics.Recorder`). One meter, on different inputs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..batch import Measured, MeterSpec, new_meter_of
from ..result import Result
from ..signals import resolve
from .window import clip_window

__all__ = [
    "meter_spec",
    "measure_run",
    "measure_piece",
    "finish",
    "model_struct",
    "segment_rows",
    "interpolant_arrays",
    "no_interpolants",
]


def meter_spec(
    automaton,
    component: str,
    stuck: Sequence[str],
    names: Sequence[str],
    extremes: Sequence[bool],
    aliases: Mapping[str, str] | None = None,
) -> MeterSpec:
    """The :class:`~hybridrill.batch.MeterSpec` of the stuck modes ``stuck`` of ``component``
    and of the signals ``names`` (states, outputs or aliases; ``extremes``: whether each
    needs its supremum and infimum) of ``automaton``."""
    from ..engine.layout import layout_of
    from ..engine.measure import OUTPUT, STATE

    layout = layout_of(automaton)
    i = list(layout.names).index(component)
    modes = layout.kernel(i).mode_names
    signals = []
    for name, wanted in zip(names, extremes):
        target = resolve(automaton, name, aliases)
        if target in automaton.states:
            signals.append((STATE, automaton.states.index(target), bool(wanted)))
        else:
            signals.append((OUTPUT, automaton.output_names.index(target), bool(wanted)))
    return MeterSpec(
        component=i,
        stuck=tuple(mode in stuck for mode in modes),
        signals=tuple(signals),
        keep=tuple(not state.endswith("phi") for state in automaton.states),
    )


def model_struct(automaton, parameters: Mapping[str, float]):
    """The engine's model structure of ``automaton`` with ``parameters`` (for its outputs)."""
    from ..engine.layout import layout_of
    from ..engine.state import model

    layout = layout_of(automaton)
    return model(layout, layout.parameters(parameters))[0]


def segment_rows(result: Result) -> np.ndarray:
    """The first step point and the first interpolant of each segment (of positive duration)
    of a run's trajectory, one row each."""
    trajectory = result.trajectory
    return np.ascontiguousarray(trajectory.segment_rows, dtype=np.int64).reshape(-1, 2)


def measure_run(
    result: Result,
    spec: MeterSpec,
    window: tuple[float, float] | None = None,
    phases_only: bool = False,
) -> Measured:
    """Measure a finished run: its records, as one chunk.

    Parameters
    ----------
    result : Result
    spec : MeterSpec
    window : (float, float), optional
        Default: the second half of the run.
    phases_only : bool
        Measure the stuck phases and the return map only (from the transitions and the step
        points: no dense output needed); the signals' numbers are then meaningless.

    Raises
    ------
    ValueError
        If the window holds no part of the run, or signals are to be measured of a run that
        kept no dense output.
    """
    from ..engine.layout import layout_of
    from ..engine.measure import OUT_SIGNALS, meter_chunk, meter_finish

    t0, t1 = clip_window(result, window)
    trajectory, trace = result.trajectory, result.trace
    layout = layout_of(result.automaton)
    iv = trajectory.interpolants
    if iv is None and spec.signals and not phases_only:
        raise ValueError("this run kept no dense output (dense=False)")
    if iv is None or phases_only:
        kinds, spans, y_old, coef = no_interpolants(layout.n_x, 1)
    else:
        kinds, spans, y_old, coef = interpolant_arrays(iv)
    mo = model_struct(result.automaton, result.parameters)
    meter, _ = new_meter_of(layout, spec, (t0, t1), trace.initial, result.t_start, coef.shape[1])
    rows = segment_rows(result)
    if len(kinds) == 0:
        rows[:, 1] = 0
    times = np.ascontiguousarray(trajectory.times, dtype=float)
    points = np.ascontiguousarray(trajectory.points, dtype=float)
    tr_t = np.ascontiguousarray(trace.transition_times, dtype=float)
    tr_i = np.ascontiguousarray(trace.transition_table, dtype=np.int64)
    meter_chunk(mo, meter, times, points, len(times), kinds, spans, y_old, coef, len(kinds), rows,
                len(rows), tr_t, tr_i, len(tr_t))  # fmt: skip
    out = np.empty(OUT_SIGNALS + 3 * len(spec.signals))
    meter_finish(mo, meter, result.t_final, kinds, spans, y_old, coef, out)
    return Measured((t0, t1), out)


def interpolant_arrays(interpolants) -> tuple[np.ndarray, ...]:
    """The columns of :class:`~hybridrill.result.Interpolants` (kinds, spans, start states,
    coefficients), contiguous, as a meter reads them."""
    return tuple(
        np.ascontiguousarray(a)
        for a in (interpolants.kinds, interpolants.spans, interpolants.y_old, interpolants.coef)
    )


def no_interpolants(n_x: int, rows: int) -> tuple[np.ndarray, ...]:
    """:func:`interpolant_arrays` of no interpolant."""
    return (
        np.empty((0, 2), dtype=np.int64),
        np.empty((0, 3)),
        np.empty((0, n_x)),
        np.empty((0, rows, n_x)),
    )


def measure_piece(mo, meter, piece) -> None:
    """Hand one segment of a run (a :class:`~hybridrill.result.Piece` with its dense output)
    to ``meter``, whose mode vector the caller has set to the segment's."""
    from ..engine.measure import meter_chunk

    kinds, spans, y_old, coef = interpolant_arrays(piece.sol.trajectory.interpolants)
    t = np.ascontiguousarray(piece.t, dtype=float)
    first = np.zeros((1, 2), dtype=np.int64)
    tr_t, tr_i = np.empty(0), np.empty((0, 6), dtype=np.int64)
    meter_chunk(mo, meter, t, np.ascontiguousarray(piece.y.T), len(t), kinds, spans, y_old, coef,
                len(kinds), first, 1, tr_t, tr_i, 0)  # fmt: skip


def finish(mo, meter, t_final: float, spec: MeterSpec, n_x: int, rows: int) -> np.ndarray:
    """The numbers of ``meter`` (:func:`~hybridrill.engine.measure.meter_finish`) at the end
    of a run at ``t_final``, whose segments it was handed one by one."""
    from ..engine.measure import OUT_SIGNALS, meter_finish

    out = np.empty(OUT_SIGNALS + 3 * len(spec.signals))
    kinds, spans, y_old, coef = no_interpolants(n_x, rows)
    meter_finish(mo, meter, t_final, kinds, spans, y_old, coef, out)
    return out

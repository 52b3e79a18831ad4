"""Many runs of one model in one compiled call, each measured as it goes
(:mod:`hybridrill.engine.measure`): only the numbers cross back into Python.

:func:`run_batch` runs the points of a batch one after the other on one run structure: before
each it puts back the run's and the model's arrays as they were before any run (copied from a
pristine run and model of the same layout, every array but the records, which the loop fills
from their counters, and the settings and tableau, which no run changes), sets the point's
parameters, calls :func:`~hybridrill.engine.loop.advance` until the run ends or stops, and
hands each call's records to the meter before emptying them. The event rules, the integrator
and the records are those of a single run: a point of a batch is the run
:func:`hybridrill.simulate` makes of it.
"""

from numba import types

from .fields import field, fields
from .jit import hot, jit
from .loop import advance
from .measure import meter_chunk, meter_finish, meter_reset
from .state import (
    F_T,
    FINISHED,
    I_CROSS,
    I_NIV,
    I_NPT,
    I_NSG,
    I_NTR,
    I_NTRX,
    I_STEPS,
    I_STOP,
    I_TRANS,
    MODEL_TYPE,
    RUN_TYPE,
    STOPPED,
)

__all__ = ["RECORDS", "FIXED", "RESTORED", "run_batch"]

RECORDS = ("tr_t", "tr_i", "tr_x", "pt_t", "pt_y", "iv_k", "iv_s", "iv_y", "iv_c", "sg")
"""The run's records: filled from their counters (``I``), never read before written."""
FIXED = ("sf", "si", "tA", "tB", "tC", "tE", "tE3", "tP", "tAx", "tCx")
"""The run's settings and tableau: the same for every point."""
MODEL_FIXED = ("inst", "usrc", "udef", "dmode", "dedge", "dsurf", "lmap", "kern", "members",
               "bounds", "evaluator")  # fmt: skip
"""The model's tables: the same for every point (``p`` is set per point)."""


def _groups(structure, skip) -> dict[tuple[str, int], str]:
    """The array fields of ``structure`` not in ``skip``, by element type and dimension, as
    the names :func:`~hybridrill.engine.fields.fields` takes."""
    groups: dict[tuple[str, int], list[str]] = {}
    for name, kind in structure.field_dict.items():
        if name in skip or not isinstance(kind, types.Array):
            continue
        groups.setdefault((str(kind.dtype), kind.ndim), []).append(name)
    return {key: " ".join(names) for key, names in groups.items()}


_RUN = _groups(RUN_TYPE, {*RECORDS, *FIXED})
_MODEL = _groups(MODEL_TYPE, {*MODEL_FIXED, "p"})
RESTORED = {"run": _RUN, "model": _MODEL}
"""The fields :func:`run_batch` puts back before each point, by structure and type."""
assert set(_RUN) == {("int64", 1), ("int64", 2), ("float64", 1), ("float64", 2)}, _RUN
assert set(_MODEL) == {("float64", 1)}, _MODEL
_RUN_I1, _RUN_I2 = _RUN["int64", 1], _RUN["int64", 2]
_RUN_F1, _RUN_F2 = _RUN["float64", 1], _RUN["float64", 2]
_MODEL_F1 = _MODEL["float64", 1]


@hot
def _copy(targets, sources):
    for k in range(len(targets)):
        targets[k][:] = sources[k]


@jit
def _restore(run, fresh, mo, fresh_mo):
    """Put back the arrays of ``run`` and its model ``mo`` from ``fresh`` and ``fresh_mo``."""
    _copy(fields(run, _RUN_I1), fields(fresh, _RUN_I1))
    _copy(fields(run, _RUN_I2), fields(fresh, _RUN_I2))
    _copy(fields(run, _RUN_F1), fields(fresh, _RUN_F1))
    _copy(fields(run, _RUN_F2), fields(fresh, _RUN_F2))
    _copy(fields(mo, _MODEL_F1), fields(fresh_mo, _MODEL_F1))


@jit
def run_batch(run, fresh, fresh_mo, P, meter, component, m0, t_start, t0, t1, out, info, times):
    """Run and measure the points of a batch.

    Parameters
    ----------
    run, fresh : Run
        The run to use, and a pristine run of the same model (its start: state, modes, time).
    fresh_mo : Model
        A pristine model of the same layout (``run``'s model's workspace is put back from it).
    P : numpy.ndarray
        The instances' parameters of each point, one row per point.
    meter : tuple
        A meter (:func:`hybridrill.engine.measure.new_meter`) of the stuck ``component``,
        over ``[t0, t1]``, from modes ``m0`` at ``t_start``.
    out : numpy.ndarray
        One row per point: what :func:`~hybridrill.engine.measure.meter_finish` writes.
    info : numpy.ndarray
        One row per point: how the run ended (``FINISHED`` or ``STOPPED``), why it stopped
        (``I_STOP``), its events (edges and crossings) and its steps.
    times : numpy.ndarray
        The time each point's run reached.
    """
    mo = run.model
    F, I = fields(run, "F I")  # noqa: E741
    p = field(mo, "p")
    pt_t, pt_y, sg, tr_t, tr_i = fields(run, "pt_t pt_y sg tr_t tr_i")
    iv_k, iv_s, iv_y, iv_c = fields(run, "iv_k iv_s iv_y iv_c")
    for k in range(P.shape[0]):
        _restore(run, fresh, mo, fresh_mo)
        p[:] = P[k]
        meter_reset(meter, component, m0, t_start, t0, t1)
        while True:
            code = advance(run)
            meter_chunk(mo, meter, pt_t, pt_y, I[I_NPT], iv_k, iv_s, iv_y, iv_c, I[I_NIV], sg,
                        I[I_NSG], tr_t, tr_i, I[I_NTR])  # fmt: skip
            I[I_NTR] = 0
            I[I_NTRX] = 0
            I[I_NPT] = 0
            I[I_NIV] = 0
            I[I_NSG] = 0
            if code == FINISHED or code == STOPPED:
                break
        meter_finish(mo, meter, F[F_T], iv_k, iv_s, iv_y, iv_c, out[k])
        info[k, 0] = code
        info[k, 1] = I[I_STOP]
        info[k, 2] = I[I_TRANS] + I[I_CROSS]
        info[k, 3] = I[I_STEPS]
        times[k] = F[F_T]

"""The state of a model and of a run, as two compiled structures of arrays.

The event loop (:mod:`hybridrill.engine.loop`) is a compiled function that stops and starts:
everything it must remember between two calls lives in the arrays of a :class:`Run`, so that
the scipy backend can integrate a segment in Python between two calls, and the compiled backend
can pause to hand over what it recorded. Both are numba ``StructRef`` types: a compiled
function takes one reference, not some seventy arrays (which numba would count references of
at every call, and which made the engine several times slower to compile).

:class:`Model` (:func:`model`) is what evaluating a model needs: the layout's tables
(:mod:`hybridrill.engine.layout`: the instances, the wiring, the definitions' tables, the
kernels' addresses and the model's fused evaluator), the instances' parameters ``p``, and the
workspace: the
inputs ``u``, outputs ``y`` and their first and second time derivatives (``ud``, ``yd``,
``udd``, ``ydd``), the state's (``xd``, ``xdd``), the raw event functions of every instance
and their rates (``raw``, ``rate``, ``rate2``), the scales of their tolerances (``size``), the
edges' conditions (``cond``), and scratch (``one``, ``after``).

:class:`Run` (:func:`run`) holds its model and

* the state ``x``, the mode of each instance ``m``, the branches ``s``, the guards not to fire
  at the next entry (``skip``, bits per instance), the branches forced at the next entry
  (``forced``, NaN for none), the surfaces the state slides along (``sliding``, their
  ``owners``), the guards that crossed at the last event and have not fired yet (``pending``,
  bits per instance);
* the scalars ``F`` (floats, indexed by the ``F_*`` constants) and ``I`` (integers, ``I_*``);
* the event-rate windows, one per instance (``wt`` times, ``ww`` what each event was, rows
  ``i*window`` on of instance ``i``; ``nrate`` the events each has counted); which instances
  the next entry enters (``entered``: all at the start, then those an event concerned) and
  the raw event functions just before the event (``prior``); the segment's event table
  ``ev`` (columns ``EV_*``) with the events' values and rates at the last two step points
  (``g0``, ``g1``, ``r0``, ``r1``); the state at the step before an event (``xp``) and at a
  root (``xr``); the sliding system (``A``, ``b``); the surfaces' jumps; the first time the
  flow was not finite (``bad``);
* the records, filled in order and emptied by the caller at every return: the transitions
  (``tr_t``; ``tr_i``: instance, source mode, edge, target mode, event number, offset of the
  local states before and after in ``tr_x``), the step points (``pt_t``, ``pt_y``), the
  steps' interpolants (``iv_k``, ``iv_s``, ``iv_y``, ``iv_c``) and the start of each segment
  (``sg``);
* the native stepper's stages and vectors (``K``, ``f``, ``f_new``, ``y_new``, ``work``,
  ``coef``, ``y_old``);
* the settings ``sf`` (``SF_*``) and ``si`` (``SI_*``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import types
from numba.experimental import structref

__all__ = ["Model", "Run", "model", "run", "settings", "group_size"]


# float scalars
F_T, F_T0, F_TPREV, F_H, F_STOP_T, F_SPAN = range(6)
N_F = 8
# integer scalars
(I_PHASE, I_STOP, I_STOP_I, I_STOP_J, I_EVENTS, I_TRANS, I_CROSS, I_STEPS, I_RHS) = range(9)
(I_SEGS, I_NE, I_NSL, I_LOCATED, I_INSTANT, I_NTR, I_NTRX, I_NPT) = range(9, 17)
(I_NIV, I_NSG, I_FINISHED, I_FAILED) = range(17, 21)
N_I = 24

# phases of the loop
P_ENTER, P_SEGMENT_START, P_SEGMENT, P_AFTER, P_DONE = range(5)
# what a call of the loop returns
FINISHED, NEED_SEGMENT, PAUSED, STOPPED = range(4)
# why a run stopped (I_STOP)
(
    STOP_NONE,
    STOP_EVENTS,
    STOP_RATE,
    STOP_CASCADE,
    STOP_CHATTERING,
    STOP_ENTERED,
    STOP_LEFT,
    STOP_ENDED,
    STOP_RESET,
    STOP_SOLVER,
    STOP_NOT_FINITE,
) = range(11)
# the event table
EV_INST, EV_RAW, EV_SHIFT, EV_DIR, EV_BAND, EV_SHOWN, EV_DELTA, EV_KIND, EV_SIDE = range(9)
N_EV = 9
K_EDGE, K_SURFACE, K_SLIDE = 0, 1, 2
# window entries: kind (edge or restart), instance, mode, index
WK_EDGE, WK_RESTART = 0, 1
# transitions
TR_INST, TR_SOURCE, TR_EDGE, TR_TARGET, TR_EVENT, TR_OFFSET = range(6)
# settings
SF_TEND, SF_RTOL, SF_ATOL, SF_MAXSTEP, SF_TOL, SF_RATE, SF_DT = range(7)
(SI_METHOD, SI_CASCADE, SI_INVARIANTS, SI_MAXEVENTS, SI_WINDOW, SI_DENSE, SI_NATIVE) = range(7)
SI_CHUNK, SI_GROUP, SI_LOCAL, SI_STRIDE = 7, 8, 9, 10

CHUNK = 10_000
"""After this many steps, or when its records are full (:data:`POINTS` step points, fewer for
large models), the compiled loop returns, so that what it recorded is kept (or dropped, without
dense output) as the run goes and memory stays bounded."""
RECORD_BYTES = 32 * 2**20
"""About the most memory the records of one call of the loop take."""
POINTS = 1024
"""The most step points the records of one call of the loop hold (fewer for large models)."""

_MODEL_GROUPS = (
    ("inst", "usrc", "udef", "dmode", "dedge", "dsurf", "lmap", "kern", "members", "bounds"),
    ("evaluator", "p"),
    ("u", "y", "xd", "ud", "yd", "xdd", "udd", "ydd", "raw", "rate", "rate2", "size", "cond"),
    ("one", "after"),
)
MODEL_FIELDS: tuple[str, ...] = tuple(name for group in _MODEL_GROUPS for name in group)
_RUN_GROUPS = (
    ("model", "x", "m", "s", "skip", "forced", "sliding", "owners", "pending", "F", "I"),
    ("wt", "ww", "nrate", "entered", "prior", "ev", "g0", "g1", "r0", "r1", "xp", "xr"),
    ("A", "b", "jumps", "bad"),
    ("tr_t", "tr_i", "tr_x", "pt_t", "pt_y", "iv_k", "iv_s", "iv_y", "iv_c", "sg"),
    ("K", "f", "f_new", "y_new", "work", "coef", "y_old", "sf", "si"),
    ("tA", "tB", "tC", "tE", "tE3", "tP", "tAx", "tCx"),  # the tableau (engine.stepper)
)
RUN_FIELDS: tuple[str, ...] = tuple(name for group in _RUN_GROUPS for name in group)


@structref.register
class ModelType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


@structref.register
class RunType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Model(structref.StructRefProxy):
    """A model laid out for the engine (see the module docstring)."""


class Run(structref.StructRefProxy):
    """The state of one run (see the module docstring)."""


structref.define_boxing(ModelType, Model)
structref.define_boxing(RunType, Run)

_I1, _I2, _I3, _I4 = (types.Array(types.int64, n, "C") for n in (1, 2, 3, 4))
_F1, _F2, _F3 = (types.Array(types.float64, n, "C") for n in (1, 2, 3))
_TYPES = {
    "inst": _I2,
    "dmode": _I3,
    "dedge": _I4,
    "dsurf": _I4,
    "kern": _I2,
    "usrc": _I1,
    "members": _I1,
    "bounds": _I1,
    "evaluator": _I1,
    "lmap": _I1,
    "m": _I1,
    "skip": _I1,
    "sliding": _I1,
    "owners": _I1,
    "pending": _I1,
    "I": _I1,
    "si": _I1,
    "ww": _I2,
    "nrate": _I1,
    "entered": _I1,
    "tr_i": _I2,
    "iv_k": _I2,
    "sg": _I2,
    "ev": _F2,
    "A": _F2,
    "pt_y": _F2,
    "iv_s": _F2,
    "iv_y": _F2,
    "K": _F2,
    "coef": _F2,
    "iv_c": _F3,
    "tA": _F2,
    "tP": _F2,
    "tAx": _F2,
}  # noqa: E231 - every other field is a vector of floats
MODEL_TYPE = ModelType([(name, _TYPES.get(name, _F1)) for name in MODEL_FIELDS])
"""The compiled type of every model (the same for all, so that the engine compiles once)."""
RUN_TYPE = RunType(
    [("model", MODEL_TYPE), *((name, _TYPES.get(name, _F1)) for name in RUN_FIELDS[1:])]
)
"""The compiled type of every run."""


def model(layout, p: np.ndarray) -> tuple[Model, dict[str, np.ndarray]]:
    """The :class:`Model` of ``layout`` with the instances' parameters ``p``, and its arrays
    by field name (for Python, which reads them directly)."""
    n_x, n_u, n_y, n_r = layout.n_x, layout.n_u, layout.n_y, layout.n_r
    sizes = [n_u, n_y, n_x, n_u, n_y, n_x, n_u, n_y, n_r, n_r, n_r, n_r, n_r, 1, n_x]
    work = [np.zeros(max(n, 1)) for n in sizes]
    tables = [np.ascontiguousarray(t) for t in layout.tables]
    arrays = [*tables, np.ascontiguousarray(p, dtype=float), *work]
    from .build import new_model

    return new_model(*arrays), dict(zip(MODEL_FIELDS, arrays))


def settings(options, t_end: float, method_code: int, native: bool, layout, stride: int = 1):
    """The settings vectors ``sf`` and ``si`` of a run of ``layout`` with ``options``
    (:class:`~hybridrill.options.SimulationOptions`); ``stride``: the time-stepping solver
    records every ``stride``-th step."""
    sf = np.array(
        [
            t_end,
            options.rtol,
            options.atol,
            options.max_step,
            options.guard_tol,
            options.max_event_rate,
            options.dt,
        ],
        dtype=float,
    )
    si = np.array(
        [
            method_code,
            options.max_cascade,
            int(options.check_invariants),
            options.max_events,
            options.rate_window,
            int(options.dense),
            int(native),
            CHUNK,
            group_size(layout),
            max(int(layout.inst[:, 2].max(initial=0)), 1),
            stride,
        ],
        dtype=np.int64,
    )
    return sf, si


def group_size(layout) -> int:
    """The most transitions one event can take: an edge and its synchronised partners."""
    return 1 + int((layout.inst[:, 14] > 0).sum())


def run(layout, model_: Model, options, rows: int, sf, si) -> tuple[Run, dict[str, np.ndarray]]:
    """The :class:`Run` of ``model_`` (laid out as ``layout``) with ``options``, for
    interpolants of at most ``rows`` coefficient rows, and its arrays by field name."""
    from .stepper import tableau  # (stepper needs the engine's model, which needs this)

    n_x, n_s, n_r = layout.n_x, max(layout.n_s, 1), max(layout.n_r, 1)
    N = len(layout.names)
    window = options.rate_window
    n_events = n_r + 2 * n_s
    per_point = 8 * (2 + n_x * (2 + rows))
    points = int(max(64, min(POINTS, RECORD_BYTES // per_point)))
    transitions = max(256, 2 * (options.max_cascade + 2) * int(si[SI_GROUP]))
    if options.solver == "stepping":  # many instances switch at a step's end
        transitions = max(transitions, 8192)
    local = max(int(layout.inst[:, 2].max(initial=0)), 1)
    arrays = [
        np.zeros(n_x),
        np.zeros(N, dtype=np.int64),
        np.zeros(n_s),
        np.zeros(N, dtype=np.int64),
        np.full(n_s, math.nan),
        np.zeros(n_s, dtype=np.int64),
        np.zeros(n_s, dtype=np.int64),
        np.zeros(N, dtype=np.int64),
        np.zeros(N_F),
        np.zeros(N_I, dtype=np.int64),
        np.zeros(N * window),
        np.zeros((N * window, 4), dtype=np.int64),
        np.zeros(N, dtype=np.int64),
        np.ones(N, dtype=np.int64),
        np.zeros(n_r),
        np.zeros((n_events, N_EV)),
        np.zeros(n_events),
        np.zeros(n_events),
        np.zeros(n_events),
        np.zeros(n_events),
        np.zeros(n_x),
        np.zeros(n_x),
        np.zeros((n_s, n_s)),
        np.zeros(n_s),
        np.zeros(n_r),
        np.full(2, math.nan),
        np.empty(transitions),
        np.empty((transitions, 6), dtype=np.int64),
        np.empty(2 * local * transitions),
        np.empty(points),
        np.empty((points, n_x)),
        np.empty((points, 2), dtype=np.int64),
        np.empty((points, 3)),
        np.empty((points, n_x)),
        np.empty((points, rows, n_x)),
        np.empty((points, 2), dtype=np.int64),
        np.zeros((16, n_x)),
        np.zeros(n_x),
        np.zeros(n_x),
        np.zeros(n_x),
        np.zeros(n_x),
        np.zeros((rows, n_x)),
        np.zeros(n_x),
        sf,
        si,
        *tableau(int(si[SI_METHOD])),
    ]
    from .build import new_run

    return new_run(model_, *arrays), dict(zip(RUN_FIELDS[1:], arrays))

"""The event loop: one compiled function for both backends, and its contract with a segment
integrator.

:func:`advance` runs a run's phases in turn (:mod:`hybridrill.engine.state`): **enter** the
current mode vector (:func:`hybridrill.engine.rules.entry`) and set up the next segment's
events; **integrate** the segment; **after** it, take the edge that ends it or restart
(:func:`~hybridrill.engine.rules.after_segment`); until the run ends or stops. It returns when
the run is finished or stopped, when the records are full or the step budget is spent (it then
goes on where it was at the next call), and, on the scipy backend, whenever a segment is to be
integrated.

The segment integrator contract
-------------------------------
A segment starts at ``(run.F[F_T], run.x)`` in the current mode vector, with the branches
frozen (``run.s``), and may run up to ``run.sf[SF_TEND]``. Its right-hand side is the composed
model's flow (:func:`flow_at`, or :func:`hybridrill.engine.model.rhs` inside compiled code),
which also solves for the branches of a sliding motion. The integrator takes steps; after each
accepted step from ``t_old`` to ``t_new`` it calls :func:`step_events` (the compiled loop
calls the two halves of :func:`~hybridrill.engine.rules.detect` directly: the events at the
step's end, from its last stage, before it makes the step's dense output, then
:func:`~hybridrill.engine.rules.locate`) with the new state and the step's interpolant, in the
form of :mod:`hybridrill.engine.dense`, and stops when that reports an event or the end. Where
it cannot go on (the step size underflows), it sets ``run.I[I_FAILED]``. It keeps the steps it
wants to keep (the caller's records); the loop keeps the state at the end of the segment (at the
event: the root, and the state there).

Two integrators meet the contract: the native stepper (:mod:`hybridrill.engine.stepper`,
RK45 and DOP853, the compiled backend) and scipy's :class:`~scipy.integrate.OdeSolver`
classes, driven step by step from Python (:mod:`hybridrill.simulate`).
"""

import math

import numpy as np

from .fields import borrow, field, fields, model_of
from .jit import hot, jit
from .rules import (
    _prepare,
    after_segment,
    detect,
    entry,
    events_after,
    events_at,
    invariants,
    locate,
    setup_segment,
    sliding_of,
)
from .state import (
    F_H,
    F_STOP_T,
    F_T,
    F_TPREV,
    FINISHED,
    I_FAILED,
    I_FINISHED,
    I_NIV,
    I_NPT,
    I_NSG,
    I_NSL,
    I_NTR,
    I_NTRX,
    I_PHASE,
    I_RHS,
    I_SEGS,
    I_STEPS,
    I_STOP,
    NEED_SEGMENT,
    P_AFTER,
    P_DONE,
    P_ENTER,
    P_SEGMENT,
    P_SEGMENT_START,
    PAUSED,
    SF_ATOL,
    SF_MAXSTEP,
    SF_RTOL,
    SF_TEND,
    SI_CASCADE,
    SI_CHUNK,
    SI_DENSE,
    SI_GROUP,
    SI_LOCAL,
    SI_METHOD,
    SI_NATIVE,
    STOP_ENDED,
    STOP_SOLVER,
    STOPPED,
)
from .stepper import METHOD_RK45, evaluate, initial_step, interpolant, step

__all__ = ["advance", "step_events", "flow_at"]


@jit
def _finish(run):
    """At the end of the run: the invariants ("ended in")."""
    if field(run, "I")[I_NSL]:
        _prepare(run, field(run, "F")[F_T], field(run, "x"), sliding_of(run))
    else:
        _prepare(run, field(run, "F")[F_T], field(run, "x"), None)
    if invariants(run, STOP_ENDED):
        return STOPPED
    field(run, "I")[I_PHASE] = P_DONE
    return FINISHED


@hot
def _point(run, t, x):
    """Record a step point."""
    I = field(run, "I")
    n = I[I_NPT]
    field(run, "pt_t")[n] = t
    field(run, "pt_y")[n] = x
    I[I_NPT] = n + 1


@hot
def _interval(run, kind, rows, t_old, h):
    """Record the interpolant of a step, whose state and coefficients :func:`_step` wrote in
    the records already."""
    I = field(run, "I")
    n = I[I_NIV]
    field(run, "iv_k")[n, 0], field(run, "iv_k")[n, 1] = kind, rows
    field(run, "iv_s")[n, 0], field(run, "iv_s")[n, 1], field(run, "iv_s")[n, 2] = t_old, t_old, h
    I[I_NIV] = n + 1


@jit
def _start(run, ctx, order):
    """Start a segment on the native stepper: the flow and the initial step."""
    F, sf, x, f = fields(run, "F sf x f")
    evaluate(ctx, F[F_T], x, f)
    F[F_H] = initial_step(
        ctx,
        F[F_T],
        x,
        f,
        sf[SF_TEND],
        sf[SF_MAXSTEP],
        sf[SF_RTOL],
        sf[SF_ATOL],
        order,
        field(run, "work"),
        field(run, "f_new"),
    )
    field(run, "I")[I_RHS] += 2


@jit
def _step(run, ctx, tab, method):
    """One step of the native stepper in the run's segment, its events located
    (:func:`~hybridrill.engine.rules.detect`) and its point and interpolant recorded."""
    F, I, x, sf, si = fields(run, "F I x sf si")
    K, f, f_new, y_new = fields(run, "K f f_new y_new")
    work, coef, y_old = fields(run, "work coef y_old")
    if si[SI_DENSE]:  # the step's state and interpolant, straight into the records
        y_old, coef = field(run, "iv_y")[I[I_NIV]], field(run, "iv_c")[I[I_NIV]]
    t_end = sf[SF_TEND]
    t_old = F[F_T]
    y_old[:] = x
    ok, t_new, h, h_next, nfev = step(
        ctx,
        tab,
        method,
        t_old,
        x,
        f,
        F[F_H],
        t_end,
        sf[SF_RTOL],
        sf[SF_ATOL],
        sf[SF_MAXSTEP],
        K,
        y_new,
        f_new,
        work,
    )
    I[I_RHS] += nfev
    if not ok:
        I[I_FAILED] = 1
        I[I_PHASE] = P_AFTER
        return
    g1, r1 = fields(run, "g1 r1")  # the events at the step's end, before the interpolant's
    if ctx[3] is None and t_old + h == t_new:  # stages: the last flow was there, at t_old + h
        events_after(run, t_new, y_new, f_new, g1, r1)
    else:
        events_at(run, t_new, y_new, g1, r1, ctx[3])
    kind, rows, extra = interpolant(ctx, tab, method, t_old, h, y_old, y_new, f_new, K, work, coef)
    I[I_RHS] += extra
    root = locate(run, t_old, t_new, (kind, rows, t_old, t_old, h, y_old, coef), ctx[3])
    I[I_STEPS] += 1
    if root < math.inf:
        t_point = root
        x[:] = field(run, "xr")
        F[F_TPREV] = t_old if root > t_old else root
        field(run, "xp")[:] = y_old
        I[I_PHASE] = P_AFTER
    else:
        t_point = t_new
        x[:] = y_new
        f[:] = f_new
        F[F_H] = h_next
        field(run, "g0")[:] = field(run, "g1")
        field(run, "r0")[:] = field(run, "r1")
        if t_new - t_end >= 0:
            I[I_FINISHED] = 1
            I[I_PHASE] = P_AFTER
    F[F_T] = t_point
    if t_point > t_old:  # scipy keeps no zero-length interval
        _point(run, t_point, x)
        if si[SI_DENSE]:
            _interval(run, kind, rows, t_old, h)


@jit
def _integrate(run, sliding, tab, method, order, start):
    """Start the segment (``start``) or take its next step, with the run's sliding system
    ``sliding`` (``None``: none, and the flow is compiled without one)."""
    ctx = (model_of(run), field(run, "s"), field(run, "m"), sliding, field(run, "bad"))
    if start:
        _start(run, ctx, order)
    else:
        _step(run, ctx, tab, method)


@jit
def advance(run):
    """Run from where the run is to its end, or until it stops, its records are full, its step
    budget is spent, or (scipy backend) a segment is to be integrated.

    Returns
    -------
    int
        ``FINISHED``, ``STOPPED`` (the reason in ``run.I[I_STOP]``), ``PAUSED`` (call again
        after emptying the records) or ``NEED_SEGMENT``.
    """
    return _advance(borrow(run))  # borrowed: no references counted (engine.fields)


@jit
def _advance(run):
    """:func:`advance` on the borrowed run."""
    F, I, x, sf, si = fields(run, "F I x sf si")
    native = si[SI_NATIVE] != 0
    method = si[SI_METHOD] if native else METHOD_RK45
    tab = fields(run, "tA tB tC tE tE3 tP tAx tCx")  # borrowed: no references counted
    order = 4 if method == METHOD_RK45 else 7
    t_end = sf[SF_TEND]
    room = (si[SI_CASCADE] + 2) * si[SI_GROUP]
    steps = 0
    while True:
        phase = I[I_PHASE]
        if phase == P_ENTER:
            full = I[I_NTR] + room > field(run, "tr_t").size
            full = full or I[I_NTRX] + 2 * room * si[SI_LOCAL] > field(run, "tr_x").size
            if full and I[I_NTR] > 0:
                return PAUSED
            if entry(run):
                return STOPPED
            if not F[F_T] < t_end:  # the run ends at this entry (its invariants checked)
                I[I_PHASE] = P_DONE
                return FINISHED
            if setup_segment(run):
                return STOPPED
            I[I_PHASE] = P_SEGMENT_START
        elif phase == P_SEGMENT_START:
            if native and I[I_NPT] + 2 > field(run, "pt_t").size:
                return PAUSED
            I[I_SEGS] += 1
            if not native:
                return NEED_SEGMENT
            field(run, "sg")[I[I_NSG], 0], field(run, "sg")[I[I_NSG], 1] = I[I_NPT], I[I_NIV]
            I[I_NSG] += 1
            _point(run, F[F_T], x)
            if I[I_NSL]:
                _integrate(run, sliding_of(run), tab, method, order, True)
            else:
                _integrate(run, None, tab, method, order, True)
            I[I_PHASE] = P_SEGMENT
        elif phase == P_SEGMENT:
            if steps >= si[SI_CHUNK] or I[I_NPT] + 2 > field(run, "pt_t").size:
                return PAUSED
            if I[I_NSL]:
                _integrate(run, sliding_of(run), tab, method, order, False)
            else:
                _integrate(run, None, tab, method, order, False)
            steps += 1
        elif phase == P_AFTER:
            if I[I_FAILED]:
                I[I_STOP] = STOP_SOLVER
                F[F_STOP_T] = F[F_T]
                return STOPPED
            if I[I_FINISHED]:
                return _finish(run)
            if after_segment(run):
                return STOPPED
            I[I_PHASE] = P_ENTER
        else:
            return FINISHED


@jit
def step_events(run, t_old, t_new, y_new, kind, rows, t_ref, h, y_old, coef):
    """After a step of an integrator driven from Python (the scipy backend): look for the
    segment's first event in it (:func:`~hybridrill.engine.rules.detect`).

    Returns
    -------
    int
        0: go on (the run is at ``t_new``); 1: an event, at ``run.F[F_T]``, with the state
        there in ``run.x``; 2: the end of the run was reached. After 1 or 2 the segment is
        over: call :func:`advance`.
    """
    return _step_events(borrow(run), t_old, t_new, y_new, kind, rows, t_ref, h, y_old, coef)


@jit
def _step_events(run, t_old, t_new, y_new, kind, rows, t_ref, h, y_old, coef):
    """:func:`step_events` on the borrowed run."""
    F, I, x = fields(run, "F I x")
    interpolant = (kind, rows, t_old, t_ref, h, y_old, coef)
    if I[I_NSL]:
        root = detect(run, t_old, t_new, y_new, interpolant, sliding_of(run))
    else:
        root = detect(run, t_old, t_new, y_new, interpolant, None)
    I[I_STEPS] += 1
    if root < math.inf:
        F[F_T] = root
        x[:] = field(run, "xr")
        F[F_TPREV] = t_old if root > t_old else root
        field(run, "xp")[:] = y_old
        I[I_PHASE] = P_AFTER
        return 1
    F[F_T] = t_new
    x[:] = y_new
    field(run, "g0")[:] = field(run, "g1")
    field(run, "r0")[:] = field(run, "r1")
    if t_new - field(run, "sf")[SF_TEND] >= 0:
        I[I_FINISHED] = 1
        I[I_PHASE] = P_AFTER
        return 2
    return 0


@jit
def flow_at(run, t, y):
    """The segment's flow at ``(t, y)``, a new vector (the scipy backend's right-hand side);
    the first time it is not finite is kept in ``run.bad[0]``."""
    dx = np.empty(y.size)
    if field(run, "I")[I_NSL]:
        _flow(run, sliding_of(run), t, y, dx)
    else:
        _flow(run, None, t, y, dx)
    return dx


@hot
def _flow(run, sliding, t, y, dx):
    ctx = (model_of(run), field(run, "s"), field(run, "m"), sliding, field(run, "bad"))
    evaluate(ctx, t, y, dx)

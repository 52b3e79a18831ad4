"""The time-stepping solver: events captured at the end of fixed steps, by the same edge rules.

For models with many switching components (a field string: a thousand cells, each sticking and
slipping, thousands of mode changes per second), locating every event exactly costs a restart
of the integrator and work over the whole model per event. :func:`advance_stepping` instead
takes fixed steps of size ``sf[SF_DT]`` with the classical fourth-order Runge-Kutta method on
the same composed flow (every instance in its mode for the whole step, the branches of the
surfaces inside the flows the signs at the step's start), and after each step:

* fires, instance by instance, the edges whose guards crossed in their direction during the
  step (:func:`~hybridrill.guards.events.crossed` between the guard's values at the two ends
  of the step, with the step's branches, as the event-driven loop sees a segment) and whose
  conditions hold at its end, all decided on the state at the step's end: the winner by the
  same priority rule, with its synchronised partners, taken by the same
  :func:`~hybridrill.engine.rules.take` (resets, the transition recorded at the step's end);
  then that instance's entry cascade at the same instant (edges past their surface on their
  firing side fire, :func:`~hybridrill.guards.events.fires_at_entry`, but not the edge just
  taken: the step may have overshot its guard), up to ``max_cascade``; the resets of one
  instance reach the others' guards at the next step;
* sets the branches of every surface to its sign at the new state, or, for a surface the
  state is on, to the side the flow moves it to, as the event-driven entry does (no sliding
  motion: a flow with ``sign`` that would slide chatters at the step size, as in any explicit
  scheme; model such motions as modes, as the Karnopp family does);
* counts every edge in the event limits (:func:`~hybridrill.engine.rules.limited`).

A mode change is so located to within a step (it is recorded at the step's end), the state
may overshoot a guard by what the flow does in one step, and invariants are not checked
between entries. The run starts with the usual entry (:func:`~hybridrill.engine.rules.entry`)
and records the state every ``si[SI_STRIDE]`` steps, as one segment.
"""

import math

import numpy as np

from ..guards.events import SLIDING, choose_branch, crossed, fires_at_entry, tolerance
from ..kernels import abi
from .fields import borrow, field, fields, model_of
from .jit import hot, jit
from .layout import (
    E_DIRECTION,
    E_GUARD,
    I_DEF,
    I_RO,
    I_SO,
    I_XO,
    M_EDGES,
    M_SURFACES,
    S_LOCAL,
)
from .loop import _point
from .model import call, outputs, raw
from .rules import _side, _winner, entry, limited, take
from .state import (
    F_STOP_T,
    F_T,
    FINISHED,
    I_LOCATED,
    I_NPT,
    I_NSG,
    I_NTR,
    I_NTRX,
    I_PHASE,
    I_RHS,
    I_SEGS,
    I_STEPS,
    I_STOP,
    I_TRANS,
    P_AFTER,
    P_DONE,
    P_ENTER,
    P_SEGMENT,
    PAUSED,
    SF_DT,
    SF_TEND,
    SF_TOL,
    SI_CASCADE,
    SI_CHUNK,
    SI_GROUP,
    SI_LOCAL,
    SI_STRIDE,
    STOP_SOLVER,
    STOPPED,
    WK_EDGE,
)
from .stepper import evaluate

__all__ = ["advance_stepping"]


@hot
def _rk4(ctx, t, x, h, K, work, out, first):
    """One step of the classical Runge-Kutta method from ``(t, x)`` into ``out``; ``first``:
    ``K[0]`` holds the flow at ``(t, x)`` already (the capture after the last step left it)."""
    n = x.size
    if not first:
        evaluate(ctx, t, x, K[0])
    for i in range(n):
        work[i] = x[i] + 0.5 * h * K[0, i]
    evaluate(ctx, t + 0.5 * h, work, K[1])
    for i in range(n):
        work[i] = x[i] + 0.5 * h * K[1, i]
    evaluate(ctx, t + 0.5 * h, work, K[2])
    for i in range(n):
        work[i] = x[i] + h * K[2, i]
    evaluate(ctx, t + h, work, K[3])
    for i in range(n):
        out[i] = x[i] + h / 6.0 * (K[0, i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])


@jit
def _branches(run, i):
    """The branches of instance ``i``'s surfaces: their signs at the current state, and for a
    surface the state is on (within the guard tolerance: a cell just released, its speed
    reset to 0), the side the flow moves the state to, by the rule of the event-driven entry
    (:func:`~hybridrill.guards.events.choose_branch`; tangent or sliding: 0). Inner surfaces
    first: twice, so that an outer one sees the inner ones' new branches; its raw event
    functions are then those of the state. Returns whether a branch changed."""
    mo = model_of(run)
    inst, dmode = fields(mo, "inst dmode")
    t, x, s, m = field(run, "F")[F_T], field(run, "x"), field(run, "s"), field(run, "m")
    value, size_ = field(mo, "raw"), field(mo, "size")
    tol = field(run, "sf")[SF_TOL]
    d, mode, so, ro = inst[i, I_DEF], m[i], inst[i, I_SO], inst[i, I_RO]
    ns, ne = dmode[d, mode, M_SURFACES], dmode[d, mode, M_EDGES]
    changed = False
    for _ in range(2):
        raw(mo, abi.EVENTS, i, t, x, s, m, value)
        raw(mo, abi.SIZES, i, t, x, s, m, size_)
        again = False
        for k in range(ns):
            v = value[ro + ne + k]
            if abs(v) > tolerance(tol, size_[ro + ne + k]) or math.isnan(v):
                branch = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else s[so + k])
            else:
                branch = _on_surface(run, i, k, ro + ne + k)
            if branch != s[so + k]:
                s[so + k] = branch
                again = True
        if not again:
            break
        changed = True
        raw(mo, abi.EVENTS, i, t, x, s, m, value)
    return changed


@jit
def _on_surface(run, i, k, q):
    """The branch of surface ``k`` of instance ``i`` (raw event function ``q``), the state on
    it: the side the flow moves the state to (the previous branch if that is not finite). A
    surface of the instance's own state (``S_LOCAL``) moving off it at a rate takes its side
    from the instance's own flow, with its inputs as they are in the workspace (as its
    cascade sees them); any other is decided as the event-driven entry decides it, over the
    whole model, and then leaves the workspace's outputs as the new branches give them."""
    mo = model_of(run)
    inst, dmode, dsurf = fields(mo, "inst dmode dsurf")
    t, x, s, m = field(run, "F")[F_T], field(run, "x"), field(run, "s"), field(run, "m")
    d, so = inst[i, I_DEF], inst[i, I_SO]
    slot = so + k
    old = s[slot]
    if dsurf[d, m[i], k, S_LOCAL]:
        rate, xd = field(mo, "rate"), field(mo, "xd")
        s[slot] = 1.0
        call(mo, abi.FLOW, i, 0, t, x, s, m, xd, inst[i, I_XO])
        raw(mo, abi.EVENT_RATES, i, t, x, s, m, rate)
        plus = rate[q]
        s[slot] = -1.0
        call(mo, abi.FLOW, i, 0, t, x, s, m, xd, inst[i, I_XO])
        raw(mo, abi.EVENT_RATES, i, t, x, s, m, rate)
        minus = rate[q]
        if plus != 0.0 and minus != 0.0 and not (math.isnan(plus) or math.isnan(minus)):
            branch = choose_branch(plus, minus)
            s[slot] = 0.0 if branch == SLIDING else branch
            return s[slot]
    s[slot] = 1.0
    plus = _side(mo, i, q, t, x, s, m)
    s[slot] = -1.0
    minus = _side(mo, i, q, t, x, s, m)
    branch = old
    if not (math.isnan(plus) or math.isnan(minus)):
        branch = choose_branch(plus, minus)
        if branch == SLIDING:
            branch = 0.0
    s[slot] = branch
    outputs(mo, t, x, s, m)
    return branch


@jit
def _cascade(run, i, source, edge, candidates, group):
    """Instance ``i`` just took edge ``edge`` of mode ``source``: its entry cascade at this
    instant (its edges past their surface on their firing side fire; but not that edge again:
    the step may have overshot its guard, and a self-loop would fire once per cascade round).
    Returns the reason to stop, or 0."""
    mo = model_of(run)
    inst, dmode, dedge = fields(mo, "inst dmode dedge")
    F, x, s, m = fields(run, "F x s m")
    t = F[F_T]
    tol = field(run, "sf")[SF_TOL]
    value, cond, size_ = fields(mo, "raw cond size")
    for _ in range(field(run, "si")[SI_CASCADE]):
        _branches(run, i)  # (its inputs: the outputs at the step's end, before its edge)
        raw(mo, abi.CONDITIONS, i, t, x, s, m, cond)
        raw(mo, abi.SIZES, i, t, x, s, m, size_)
        d, mode, ro = inst[i, I_DEF], m[i], inst[i, I_RO]
        n = 0
        for j in range(dmode[d, mode, M_EDGES]):
            if not dedge[d, mode, j, E_GUARD] or cond[ro + j] < 0.5:
                continue
            if mode == source and j == edge:
                continue
            delta = tolerance(tol, size_[ro + j])
            if fires_at_entry(value[ro + j], delta, dedge[d, mode, j, E_DIRECTION]):
                candidates[n, 0], candidates[n, 1] = i, j
                n += 1
        if n == 0:
            return 0
        size = _winner(run, candidates, n, group)
        if size == 0:
            return 0
        source, edge = m[group[0, 0]], group[0, 1]
        code = take(run, group, size)
        if code:
            return code
        code = limited(run, t, True, WK_EDGE, group[0, 0], source, edge)
        if code:
            return code
    return 0


@jit
def _fire(run, candidates, n, group, moved):
    """The winner among the ``n`` candidate edges of one instance, with its partners, taken
    and counted, then the cascade of every instance it moved (``group``, ``moved``: scratch).
    Returns the reason to stop, or 0."""
    size = _winner(run, candidates, n, group) if n else 0
    if size == 0:
        return 0
    m = field(run, "m")
    for q in range(size):  # (the group is overwritten by the cascades)
        moved[q, 0], moved[q, 1], moved[q, 2] = group[q, 0], m[group[q, 0]], group[q, 1]
    code = take(run, group, size)
    if code:
        return code
    t = field(run, "F")[F_T]
    code = limited(run, t, True, WK_EDGE, moved[0, 0], moved[0, 1], moved[0, 2])
    if code:
        return code
    for q in range(size):
        code = _cascade(run, moved[q, 0], moved[q, 1], moved[q, 2], candidates, group)
        if code:
            return code
    return 0


RESUME = -1
"""What :func:`_capture` returns when the transition records are full."""


@jit
def _capture(run, before, candidates, group, start, room):
    """After a step: instance by instance from ``start``, the edges whose guards (with the
    branches of the step, as it saw them) crossed in the step (``before``: the raw event
    functions at its start), all decided on the state at the step's end: the resets of one
    instance reach the others' guards at the next step (an instance's own guards are evaluated
    again after its edges); then the branches of every surface at the new state, and the
    edges they put past their surface. Returns the reason to stop, 0, or :data:`RESUME` when
    the transition records are full (call again with ``start = I[I_LOCATED]`` once they are
    emptied); ``before`` then holds the raw event functions at the new state, and ``run.K[0]``
    the flow there (the next step's first stage)."""
    mo = model_of(run)
    inst, dmode, dedge = fields(mo, "inst dmode dedge")
    F, I, x, s, m = fields(run, "F I x s m")
    t = F[F_T]
    tol = field(run, "sf")[SF_TOL]
    value, cond, size_ = fields(mo, "raw cond size")
    moved = np.empty((group.shape[0], 3), dtype=np.int64)
    first = field(run, "K")[0]
    ctx = (mo, s, m, None, field(run, "bad"))
    taken = I[I_TRANS]
    evaluate(ctx, t, x, first)  # the outputs (and the next step's first stage)
    I[I_RHS] += 1
    raw(mo, abi.EVENTS, -1, t, x, s, m, value)  # with the step's branches, as it saw them
    for i in range(start, inst.shape[0]):
        d, mode, ro = inst[i, I_DEF], m[i], inst[i, I_RO]
        sized = False
        n = 0
        for j in range(dmode[d, mode, M_EDGES]):
            if not dedge[d, mode, j, E_GUARD]:
                continue
            a, b = before[ro + j], value[ro + j]
            if (a < 0.0) == (b < 0.0) and a != 0.0 and b != 0.0:
                continue  # no sign change: no crossing (the tolerance only matters near one)
            if not sized:
                raw(mo, abi.SIZES, i, t, x, s, m, size_)
                sized = True
            if crossed(a, b, tolerance(tol, size_[ro + j]), dedge[d, mode, j, E_DIRECTION]):
                candidates[n, 0], candidates[n, 1] = i, j
                n += 1
        if n == 0:
            continue
        if I[I_NTR] + room > field(run, "tr_t").size or (
            I[I_NTRX] + 2 * room * field(run, "si")[SI_LOCAL] > field(run, "tr_x").size
        ):
            I[I_LOCATED] = i  # the records are full: go on from this instance at the next call
            return RESUME
        raw(mo, abi.CONDITIONS, i, t, x, s, m, cond)
        kept = 0
        for c in range(n):
            if cond[ro + candidates[c, 1]] > 0.5:
                candidates[kept, 0], candidates[kept, 1] = candidates[c, 0], candidates[c, 1]
                kept += 1
        code = _fire(run, candidates, kept, group, moved)
        if code:
            return code
    flipped = False  # then the branches of the new state, for the next step
    old = field(run, "g1")  # (scratch: the event-driven loop's)
    for i in range(inst.shape[0]):
        d, mode, ro, so = inst[i, I_DEF], m[i], inst[i, I_RO], inst[i, I_SO]
        ns, ne = dmode[d, mode, M_SURFACES], dmode[d, mode, M_EDGES]
        differs = False  # (most steps flip no branch: no kernel call then)
        for k in range(ns):
            v = value[ro + ne + k]
            if (v > 0.0 and s[so + k] != 1.0) or (v < 0.0 and s[so + k] != -1.0):
                differs = True
                break
        if not differs:
            continue
        for j in range(ne):
            old[ro + j] = value[ro + j]
        if not _branches(run, i):
            continue
        flipped = True
        # a guard the new branches put past its surface on its firing side fires (the
        # event-driven loop restarts at the surface and its entry fires it)
        raw(mo, abi.CONDITIONS, i, t, x, s, m, cond)
        raw(mo, abi.SIZES, i, t, x, s, m, size_)
        n = 0
        for j in range(ne):
            if not dedge[d, mode, j, E_GUARD] or cond[ro + j] < 0.5:
                continue
            delta, direction = tolerance(tol, size_[ro + j]), dedge[d, mode, j, E_DIRECTION]
            if fires_at_entry(value[ro + j], delta, direction) and not fires_at_entry(
                old[ro + j], delta, direction
            ):
                candidates[n, 0], candidates[n, 1] = i, j
                n += 1
        code = _fire(run, candidates, n, group, moved)
        if code:
            return code
    if flipped or I[I_TRANS] != taken:  # the outputs and the flow of the new modes, branches
        evaluate(ctx, t, x, first)
        I[I_RHS] += 1
    if flipped:  # (and other instances' guards) with the new branches
        raw(mo, abi.EVENTS, -1, t, x, s, m, value)
    n_raw = value.size
    for k in range(n_raw):
        before[k] = value[k]
    return 0


@jit
def advance_stepping(run):
    """Run from where the run is to its end by fixed steps, or until it stops, its records
    are full or its step budget is spent (see the module docstring).

    Returns
    -------
    int
        ``FINISHED``, ``STOPPED`` (the reason in ``run.I[I_STOP]``) or ``PAUSED`` (call again
        after emptying the records).
    """
    return _advance(borrow(run))  # borrowed: no references counted (engine.fields)


@jit
def _advance(run):
    """:func:`advance_stepping` on the borrowed run."""
    mo = model_of(run)
    F, I, x, sf, si = fields(run, "F I x sf si")
    t_end, dt = sf[SF_TEND], sf[SF_DT]
    before = field(run, "prior")
    K, work, y_new = fields(run, "K work y_new")
    N = field(mo, "inst").shape[0]
    candidates = np.empty((N * field(mo, "dedge").shape[2] + 1, 2), dtype=np.int64)
    group = np.empty((N + 1, 2), dtype=np.int64)
    room = (si[SI_CASCADE] + 2) * si[SI_GROUP]  # the transitions one instance may take
    ctx = (mo, field(run, "s"), field(run, "m"), None, field(run, "bad"))
    first = False  # whether K[0] holds the flow at the state: not at a call's start
    if I[I_PHASE] == P_ENTER:
        if entry(run):
            return STOPPED
        I[I_PHASE] = P_SEGMENT
        I[I_SEGS] += 1
        field(run, "sg")[I[I_NSG], 0], field(run, "sg")[I[I_NSG], 1] = I[I_NPT], 0
        I[I_NSG] += 1
        _point(run, F[F_T], x)
        outputs(mo, F[F_T], x, field(run, "s"), field(run, "m"))
        for i in range(N):
            _branches(run, i)
        outputs(mo, F[F_T], x, field(run, "s"), field(run, "m"))
        raw(mo, abi.EVENTS, -1, F[F_T], x, field(run, "s"), field(run, "m"), field(mo, "raw"))
        before[:] = field(mo, "raw")
    elif I[I_PHASE] == P_AFTER:  # a capture to finish, its records emptied
        code = _capture(run, before, candidates, group, I[I_LOCATED], room)
        if code == RESUME:
            return PAUSED
        if code:
            return STOPPED
        I[I_PHASE] = P_SEGMENT
        first = True
    elif I[I_PHASE] == P_DONE:
        return FINISHED
    steps = 0
    while True:
        t = F[F_T]
        if not t < t_end:
            if I[I_NPT] + 1 > field(run, "pt_t").size:
                return PAUSED
            if I[I_STEPS] % si[SI_STRIDE]:  # the last state, if not recorded yet
                _point(run, t, x)
            I[I_PHASE] = P_DONE
            return FINISHED
        if steps >= si[SI_CHUNK] or I[I_NPT] + 2 > field(run, "pt_t").size:
            return PAUSED
        h = dt if t + 1.5 * dt < t_end else t_end - t  # no sliver of a last step
        _rk4(ctx, t, x, h, K, work, y_new, first)
        I[I_RHS] += 3 if first else 4
        I[I_STEPS] += 1
        steps += 1
        if not math.isnan(field(run, "bad")[0]):
            I[I_STOP] = STOP_SOLVER
            F[F_STOP_T] = t
            return STOPPED
        x[:] = y_new
        F[F_T] = t + h
        code = _capture(run, before, candidates, group, 0, room)
        if code == RESUME:
            I[I_PHASE] = P_AFTER
            return PAUSED
        if code:
            return STOPPED
        first = True  # the capture left the flow at the new state in K[0]
        if I[I_STEPS] % si[SI_STRIDE] == 0:
            _point(run, F[F_T], x)

"""The event rules: written once, compiled, run by both backends.

Everything a run does at an event, on a model of any number of components, in the run's arrays
(:mod:`hybridrill.engine.state`), with the model evaluated by its kernels
(:mod:`hybridrill.engine.model`). The rules are those of ``docs/semantics.md``:

* :func:`choose` picks the branch of every discontinuity surface at an entry (the side the
  flow moves the state to), marks the surfaces the state slides along, and :func:`slidable`
  checks that the sliding motion is defined;
* :func:`entry` is the entry cascade: the guards past their surface on their firing side fire
  (in the instances the entry enters; a bystander's only if it jumped past at the event),
  the guards that crossed at the last instant and are still pending fire, a guard on its
  surface that leaves the mode's invariant fires (:func:`leaving`); the winner (priority, then
  component order, then declaration order) is taken with its synchronised partners
  (:func:`take`), until no guard fires or the cascade limit is reached; then the invariants are
  checked;
* :func:`setup_segment` makes the event table of the next segment: every guard, every dynamic
  surface that is a discontinuity for these parameters, the ends of the sliding motions;
  functions on their surface are shifted and shown on the side they move to, or watched by a
  band if tangent;
* :func:`detect` locates the first event in a step, given the step's interpolant: a sign change
  in the event's direction (Brent's method, as :func:`scipy.integrate.solve_ivp`), a dip through
  zero and back (:mod:`hybridrill.guards.verify`), a crossing before the one found;
* :func:`after_segment` takes the edge that wins among the events at the instant the segment
  stopped (the simultaneity rule), marks the others pending, or restarts in the same mode; and
  checks the invariants (not those of an instance whose band was left: its entry does; an
  edge's band left on the firing side out of the invariant takes the edge,
  :func:`_left_through`) and the event limits.

A rule that stops the run returns the reason (``STOP_*``) and sets ``I[I_STOP]``, the instance
``I[I_STOP_I]`` and index ``I[I_STOP_J]`` it concerns; zero means go on.
"""

import math

import numpy as np

from ..guards.events import (
    SLIDING,
    choose_branch,
    crossed,
    fires_at_entry,
    moves,
    satisfied,
    tolerance,
)
from ..guards.verify import extremum, suspect
from ..kernels import abi
from .dense import dense_at
from .fields import field, fields, model_of
from .jit import hot, jit
from .layout import (
    E_DIRECTION,
    E_GUARD,
    E_PRIORITY,
    E_RESET,
    E_SYNC,
    E_TARGET,
    I_DEF,
    I_LO,
    I_NL,
    I_NX,
    I_RO,
    I_SO,
    I_XO,
    M_EDGES,
    M_INVARIANT,
    M_SURFACES,
    S_AFFINE,
    S_COUPLED,
    S_DYNAMIC,
)
from .model import (
    all_rates,
    call,
    holds,
    outputs,
    rates_at,
    raw,
    second,
    slide,
)
from .state import (
    EV_BAND,
    EV_DELTA,
    EV_DIR,
    EV_INST,
    EV_KIND,
    EV_RAW,
    EV_SHIFT,
    EV_SHOWN,
    EV_SIDE,
    F_SPAN,
    F_STOP_T,
    F_T,
    F_T0,
    F_TPREV,
    I_CROSS,
    I_EVENTS,
    I_FINISHED,
    I_INSTANT,
    I_LOCATED,
    I_NE,
    I_NSL,
    I_NTR,
    I_NTRX,
    I_STOP,
    I_STOP_I,
    I_STOP_J,
    I_TRANS,
    K_EDGE,
    K_SLIDE,
    K_SURFACE,
    SF_RATE,
    SF_TOL,
    SI_CASCADE,
    SI_INVARIANTS,
    SI_MAXEVENTS,
    SI_WINDOW,
    STOP_CASCADE,
    STOP_CHATTERING,
    STOP_ENTERED,
    STOP_EVENTS,
    STOP_LEFT,
    STOP_NOT_FINITE,
    STOP_RATE,
    STOP_RESET,
    TR_EDGE,
    TR_EVENT,
    TR_INST,
    TR_OFFSET,
    TR_SOURCE,
    TR_TARGET,
    WK_EDGE,
    WK_RESTART,
)

__all__ = [
    "choose",
    "slidable",
    "entry",
    "take",
    "setup_segment",
    "events_at",
    "events_after",
    "detect",
    "locate",
    "after_segment",
    "invariants",
]

EPS = np.finfo(np.float64).eps


# -- stopping and the event limits ---------------------------------------------------------------
@jit
def stop(run, reason, i, j, t):
    """Record why the run stops (and where) and return the reason."""
    I = field(run, "I")
    I[I_STOP], I[I_STOP_I], I[I_STOP_J] = reason, i, j
    field(run, "F")[F_STOP_T] = t
    return reason


@jit
def limited(run, t, rate, kind, i, mode, index):
    """Check the event limits after an event (``rate``: count it in the rate window of its
    instance ``i``, with what it was: ``kind``, mode, index): ``max_events`` in total and
    ``max_event_rate`` over the instance's last ``rate_window`` events (docs/semantics.md,
    "Limits"). Returns the reason to stop, or 0."""
    I = field(run, "I")
    if I[I_EVENTS] > field(run, "si")[SI_MAXEVENTS]:
        return stop(run, STOP_EVENTS, i, index, t)
    if not rate:
        return 0
    window = field(run, "si")[SI_WINDOW]
    times, what, counted = fields(run, "wt ww nrate")
    k = max(i, 0)
    base = k * window
    slot = base + counted[k] % window
    times[slot] = t
    what[slot, 0], what[slot, 1], what[slot, 2], what[slot, 3] = kind, i, mode, index
    counted[k] += 1
    if counted[k] < window:
        return 0
    oldest = times[base + counted[k] % window]
    span = t - oldest
    if span * field(run, "sf")[SF_RATE] >= window:
        return 0
    field(run, "F")[F_SPAN] = span
    return stop(run, STOP_RATE, i, index, t)


# -- branches at entry -----------------------------------------------------------------------------
@jit
def choose(run):
    """The branch of every surface at the entry state, instance by instance, each surface of
    an instance after the ones inside it (see the module docstring). A surface off its surface
    takes its sign; one on it takes the branch forced on it, or the side the flow moves the
    state to (:func:`~hybridrill.guards.events.choose_branch`); one the flow pushes the state
    onto from both sides is sliding (branch 0 for now). The inputs an instance's surfaces see
    are the outputs of the others with the branches chosen so far; if the inputs that result
    differ, the choice is made again (at most 8 times)."""
    mo = model_of(run)
    inst, dmode = fields(mo, "inst dmode")
    x, m, s, forced = fields(run, "x m s forced")
    sliding, owners = fields(run, "sliding owners")
    t = field(run, "F")[F_T]
    tol = field(run, "sf")[SF_TOL]
    value, size, u = fields(mo, "raw size u")
    seen = np.empty(u.size)
    n_sliding = 0
    for attempt in range(8):
        outputs(mo, t, x, s, m)
        if attempt > 0:
            same = True
            for q in range(u.size):
                if u[q] != seen[q] and not (math.isnan(u[q]) and math.isnan(seen[q])):
                    same = False
                    break
            if same:
                break
        seen[:] = u
        n_sliding = 0
        for i in range(inst.shape[0]):
            d, mode = inst[i, I_DEF], m[i]
            ns = dmode[d, mode, M_SURFACES]
            if ns == 0:
                continue
            so, ro, ne = inst[i, I_SO], inst[i, I_RO], dmode[d, mode, M_EDGES]
            for k in range(ns):
                s[so + k] = 0.0
            raw(mo, abi.SIZES, i, t, x, s, m, size)
            for k in range(ns):
                raw(mo, abi.EVENTS, i, t, x, s, m, value)
                v = value[ro + ne + k]
                if not math.isfinite(v):
                    return stop(run, STOP_NOT_FINITE, i, ne + k, t)
                if abs(v) > tolerance(tol, size[ro + ne + k]):
                    s[so + k] = 1.0 if v > 0 else -1.0
                    continue
                if not math.isnan(forced[so + k]):
                    s[so + k] = forced[so + k]
                    continue
                s[so + k] = 1.0
                plus = _side(mo, i, ro + ne + k, t, x, s, m)
                s[so + k] = -1.0
                minus = _side(mo, i, ro + ne + k, t, x, s, m)
                if math.isnan(plus) or math.isnan(minus):
                    return stop(run, STOP_NOT_FINITE, i, ne + k, t)
                branch = choose_branch(plus, minus)
                if branch == SLIDING:
                    sliding[n_sliding], owners[n_sliding] = so + k, i
                    n_sliding += 1
                    branch = 0.0
                s[so + k] = branch
    field(run, "I")[I_NSL] = n_sliding
    return 0


@jit
def _side(mo, i, q, t, x, s, m):
    """The side raw event function ``q`` of instance ``i``, on its surface, moves to with the
    branches ``s`` (:func:`~hybridrill.guards.events.moves`); NaN if not finite."""
    all_rates(mo, t, x, s, m)
    r, r2 = field(mo, "rate")[q], 0.0
    if r == 0.0:
        second(mo, t, x, s, m)
        rate2 = field(mo, "rate2")
        raw(mo, abi.EVENT_RATES2, i, t, x, s, m, rate2)
        r2 = rate2[q]
    if math.isnan(r) or math.isnan(r2):
        return math.nan
    return moves(r, r2)


@jit
def slidable(run):
    """Whether the sliding motion along the surfaces :func:`choose` marked is defined (the
    instances' flows and outputs affine in those branches, no two of them multiplied, the
    equivalent branches solvable); if so, they are set to their equivalent values. Returns -1
    if it is, else the index (in ``sliding``) of the first surface at fault."""
    mo = model_of(run)
    inst, dsurf = fields(mo, "inst dsurf")
    n = field(run, "I")[I_NSL]
    if n == 0:
        return -1
    sliding, owners, m = fields(run, "sliding owners m")
    for q in range(n):
        i = owners[q]
        d, local = inst[i, I_DEF], sliding[q] - inst[i, I_SO]
        if not dsurf[d, m[i], local, S_AFFINE]:
            return q
        for r in range(n):
            if r != q and owners[r] == i:
                if (dsurf[d, m[i], local, S_COUPLED] >> (sliding[r] - inst[i, I_SO])) & 1:
                    return q
    t = field(run, "F")[F_T]
    if not slide(
        mo,
        t,
        field(run, "x"),
        field(run, "s"),
        m,
        sliding[:n],
        owners[:n],
        field(run, "A"),
        field(run, "b"),
    ):
        return 0
    return -1


@jit
def probe(run):
    """The outputs, raw event functions, their tolerances' scales and the edges' conditions
    of every instance at the current instant, with the branches chosen (and the equivalent
    branches of a sliding motion)."""
    mo = model_of(run)
    t, x, s, m = field(run, "F")[F_T], field(run, "x"), field(run, "s"), field(run, "m")
    n = field(run, "I")[I_NSL]
    if n:
        slide(
            mo,
            t,
            x,
            s,
            m,
            field(run, "sliding")[:n],
            field(run, "owners")[:n],
            field(run, "A"),
            field(run, "b"),
        )
    outputs(mo, t, x, s, m)
    raw(mo, abi.EVENTS, -1, t, x, s, m, field(mo, "raw"))
    raw(mo, abi.SIZES, -1, t, x, s, m, field(mo, "size"))
    raw(mo, abi.CONDITIONS, -1, t, x, s, m, field(mo, "cond"))


# -- taking edges ----------------------------------------------------------------------------------
@hot
def _better(mo, m, a_i, a_j, b_i, b_j):
    """Whether edge ``a_j`` of instance ``a_i`` wins over edge ``b_j`` of ``b_i``: the larger
    priority, then the earlier component, then the edge declared first."""
    inst, dedge = fields(mo, "inst dedge")
    pa = dedge[inst[a_i, I_DEF], m[a_i], a_j, E_PRIORITY]
    pb = dedge[inst[b_i, I_DEF], m[b_i], b_j, E_PRIORITY]
    if pa != pb:
        return pa > pb
    if a_i != b_i:
        return a_i < b_i
    return a_j < b_j


@jit
def partners(run, i, j, out):
    """The synchronised partners of edge ``j`` of instance ``i``, as rows ``(instance, edge)``
    of ``out``: for every other instance that uses the edge's label, its first edge (largest
    priority first) with that label whose condition holds and whose guard is on its firing
    side or surface. Returns their number, or -1 if one of those instances has no such edge
    (the edge is blocked)."""
    mo = model_of(run)
    inst, dedge, lmap, dmode = fields(mo, "inst dedge lmap dmode")
    m = field(run, "m")
    d = inst[i, I_DEF]
    local = dedge[d, m[i], j, E_SYNC]
    if local < 0:
        return 0
    label = lmap[inst[i, I_LO] + local]
    value, size, cond = fields(mo, "raw size cond")
    tol = field(run, "sf")[SF_TOL]
    n = 0
    for k in range(inst.shape[0]):
        if k == i:
            continue
        uses = False
        for q in range(inst[k, I_NL]):
            if lmap[inst[k, I_LO] + q] == label:
                uses = True
        if not uses:
            continue
        dk, mk, ro = inst[k, I_DEF], m[k], inst[k, I_RO]
        best = -1
        for e in range(dmode[dk, mk, M_EDGES]):
            le = dedge[dk, mk, e, E_SYNC]
            if le < 0 or lmap[inst[k, I_LO] + le] != label or cond[ro + e] < 0.5:
                continue
            if dedge[dk, mk, e, E_GUARD]:
                delta = tolerance(tol, size[ro + e])
                if not satisfied(value[ro + e], delta, dedge[dk, mk, e, E_DIRECTION]):
                    continue
            if best < 0 or _better(mo, m, k, e, k, best):
                best = e
        if best < 0:
            return -1
        out[n, 0], out[n, 1] = k, best
        n += 1
    return n


@jit
def take(run, group, n):
    """Take the edges ``group[:n]`` (rows ``(instance, edge)``: an edge and its partners) at
    the current instant: every reset evaluated at the state before any of them, each recorded
    as a transition of one event. Returns the reason to stop (a reset not finite), or 0."""
    mo = model_of(run)
    inst, dedge = fields(mo, "inst dedge")
    F, I, x, m, s = fields(run, "F I x m s")
    t = F[F_T]
    after = field(mo, "after")  # the new states of the group's instances (only theirs)
    for q in range(n):
        xo, nx = inst[group[q, 0], I_XO], inst[group[q, 0], I_NX]
        after[xo : xo + nx] = x[xo : xo + nx]
    for q in range(n):
        i, j = group[q, 0], group[q, 1]
        if dedge[inst[i, I_DEF], m[i], j, E_RESET]:
            xo, nx = inst[i, I_XO], inst[i, I_NX]
            call(mo, abi.RESET, i, j, t, x, s, m, after, xo)
            for k in range(xo, xo + nx):
                if not math.isfinite(after[k]):
                    return stop(run, STOP_RESET, i, j, t)
    tr_t, tr_i, tr_x = fields(run, "tr_t tr_i tr_x")
    for q in range(n):
        i, j = group[q, 0], group[q, 1]
        xo, nx = inst[i, I_XO], inst[i, I_NX]
        target = dedge[inst[i, I_DEF], m[i], j, E_TARGET]
        row, offset = I[I_NTR], I[I_NTRX]
        tr_t[row] = t
        tr_i[row, TR_INST], tr_i[row, TR_SOURCE], tr_i[row, TR_EDGE] = i, m[i], j
        tr_i[row, TR_TARGET], tr_i[row, TR_EVENT], tr_i[row, TR_OFFSET] = (
            target,
            I[I_INSTANT],
            offset,
        )
        tr_x[offset : offset + nx] = x[xo : xo + nx]
        tr_x[offset + nx : offset + 2 * nx] = after[xo : xo + nx]
        I[I_NTR] += 1
        I[I_NTRX] += 2 * nx
        m[i] = target
        field(run, "pending")[i] = 0
        field(run, "entered")[i] = 1
    for q in range(n):
        xo, nx = inst[group[q, 0], I_XO], inst[group[q, 0], I_NX]
        x[xo : xo + nx] = after[xo : xo + nx]
    I[I_INSTANT] += 1
    I[I_TRANS] += n
    I[I_EVENTS] += n
    return 0


@jit
def _winner(run, candidates, n_candidates, group):
    """The winning edge among ``candidates[:n]`` (rows ``(instance, edge)``) that is not
    blocked by its synchronisation label, with its partners in ``group``: their number (0 if
    every candidate is blocked)."""
    mo = model_of(run)
    m = field(run, "m")
    tried = np.zeros(n_candidates, dtype=np.bool_)
    for _ in range(n_candidates):
        best = -1
        for c in range(n_candidates):
            if tried[c]:
                continue
            i, j = candidates[c, 0], candidates[c, 1]
            if best < 0 or _better(mo, m, i, j, candidates[best, 0], candidates[best, 1]):
                best = c
        if best < 0:
            return 0
        tried[best] = True
        i, j = candidates[best, 0], candidates[best, 1]
        n = partners(run, i, j, group[1:])
        if n >= 0:
            group[0, 0], group[0, 1] = i, j
            return n + 1
    return 0


@jit
def invariants(run, when, exempt=-1):
    """Check every instance's invariant at the current instant (the inputs in the workspace),
    but instance ``exempt``'s: ``when`` is the reason to stop if one fails (entered, left,
    ended in). Returns it, or 0."""
    mo = model_of(run)
    if not field(run, "si")[SI_INVARIANTS]:
        return 0
    inst, dmode = fields(mo, "inst dmode")
    t, x, s, m = field(run, "F")[F_T], field(run, "x"), field(run, "s"), field(run, "m")
    for i in range(inst.shape[0]):
        if i != exempt and dmode[inst[i, I_DEF], m[i], M_INVARIANT]:
            if not holds(mo, i, t, x, s, m, field(run, "sf")[SF_TOL]):
                return stop(run, when, i, m[i], t)
    return 0


LEFT = 2
"""``entered`` of an instance that the leaving rule took out of its mode at this instant."""


@jit
def leaving(run, candidates):
    """The edges whose guards are on their surface and move at once to their firing side out
    of their instance's invariant (the state is on the boundary of its mode and leaving it),
    appended to ``candidates`` from row 0: their number. The test looks a moment ``h`` ahead
    along the flow, ``h`` such that the guard moves by ``10*delta`` (by its second derivative
    when the first vanishes, the state then extrapolated to second order too). An instance
    that left its mode so at this instant is not tested again (on the boundary of two modes at
    the rounding level, each mode's rule would send it back to the other)."""
    mo = model_of(run)
    inst, dmode, dedge = fields(mo, "inst dmode dedge")
    F, x, s, m, skip = fields(run, "F x s m skip")
    t = F[F_T]
    tol = field(run, "sf")[SF_TOL]
    value, size, cond = fields(mo, "raw size cond")
    rate, rate2 = fields(mo, "rate rate2")
    ahead = field(run, "xr")
    entered = field(run, "entered")
    n = 0
    rated = False
    seconds = False
    for i in range(inst.shape[0]):
        d, mode, ro = inst[i, I_DEF], m[i], inst[i, I_RO]
        if not dmode[d, mode, M_INVARIANT] or entered[i] == LEFT:
            continue  # (an instance that left its mode so at this instant: the segment decides)
        for j in range(dmode[d, mode, M_EDGES]):
            direction = dedge[d, mode, j, E_DIRECTION]
            delta = tolerance(tol, size[ro + j])
            if (skip[i] >> j) & 1 or direction == 0 or not dedge[d, mode, j, E_GUARD]:
                continue
            if abs(value[ro + j]) > delta:
                continue
            if not rated:
                all_rates(mo, t, x, s, m)
                rated = True
            r = rate[ro + j]
            curved = r == 0.0  # the guard moves by its second derivative: so does the state
            if not curved:
                h = 10.0 * delta / abs(r)
            else:
                if not seconds:
                    second(mo, t, x, s, m)
                    raw(mo, abi.EVENT_RATES2, -1, t, x, s, m, rate2)
                    seconds = True
                r = rate2[ro + j]
                if r == 0.0 or math.isnan(r):
                    continue
                h = math.sqrt(20.0 * delta / abs(r))
            if r * direction <= 0 or cond[ro + j] < 0.5:
                continue
            xd, xdd = fields(mo, "xd xdd")
            for k in range(x.size):
                ahead[k] = x[k] + h * xd[k] + (0.5 * h * h * xdd[k] if curved else 0.0)
            outputs(mo, t + h, ahead, s, m)
            if not holds(mo, i, t + h, ahead, s, m, tol):
                candidates[n, 0], candidates[n, 1] = i, j
                n += 1
    if rated or n:
        probe(run)  # the workspace at the entry state again
    return n


@jit
def entry(run):
    """Enter the current mode vector at the current instant: the cascade (see the module
    docstring). Returns the reason to stop, or 0 once the cascade has settled and the
    invariants hold; the branches, the sliding surfaces and the workspace (:func:`probe`) are
    then those of the next segment."""
    mo = model_of(run)
    inst, dmode, dedge = fields(mo, "inst dmode dedge")
    F, I, m = fields(run, "F I m")
    skip, forced, pending = fields(run, "skip forced pending")
    entered, prior = fields(run, "entered prior")
    tol = field(run, "sf")[SF_TOL]
    N = inst.shape[0]
    width = field(mo, "dedge").shape[2]
    candidates = np.empty((N * width + 1, 2), dtype=np.int64)
    group = np.empty((N + 1, 2), dtype=np.int64)
    for taken in range(field(run, "si")[SI_CASCADE] + 1):
        t = F[F_T]
        code = choose(run)
        if code:
            return code
        chatters = slidable(run)
        chatter_i, chatter_k = -1, -1
        if chatters >= 0:  # no sliding motion: unless an edge leaves at once, it chatters
            chatter_i = field(run, "owners")[chatters]
            chatter_k = field(run, "sliding")[chatters] - inst[chatter_i, I_SO]
            I[I_NSL] = 0
        probe(run)
        value, size, cond = fields(mo, "raw size cond")
        n = 0
        for i in range(N):
            d, mode, ro = inst[i, I_DEF], m[i], inst[i, I_RO]
            for j in range(dmode[d, mode, M_EDGES]):
                if not dedge[d, mode, j, E_GUARD] or cond[ro + j] < 0.5:
                    continue
                v = value[ro + j]
                if not math.isfinite(v):
                    return stop(run, STOP_NOT_FINITE, i, j, t)
                if (pending[i] >> j) & 1:
                    fired = True
                elif (skip[i] >> j) & 1:
                    fired = False
                else:  # past its surface; an instance not entered: only if it jumped there
                    delta, direction = tolerance(tol, size[ro + j]), dedge[d, mode, j, E_DIRECTION]
                    fired = fires_at_entry(v, delta, direction) and (
                        entered[i] or not fires_at_entry(prior[ro + j], delta, direction)
                    )
                if fired:
                    candidates[n, 0], candidates[n, 1] = i, j
                    n += 1
        left = False
        if n == 0:
            n = leaving(run, candidates)
            left = n > 0
        size_group = _winner(run, candidates, n, group) if n else 0
        if size_group == 0:
            pending[:] = 0  # they belonged to this instant: a later one crosses anew
            if chatter_i >= 0:
                return stop(run, STOP_CHATTERING, chatter_i, chatter_k, t)
            return invariants(run, STOP_ENTERED)
        if taken == field(run, "si")[SI_CASCADE]:
            return stop(run, STOP_CASCADE, group[0, 0], group[0, 1], t)
        sources = m[group[:size_group, 0]].copy()
        code = take(run, group, size_group)
        if code:
            return code
        if left:  # on the boundary of two modes: not sent back by the other's leaving rule
            for q in range(size_group):  # (a self-loop is tested again: at a fixed point, a
                if m[group[q, 0]] != sources[q]:  # ball at rest on the floor, it is Zeno)
                    entered[group[q, 0]] = LEFT
        code = limited(run, t, False, WK_EDGE, group[0, 0], 0, group[0, 1])
        if code:
            return code
        skip[:] = 0
        forced[:] = math.nan
    return stop(run, STOP_CASCADE, -1, -1, F[F_T])


# -- the segment -----------------------------------------------------------------------------------
@jit
def setup_segment(run):
    """The event table of the segment that starts at the current instant (after
    :func:`entry`), and the events' values and rates there. Returns the reason to stop, or
    0."""
    mo = model_of(run)
    inst, dmode, dedge, dsurf = fields(mo, "inst dmode dedge dsurf")
    F, I, x, s, m = fields(run, "F I x s m")
    ev, jumps = fields(run, "ev jumps")
    sliding, owners = fields(run, "sliding owners")
    n_sliding = I[I_NSL]
    t = F[F_T]
    tol = field(run, "sf")[SF_TOL]
    value, size, rate, rate2 = fields(mo, "raw size rate rate2")
    F[F_T0] = t
    field(run, "bad")[0] = math.nan  # the flow's first non-finite value, in this segment
    rated = seconds = False
    ne = 0
    for i in range(inst.shape[0]):
        d, mode, ro, so = inst[i, I_DEF], m[i], inst[i, I_RO], inst[i, I_SO]
        n_edges, n_surfaces = dmode[d, mode, M_EDGES], dmode[d, mode, M_SURFACES]
        for j in range(n_edges):
            if not dedge[d, mode, j, E_GUARD]:
                continue
            delta = tolerance(tol, size[ro + j])
            v = value[ro + j]
            if not math.isfinite(v):
                return stop(run, STOP_NOT_FINITE, i, j, t)
            direction = dedge[d, mode, j, E_DIRECTION]
            shift, band, shown = 0.0, 0.0, math.nan
            if abs(v) <= delta:  # on its surface: the side it moves to
                if not rated:
                    all_rates(mo, t, x, s, m)
                    rated = True
                if rate[ro + j] == 0.0 and not seconds:
                    second(mo, t, x, s, m)
                    raw(mo, abi.EVENT_RATES2, -1, t, x, s, m, rate2)
                    seconds = True
                r2 = rate2[ro + j] if rate[ro + j] == 0.0 else 0.0
                if math.isnan(rate[ro + j]) or math.isnan(r2):
                    return stop(run, STOP_NOT_FINITE, i, j, t)
                moving = moves(rate[ro + j], r2)
                shift = v
                if moving == 0.0:  # tangent: a band around the surface
                    band, direction = 4.0 * delta, 1
                else:  # zero at the start, shown on the side it moves to
                    shown = delta if moving > 0 else -delta
            ev[ne, EV_INST], ev[ne, EV_RAW], ev[ne, EV_SHIFT] = i, j, shift
            ev[ne, EV_DIR], ev[ne, EV_BAND], ev[ne, EV_SHOWN] = direction, band, shown
            ev[ne, EV_DELTA], ev[ne, EV_KIND], ev[ne, EV_SIDE] = delta, K_EDGE, 0.0
            ne += 1
        if n_surfaces == 0:
            continue
        call(mo, abi.JUMPS, i, 0, t, x, s, m, jumps, ro)
        for k in range(n_surfaces):
            if not dsurf[d, mode, k, S_DYNAMIC] or jumps[ro + k] == 0.0:
                continue  # constant in the run, or no discontinuity for these parameters
            is_sliding = False
            for q in range(n_sliding):
                if sliding[q] == so + k:
                    is_sliding = True
            if is_sliding:
                continue
            delta = tolerance(tol, size[ro + n_edges + k])
            v = value[ro + n_edges + k]
            shift, band, shown, direction = 0.0, 0.0, math.nan, 0
            if abs(v) <= delta:  # on it: the branch chosen is the side the flow moves to
                shift = v
                if s[so + k] == 0.0:
                    band, direction = 4.0 * delta, 1
                else:
                    shown = delta if s[so + k] > 0 else -delta
            ev[ne, EV_INST], ev[ne, EV_RAW], ev[ne, EV_SHIFT] = i, n_edges + k, shift
            ev[ne, EV_DIR], ev[ne, EV_BAND], ev[ne, EV_SHOWN] = direction, band, shown
            ev[ne, EV_DELTA], ev[ne, EV_KIND], ev[ne, EV_SIDE] = delta, K_SURFACE, 0.0
            ne += 1
    for q in range(n_sliding):  # the sliding ends where an equivalent branch reaches 1 or -1
        for side in (1.0, -1.0):
            ev[ne, EV_INST], ev[ne, EV_RAW], ev[ne, EV_SHIFT] = owners[q], sliding[q], 0.0
            ev[ne, EV_DIR], ev[ne, EV_BAND], ev[ne, EV_SHOWN] = 0, 0.0, math.nan
            ev[ne, EV_DELTA], ev[ne, EV_KIND], ev[ne, EV_SIDE] = tol, K_SLIDE, side
            ne += 1
    I[I_NE] = ne
    I[I_LOCATED] = -1
    I[I_FINISHED] = 0
    if n_sliding:
        events_at(run, t, x, field(run, "g0"), field(run, "r0"), sliding_of(run))
    else:
        events_at(run, t, x, field(run, "g0"), field(run, "r0"), None)
    F[F_TPREV] = t
    field(run, "xp")[:] = x
    return 0


@jit
def equivalent(sliding, mo, t, y, s, m):
    """The equivalent branches of the run's sliding motion at ``(t, y)``
    (:func:`hybridrill.engine.model.slide`); ``sliding`` is ``None`` (no sliding: this is then
    compiled to nothing, and so is every call of it on the hot path) or ``(surfaces, owners,
    A, b)``."""
    if sliding is not None:
        slide(mo, t, y, s, m, sliding[0], sliding[1], sliding[2], sliding[3])


@jit
def sliding_of(run):
    """``run``'s sliding system as :func:`equivalent` takes it (only where there is one)."""
    n = field(run, "I")[I_NSL]
    return (field(run, "sliding")[:n], field(run, "owners")[:n], field(run, "A"), field(run, "b"))


@jit
def _prepare(run, t, y, sliding):
    """The outputs (and equivalent branches) at ``(t, y)`` for the segment's functions."""
    mo = model_of(run)
    equivalent(sliding, mo, t, y, field(run, "s"), field(run, "m"))
    outputs(mo, t, y, field(run, "s"), field(run, "m"))


@hot
def _value(ev, s, raw_values, inst, t0, q, t):
    """Event ``q`` of the segment, from the raw functions ``raw_values`` (``t0``: the
    segment's start)."""
    if t == t0 and not math.isnan(ev[q, EV_SHOWN]):
        return ev[q, EV_SHOWN]
    if ev[q, EV_KIND] == K_SLIDE:
        return s[int(ev[q, EV_RAW])] - ev[q, EV_SIDE]
    v = raw_values[inst[int(ev[q, EV_INST]), I_RO] + int(ev[q, EV_RAW])] - ev[q, EV_SHIFT]
    if ev[q, EV_BAND] > 0.0:
        v = abs(v) - ev[q, EV_BAND]
    return v


@jit
def value_one(run, q, t, y, sliding):
    """Event ``q`` of the segment at ``(t, y)``."""
    mo = model_of(run)
    _prepare(run, t, y, sliding)
    ev, s = fields(run, "ev s")
    if ev[q, EV_KIND] != K_SLIDE:
        raw(mo, abi.EVENTS, int(ev[q, EV_INST]), t, y, s, field(run, "m"), field(mo, "raw"))
    return _value(ev, s, field(mo, "raw"), field(mo, "inst"), field(run, "F")[F_T0], q, t)


@jit
def events_at(run, t, y, g, r, sliding):
    """Every event of the segment at ``(t, y)``: its value into ``g``, its time derivative
    into ``r`` (NaN for bands and the ends of sliding motions, which have none). Two passes of
    the evaluator: the rates (which evaluate the outputs and gather the inputs first), then the
    raw event functions on those inputs."""
    mo = model_of(run)
    s, m = fields(run, "s m")
    equivalent(sliding, mo, t, y, s, m)
    all_rates(mo, t, y, s, m)
    _events(run, t, y, g, r)


@jit
def events_after(run, t, y, f, g, r):
    """:func:`events_at` at the end ``(t, y)`` of a step of a segment without a sliding
    motion whose last evaluation of the flow, at that instant and state, gave ``f``: the
    outputs and inputs it evaluated are in the workspace still, so only the rates are evaluated
    (:func:`~hybridrill.engine.model.rates_at`), not the flow again."""
    s, m = fields(run, "s m")
    rates_at(model_of(run), t, y, s, m, f)
    _events(run, t, y, g, r)


@hot
def _events(run, t, y, g, r):
    """The rest of :func:`events_at` after the rates: the raw event functions, then every
    event's value and rate."""
    mo = model_of(run)
    ev, s, m = fields(run, "ev s m")
    raw_values, rate, inst = fields(mo, "raw rate inst")
    raw(mo, abi.EVENTS, -1, t, y, s, m, raw_values)
    t0 = field(run, "F")[F_T0]
    for q in range(field(run, "I")[I_NE]):
        g[q] = _value(ev, s, raw_values, inst, t0, q, t)
        if ev[q, EV_KIND] == K_SLIDE or ev[q, EV_BAND] > 0.0:
            r[q] = math.nan
        else:
            r[q] = rate[inst[int(ev[q, EV_INST]), I_RO] + int(ev[q, EV_RAW])]


@jit
def _at(run, q, t, step, sliding):
    """Event ``q`` at time ``t`` on the interpolant ``step`` of a step (the state there in
    ``run.work``, scratch)."""
    kind, rows, t_old, t_ref, h, y_old, coef = step
    y = field(run, "work")
    dense_at(kind, rows, t_old, t_ref, h, y_old, coef, t, y)
    return value_one(run, q, t, y, sliding)


@jit
def brentq(run, q, a, b, step, sliding):
    """A root of event ``q`` in ``[a, b]`` on a step's interpolant: scipy's ``brentq`` (its C
    code), ``xtol = rtol = 4 eps``, as :func:`scipy.integrate.solve_ivp` locates events; of
    the two ends of the last bracket, the one on the side of ``b``: the event happens at the
    first instant found where the function is on its surface or past it, so that the state
    the event continues from is never short of the surface (which would show a flow that
    starts there moving backwards, by rounding)."""
    xtol = 4.0 * EPS
    rtol = 4.0 * EPS
    xpre, xcur = a, b
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = _at(run, q, xpre, step, sliding)
    fcur = _at(run, q, xcur, step, sliding)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    far = math.copysign(1.0, fcur)
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur if fcur == 0.0 or math.copysign(1.0, fcur) == far else xblk
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _at(run, q, xcur, step, sliding)
    return xcur


@jit
def _earlier(run, t_old, end, step, sliding, found, which, at_event):
    """The earliest of the event ``(found, which)`` and the events of the part of a step up
    to ``end`` (``run.g1``, ``run.r1``: the values and rates at ``end``) that the signs at its
    ends do not show: a dip through zero and back (the cubic model of
    :mod:`hybridrill.guards.verify`), or, when ``end`` is the event found (``at_event``), a
    crossing of another event before it."""
    ev = field(run, "ev")
    ne = field(run, "I")[I_NE]
    g0, g1, r0, r1 = fields(run, "g0 g1 r0 r1")
    h = end - t_old
    best, first = found, which
    for q in range(ne):
        if q == which or ev[q, EV_BAND] > 0.0 or ev[q, EV_KIND] == K_SLIDE:
            continue
        delta, direction = ev[q, EV_DELTA], ev[q, EV_DIR]
        a0, a1 = g0[q], g1[q]
        if at_event:  # a crossing before the event found
            rising = direction >= 0 and a0 < -delta and a1 > delta
            falling = direction <= 0 and a0 > delta and a1 < -delta
            if rising or falling:
                root = brentq(run, q, t_old, end, step, sliding)
                if root < best:
                    best, first = root, q
                continue
        if not suspect(a0, a1, r0[q], r1[q], h):
            continue
        where = extremum(a0, a1, r0[q], r1[q], h)
        if not math.isfinite(where):
            continue
        middle = t_old + where * h
        low = _at(run, q, middle, step, sliding)
        if low * a0 >= 0.0 or abs(low) <= delta:
            continue  # the model dipped, the function did not (or only within its tolerance)
        into = 1 if a0 < 0.0 else -1
        if direction == 0 or direction == into:
            root = brentq(run, q, t_old, middle, step, sliding)
        else:
            root = brentq(run, q, middle, end, step, sliding)
        if root < best:
            best, first = root, q
    return best, first


@jit
def detect(run, t_old, t_new, y_new, step, sliding):
    """The first event in the step from ``t_old`` to ``t_new`` (the events' values and rates
    at ``t_old`` in ``run.g0``, ``run.r0``; ``step``: its interpolant): the events at the
    step's end (:func:`events_at`), then :func:`locate`.

    Returns
    -------
    float
        The time of the event (``inf``: none); then ``I[I_LOCATED]`` is its row, ``run.g1``
        and ``run.r1`` the events' values and rates there and ``run.xr`` the state. Without an
        event, ``run.g1``, ``run.r1`` are the values and rates at ``t_new``.
    """
    events_at(run, t_new, y_new, field(run, "g1"), field(run, "r1"), sliding)
    return locate(run, t_old, t_new, step, sliding)


@jit
def locate(run, t_old, t_new, step, sliding):
    """:func:`detect` once the events' values and rates at the step's end are in ``run.g1``,
    ``run.r1``: a sign change in an event's direction (the earliest root, as
    :func:`scipy.integrate.solve_ivp`), or, in the step and then in the part of it up to the
    event found, until nothing comes before it, a dip through zero and back that the signs at
    the ends do not show and a crossing before the one found (:func:`_earlier`)."""
    ev = field(run, "ev")
    ne = field(run, "I")[I_NE]
    g0, g1, r1 = fields(run, "g0 g1 r1")
    found = math.inf
    which = -1
    for q in range(ne):  # sign changes in the event's direction
        up = g0[q] <= 0.0 and g1[q] >= 0.0
        down = g0[q] >= 0.0 and g1[q] <= 0.0
        direction = ev[q, EV_DIR]
        if (direction > 0 and up) or (direction < 0 and down) or (direction == 0 and (up or down)):
            root = brentq(run, q, t_old, t_new, step, sliding)
            if root < found:
                found, which = root, q
    y = field(run, "xr")
    end, at_event = t_new, False
    while True:  # the part of the step up to the event found, until nothing comes before it
        found, which = _earlier(run, t_old, end, step, sliding, found, which, at_event)
        if which < 0:
            return math.inf
        if at_event and found >= end:
            break
        end, at_event = found, True
        dense_at(step[0], step[1], step[2], step[3], step[4], step[5], step[6], found, y)
        events_at(run, found, y, g1, r1, sliding)
    field(run, "I")[I_LOCATED] = which
    return found


@jit
def _left_through(run, q, cond):
    """Whether the band ``q`` of an edge's guard (a guard that stayed on its surface) was left
    on the guard's firing side with the state out of its instance's invariant: the state left
    its mode through that surface, and the edge fires."""
    mo = model_of(run)
    ev = field(run, "ev")
    inst, dmode, dedge = fields(mo, "inst dmode dedge")
    t, x, s, m = field(run, "F")[F_T], field(run, "x"), field(run, "s"), field(run, "m")
    i, j = int(ev[q, EV_INST]), int(ev[q, EV_RAW])
    d, ro = inst[i, I_DEF], inst[i, I_RO]
    if not dmode[d, m[i], M_INVARIANT] or cond[ro + j] < 0.5:
        return False
    raw(mo, abi.EVENTS, i, t, x, s, m, field(mo, "raw"))
    moved = field(mo, "raw")[ro + j] - ev[q, EV_SHIFT]
    if moved * dedge[d, m[i], j, E_DIRECTION] <= 0.0:
        return False
    return not holds(mo, i, t, x, s, m, field(run, "sf")[SF_TOL])


@jit
def after_segment(run):
    """What happens at the instant the segment stopped (it did not reach the end): the events
    that happened there (the located one, and every other that :func:`crossed` since the last
    step point), the invariants, then the winning edge with its partners (the other edges that
    happened stay pending for the next entry), or a restart in the same mode. Returns the
    reason to stop, or 0."""
    mo = model_of(run)
    inst = field(mo, "inst")
    F, I, x, s, m = fields(run, "F I x s m")
    ev, before, now = fields(run, "ev g0 g1")
    t, t_prev = F[F_T], F[F_TPREV]
    ne, located = I[I_NE], I[I_LOCATED]
    if I[I_NSL]:
        _prepare(run, t, x, sliding_of(run))
    else:
        _prepare(run, t, x, None)
    raw(mo, abi.CONDITIONS, -1, t, x, s, m, field(mo, "cond"))
    cond = field(mo, "cond")
    raw(mo, abi.EVENTS, -1, t, x, s, m, field(run, "prior"))  # before the event
    entered = field(run, "entered")
    entered[:] = 0
    happened = np.zeros(ne, dtype=np.bool_)
    N = inst.shape[0]
    candidates = np.empty((ne + 1, 2), dtype=np.int64)
    group = np.empty((N + 1, 2), dtype=np.int64)
    n = 0
    for q in range(ne):
        band = ev[q, EV_BAND] > 0.0
        if q != located and (
            band
            or not t_prev < t
            or not crossed(before[q], now[q], ev[q, EV_DELTA], int(ev[q, EV_DIR]))
        ):
            continue
        happened[q] = True
        i, j = int(ev[q, EV_INST]), int(ev[q, EV_RAW])
        if ev[q, EV_KIND] == K_EDGE and not band and cond[inst[i, I_RO] + j] > 0.5:
            candidates[n, 0], candidates[n, 1] = i, j
            n += 1
    exempt = -1  # a band left: its instance's invariant is the entry's to check
    if n == 0 and ev[located, EV_BAND] > 0.0:
        exempt = int(ev[located, EV_INST])
        if ev[located, EV_KIND] == K_EDGE and _left_through(run, located, cond):
            candidates[0, 0], candidates[0, 1] = exempt, int(ev[located, EV_RAW])
            n = 1
    code = invariants(run, STOP_LEFT, exempt)
    if code:
        return code
    size_group = _winner(run, candidates, n, group) if n else 0
    skip, forced, pending = fields(run, "skip forced pending")
    if size_group:
        i0, j0 = group[0, 0], group[0, 1]
        source = m[i0]
        code = take(run, group, size_group)
        if code:
            return code
        for c in range(n):  # the other edges that happened now fire at the entry
            i, j = candidates[c, 0], candidates[c, 1]
            participant = False
            for q in range(size_group):
                if group[q, 0] == i:
                    participant = True
            if not participant:
                pending[i] |= 1 << j
        skip[:] = 0
        forced[:] = math.nan
        return limited(run, t, True, WK_EDGE, i0, source, j0)
    crossings = 0
    skip[:] = 0
    forced[:] = math.nan
    for q in range(ne):
        if not happened[q]:
            continue
        band = ev[q, EV_BAND] > 0.0
        kind = ev[q, EV_KIND]
        i = int(ev[q, EV_INST])
        entered[i] = 1  # a restart enters the instances whose events happened
        if (kind == K_SURFACE or kind == K_SLIDE) and not band:
            crossings += 1
        if band and kind == K_EDGE:
            skip[i] |= 1 << int(ev[q, EV_RAW])
        if kind == K_SLIDE:
            forced[int(ev[q, EV_RAW])] = ev[q, EV_SIDE]
    I[I_CROSS] += crossings
    I[I_EVENTS] += crossings
    q = located
    i = int(ev[q, EV_INST])
    local = int(ev[q, EV_RAW])
    if ev[q, EV_KIND] == K_SLIDE:
        local -= inst[i, I_SO]
    what = (local * 3 + int(ev[q, EV_KIND])) * 2 + int(ev[q, EV_BAND] > 0.0)
    return limited(run, t, True, WK_RESTART, i, m[i], what)

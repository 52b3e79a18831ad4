"""The compiled event loop: the common path of :meth:`hybridrill.simulate._Run.loop`, in numba.

:func:`run` alternates segments (:func:`~hybridrill.compiled.integrator.segment`) and events
as the Python loop does, with the same rules (:mod:`hybridrill.guards.events`): the branches
of the surfaces at entry, the guards' values and zero tolerances, the entry cascade with its
priorities and conditions, the edges that leave a mode's invariant, the segment's events
(shifted, shown, inert surfaces left out), the simultaneity test, resets, and the event limits.
It records what it did in flat arrays (steps, dense output, segments, edges taken, events) that
:class:`hybridrill.compiled.backend.Kernel` turns into the run's pieces and mode trace.

Whatever is unusual goes back to Python: a surface the flow slides along, a function that
starts tangent to its surface (its second derivative is needed), a cascade at its limit, an
invariant violated, a reset or function that is not finite, an event limit reached, a failure
of the integrator, a mode outside the kernel's table. The loop then *hands back* at the last
instant where a mode was about to be entered (the *checkpoint*), dropping the partial work of
that iteration, and :mod:`hybridrill.simulate` goes on from there in Python for one event: it
does the same thing, with its diagnosis if the run must stop, and then calls the loop again.
The loop is model-independent (the model comes as the addresses of its C callbacks, see
:mod:`hybridrill.compiled.source`), so it is compiled once and cached by numba.
"""

import math

import numba
import numpy as np
from numba import types

from ..guards.events import crossed, fires_at_entry, tolerance
from .integrator import _call, _dense_at, _grow, _tableau, segment

__all__ = ["HANDBACK_REASONS", "run"]

_jit = numba.njit(cache=True, error_model="numpy")

# the model functions, in the order of the address tuple (source.CALLBACKS)
FLOW, VALUES, RATES, SIZES, CONDITIONS, INVARIANT, JUMPS, RESETS = range(8)
# columns of the guard table
TARGET, DIRECTION, PRIORITY, RESET = range(4)
FINISHED, PAUSED = -1, -2
CHUNK = 10_000
"""After this many steps the loop returns at its next checkpoint (``PAUSED``), so that what it
records is kept (or dropped, with ``dense=False``) as the run goes and memory stays bounded."""
HANDBACK_REASONS = (
    "sliding",
    "tangent",
    "cascade",
    "invariant",
    "not finite",
    "event limit",
    "solver",
    "mode table",
)
"""Why :func:`run` handed back to Python: ``reason`` indexes this tuple."""
(
    SLIDES,
    TANGENT_START,
    CASCADE_LIMIT,
    OUTSIDE_INVARIANT,
    NOT_FINITE,
    EVENT_LIMIT,
    SOLVER_FAILED,
    OUTSIDE_TABLE,
) = range(8)


# the crossing rules of hybridrill.guards.events, compiled from the same Python functions
_tolerance, _fires_at_entry, _crossed = (_jit(f) for f in (tolerance, fires_at_entry, crossed))


@_jit
def _finite(v):
    for i in range(v.size):
        if not math.isfinite(v[i]):
            return False
    return True


@_jit
def _branches(model, m, ng, ns, t, x, p, forced, guard_tol, sigma, raw, sizes):
    """:func:`hybridrill.guards.events.initial_branches` into ``sigma``; -1, or why not."""
    for i in range(sigma.size):
        sigma[i] = 0.0
    if ns == 0:
        return -1
    _call(model[SIZES], m, t, x, p, sigma, sizes)  # with the branches all 0, as in Python
    for i in range(ns):
        _call(model[VALUES], m, t, x, p, sigma, raw)
        v = raw[ng + i]
        if math.isnan(v):
            return NOT_FINITE
        if abs(v) > _tolerance(guard_tol, sizes[ng + i]):
            sigma[i] = 1.0 if v > 0 else -1.0
            continue
        if not math.isnan(forced[i]):
            sigma[i] = forced[i]
            continue
        sigma[i] = 1.0
        _call(model[RATES], m, t, x, p, sigma, raw)
        plus = raw[ng + i]
        sigma[i] = -1.0
        _call(model[RATES], m, t, x, p, sigma, raw)
        minus = raw[ng + i]
        if math.isnan(plus) or math.isnan(minus):
            return NOT_FINITE
        if plus > 0.0 and not minus < 0.0:
            sigma[i] = 1.0
        elif minus < 0.0 and not plus > 0.0:
            sigma[i] = -1.0
        elif plus < 0.0 and minus > 0.0:
            return SLIDES
        else:
            sigma[i] = 0.0
    return -1


@_jit
def _holds(model, m, t, x, p, tol, out):
    """Whether the (relaxed) invariant of mode ``m`` holds at ``(t, x)``."""
    _call(model[INVARIANT], m, t, x, p, tol, out)
    return out[0] > 0.5


@_jit
def _best(fired, guards, m, ng):
    """The firing guard of highest priority, the first of equals (-1 if none fires)."""
    best = -1
    for j in range(ng):
        if fired[j] and (best < 0 or guards[m, j, PRIORITY] > guards[m, best, PRIORITY]):
            best = j
    return best


@_jit
def _leaving(model, m, ng, t, x, p, sigma, skip, guards, values, deltas, cond, tol, scratch):
    """:meth:`hybridrill.simulate._Run.leaving` into ``fired``; -1, or why not."""
    rates, flow, ahead, out, fired = scratch
    _call(model[RATES], m, t, x, p, sigma, rates)
    _call(model[FLOW], m, t, x, p, sigma, flow)
    for j in range(ng):
        fired[j] = False
        direction = guards[m, j, DIRECTION]
        if (skip >> j) & 1 or direction == 0 or abs(values[j]) > deltas[j]:
            continue
        rate = rates[j]
        if math.isnan(rate):
            return NOT_FINITE
        if rate == 0.0:
            return TANGENT_START  # its second derivative decides: Python has it
        h = 10.0 * deltas[j] / abs(rate)
        if rate * direction <= 0 or cond[j] < 0.5:
            continue
        for i in range(x.size):
            ahead[i] = x[i] + h * flow[i]
        if not _holds(model, m, t + h, ahead, p, tol, out):
            fired[j] = True
    return -1


@_jit
def _events(model, m, t, x, p, sigma, tables, probe, tol, table):
    """The segment's events (:func:`hybridrill.guards.events.segment_events`) as rows of
    ``table``: raw index, shift, direction, band width, shown, zero tolerance. ``tables``: the
    modes', guards' and surfaces' tables and the inert surfaces; ``probe``: the raw functions
    at ``(t, x)``, the guards' zero tolerances, scratch for the rates, and the functions'
    scales; ``tol``: ``guard_tol``. Returns their number, or ``-1 - reason``."""
    modes, guards, dynamic, inert = tables
    values, deltas, rates, sizes = probe
    ng, ns = modes[m, 0], modes[m, 1]
    rated = False
    ne = 0
    for k in range(ng + ns):
        value = values[k]
        if k < ng:
            delta = deltas[k]
            direction = guards[m, k, DIRECTION]
        else:
            if not dynamic[m, k - ng] or inert[m, k - ng]:
                continue
            delta = _tolerance(tol, sizes[k])
            direction = 0
        if math.isnan(value):
            return -1 - NOT_FINITE
        table[ne, 0] = k
        table[ne, 1] = 0.0
        table[ne, 2] = direction
        table[ne, 3] = 0.0
        table[ne, 4] = math.nan
        table[ne, 5] = delta
        if abs(value) <= delta:  # on its surface as the segment starts
            if k < ng:  # the side the guard moves to
                if not rated:
                    _call(model[RATES], m, t, x, p, sigma, rates)
                    rated = True
                moving = rates[k]
                if math.isnan(moving):
                    return -1 - NOT_FINITE
                if moving == 0.0:
                    return -1 - TANGENT_START  # its second derivative decides: Python has it
            else:  # the branch chosen is the side the flow moves the state to
                moving = sigma[k - ng]
            table[ne, 1] = value
            if moving == 0.0:  # tangent: a band around the surface
                table[ne, 2] = 1.0
                table[ne, 3] = 4.0 * delta
            else:
                table[ne, 4] = delta if moving > 0 else -delta
        ne += 1
    return ne


@_jit
def _fit(a, need):
    while a.shape[0] < need:
        a = _grow(a)
    return a


@_jit
def _fit_int(a, need):
    while a.shape[0] < need:
        bigger = np.empty((2 * a.shape[0],) + a.shape[1:], dtype=np.int64)
        bigger[: a.shape[0]] = a
        a = bigger
    return a


@_jit
def _take(model, guards, m, j, t, x, p, sigma, after):
    """The state after the reset of guard ``j`` of mode ``m`` into ``after``; -1, or why the
    edge cannot be taken here."""
    e = guards[m, j, RESET]
    if e >= 0:
        _call(model[RESETS], e, t, x, p, sigma, after)
        if not _finite(after):
            return NOT_FINITE
    else:
        after[:] = x
    if guards[m, j, TARGET] < 0:
        return OUTSIDE_TABLE
    return -1


@_jit
def _limited(t, n_events, rate, times, n_rate, max_events, max_rate, window):
    """:meth:`hybridrill.guards.zeno.EventLimits.check` on the times of the events counted in
    the rate window (``times[:n_rate]``, room for one more): ``(exceeded, n_rate)``."""
    if n_events > max_events:
        return True, n_rate
    if not rate:
        return False, n_rate
    times[n_rate] = t
    n_rate += 1
    if n_rate < window:
        return False, n_rate
    return (t - times[n_rate - window]) * max_rate < window, n_rate


_INTS = types.int64[:, ::1]
_VECTOR = types.float64[::1]
KERNEL = types.Tuple(
    (types.UniTuple(types.intp, 8), types.int64, _INTS, types.int64[:, :, ::1], _INTS)
)
"""The model: the addresses of its functions, its most raw event functions, its tables."""
SETTINGS = types.Tuple(
    (types.float64,) * 4 + (types.int64, types.float64, types.int64, types.boolean)
)
"""``t_end, rtol, atol, max_step, method, guard_tol, max_cascade, check_invariants``."""
LIMITS = types.Tuple((types.int64, types.float64, types.int64))
"""``max_events, max_event_rate, rate_window``."""
_SIGNATURE = (KERNEL, _VECTOR, types.float64, _VECTOR, types.int64, types.int64, _VECTOR)
_SIGNATURE += (SETTINGS, LIMITS, types.int64, _VECTOR)


@numba.njit(_SIGNATURE, cache=True, error_model="numpy")
def run(kernel, p, t, x, m, skip, forced, settings, limits, n_events, recent):
    """Run the event loop from a mode about to be entered, to the end or a hand-back.

    Parameters
    ----------
    kernel : tuple
        ``(model, n_raw, modes, guards, dynamic)``: the addresses of the model functions
        (:data:`hybridrill.compiled.source.CALLBACKS`), the most raw event functions of a
        mode, and the tables below.
    modes : numpy.ndarray, shape (n_modes, 3)
        Per mode: its number of guards, of surfaces, and whether it has an invariant.
    guards : numpy.ndarray, shape (n_modes, max_guards, 4)
        Per guard: target mode (-1 outside the table), direction, priority, reset number (-1
        for none).
    dynamic : numpy.ndarray, shape (n_modes, max_surfaces)
        Whether each surface depends on time or the state.
    p : numpy.ndarray
        The parameters.
    t, x, m, skip, forced
        The checkpoint to start from: the time, the state, the mode to enter, the guards not
        to fire at entry (bits) and the branches forced on surfaces (NaN: none).
    settings : tuple
        The run's settings (:data:`SETTINGS`; ``method``: 0 RK45, 1 DOP853).
    limits, n_events, recent
        The event limits (:data:`LIMITS`), the events so far, and the times of the last
        ``window`` events counted in the rate window.

    Returns
    -------
    tuple
        ``(code, m, t, x, skip, forced, n_transitions, n_crossings)``: ``code`` is -1 when the
        run reached ``t_end`` (then ``m, t, x`` where it ended), -2 when the loop paused after
        :data:`CHUNK` steps, or the index of the reason in :data:`HANDBACK_REASONS` (then, as
        for a pause, the checkpoint to go on from); then the records:
        step times and states; the dense output's intervals (start, length, state, coefficients);
        one row per segment (mode, first and end step, first and end interval, flow
        evaluations); one per edge taken (time; mode, guard, target; state before and after);
        one per event (time; kind 0 edge or 1 restart, mode, the guard or the range of the
        restart's crossings in the next array, whether it counts in the window); the
        crossings of the restarts (``2 * raw index + 1 if a band was left``).
    """
    model, n_raw, modes, guards, dynamic = kernel
    t_end, rtol, atol, max_step, method, guard_tol, max_cascade, check_invariants = settings
    max_events, max_rate, window = limits
    n = x.size
    n_modes, n_guards = guards.shape[0], max(guards.shape[1], 1)
    n_surfaces = max(dynamic.shape[1], 1)
    tab = _tableau(method)
    n_coef = tab[5].shape[1] if method == 0 else tab[5].shape[0] + 3
    pt_t, pt_y = np.empty(256), np.empty((256, n))
    iv_t, iv_h = np.empty(256), np.empty(256)
    iv_y, iv_c = np.empty((256, n)), np.empty((256, n_coef, n))
    pieces = np.empty((16, 6), dtype=np.int64)
    tr_t, tr_i = np.empty(16), np.empty((16, 3), dtype=np.int64)
    tr_xb, tr_xa = np.empty((16, n)), np.empty((16, n))
    log_t, log_i = np.empty(16), np.empty((16, 5), dtype=np.int64)
    happened = np.empty(16, dtype=np.int64)
    times = np.empty(max(16, 2 * recent.size))
    times[: recent.size] = recent
    n_rate = recent.size
    n_pt = n_iv = n_pc = n_tr = n_log = n_hp = 0
    n_trans = n_cross = 0
    raw = np.empty(n_raw)
    rates = np.empty(n_raw)
    sizes = np.empty(n_raw)
    sigma = np.zeros(n_surfaces)
    deltas = np.empty(n_guards)
    cond = np.empty(n_guards)
    fired = np.zeros(n_guards, dtype=np.bool_)
    flow, ahead, after = np.empty(n), np.empty(n), np.empty(n)
    out = np.empty(1)
    tol = np.array([guard_tol])
    table = np.empty((n_guards + n_surfaces, 6))
    inert = np.zeros((n_modes, n_surfaces), dtype=np.bool_)
    inert_known = np.zeros(n_modes, dtype=np.bool_)
    no_force = np.full(n_surfaces, np.nan)
    x = x.copy()
    forced = forced.copy()
    code = FINISHED
    while True:
        if n_pt >= CHUNK:
            code = PAUSED
            break
        c_m, c_t, c_x, c_skip, c_forced = m, t, x.copy(), skip, forced.copy()
        c_counts = (n_pt, n_iv, n_pc, n_tr, n_log, n_hp, n_rate, n_trans, n_cross)
        need = n_tr + max_cascade + 2
        tr_t, tr_i, tr_xb, tr_xa = (
            _fit(tr_t, need),
            _fit_int(tr_i, need),
            _fit(tr_xb, need),
            _fit(tr_xa, need),
        )
        log_t, log_i = (
            _fit(log_t, n_log + max_cascade + 2),
            _fit_int(log_i, n_log + max_cascade + 2),
        )
        times = _fit(times, n_rate + 2)
        # -- enter the mode: the cascade (_Run.enter)
        code = FINISHED
        for taken in range(max_cascade + 1):
            ng, ns, has_invariant = modes[m, 0], modes[m, 1], modes[m, 2]
            code = _branches(model, m, ng, ns, t, x, p, forced, guard_tol, sigma, raw, sizes)
            if code >= 0:
                break
            _call(model[VALUES], m, t, x, p, sigma, raw)
            _call(model[SIZES], m, t, x, p, sigma, sizes)
            _call(model[CONDITIONS], m, t, x, p, sigma, cond)
            any_fired = False
            for j in range(ng):
                if math.isnan(raw[j]):
                    code = NOT_FINITE
                    break
                deltas[j] = _tolerance(guard_tol, sizes[j])
                fired[j] = (
                    not (skip >> j) & 1
                    and _fires_at_entry(raw[j], deltas[j], guards[m, j, DIRECTION])
                    and cond[j] > 0.5
                )
                any_fired = any_fired or fired[j]
            if code >= 0:
                break
            if not any_fired and has_invariant:
                scratch = (rates, flow, ahead, out, fired)
                code = _leaving(
                    model, m, ng, t, x, p, sigma, skip, guards, raw, deltas, cond, tol, scratch
                )
                if code >= 0:
                    break
                for j in range(ng):
                    any_fired = any_fired or fired[j]
            if not any_fired:
                if check_invariants and has_invariant and not _holds(model, m, t, x, p, tol, out):
                    code = OUTSIDE_INVARIANT
                break
            if taken == max_cascade:
                code = CASCADE_LIMIT
                break
            j = _best(fired, guards, m, ng)
            code = _take(model, guards, m, j, t, x, p, sigma, after)
            if code >= 0:
                break
            tr_t[n_tr] = t
            tr_i[n_tr, 0], tr_i[n_tr, 1], tr_i[n_tr, 2] = m, j, guards[m, j, TARGET]
            tr_xb[n_tr], tr_xa[n_tr] = x, after
            n_tr += 1
            n_trans += 1
            log_t[n_log] = t
            log_i[n_log, 0], log_i[n_log, 1], log_i[n_log, 2] = 0, m, j
            log_i[n_log, 3], log_i[n_log, 4] = 0, 0
            n_log += 1
            exceeded, n_rate = _limited(
                t, n_events + n_trans + n_cross, False, times, n_rate, max_events, max_rate, window
            )
            if exceeded:
                code = EVENT_LIMIT
                break
            m = guards[m, j, TARGET]
            x = after.copy()
            skip = 0
            forced = no_force
        if code < 0 and not t < t_end:
            break  # the run ends at this entry (its invariant was checked there)
        # -- the segment (_Run.integrate)
        if code < 0:
            if not inert_known[m]:
                _call(model[JUMPS], m, t, x, p, sigma, rates)
                for i in range(ns):
                    inert[m, i] = rates[i] == 0.0
                inert_known[m] = True
            probe = (raw, deltas, rates, sizes)
            ne = _events(
                model, m, t, x, p, sigma, (modes, guards, dynamic, inert), probe, guard_tol, table
            )
            if ne < 0:
                code = -1 - ne
        if code < 0:
            events = np.ascontiguousarray(table[:ne])
            status, located, nfev, ts, ys, d_t, d_h, d_y, d_c, hidden_t, hidden_k, ends = segment(
                model[FLOW],
                model[VALUES],
                model[RATES],
                n_raw,
                m,
                t,
                x,
                t_end,
                p,
                sigma,
                rtol,
                atol,
                max_step,
                method,
                events,
            )
            if status == -1:
                code = SOLVER_FAILED
        if code >= 0:  # hand back at the checkpoint, without this iteration's work
            n_pt, n_iv, n_pc, n_tr, n_log, n_hp, n_rate, n_trans, n_cross = c_counts
            m, t, x, skip, forced = c_m, c_t, c_x, c_skip, c_forced
            break
        # -- keep the segment, up to a hidden crossing (_Run.outcome)
        n_int = d_t.size
        keep = ts.size
        extra = 0
        if hidden_k >= 0:
            keep = np.searchsorted(ts, hidden_t)
            extra = 1
        pt_t, pt_y = _fit(pt_t, n_pt + keep + extra), _fit(pt_y, n_pt + keep + extra)
        pt_t[n_pt : n_pt + keep] = ts[:keep]
        pt_y[n_pt : n_pt + keep] = ys[:keep]
        if extra:
            i = min(max(np.searchsorted(ts, hidden_t) - 1, 0), n_int - 1)
            pt_t[n_pt + keep] = hidden_t
            _dense_at(method, hidden_t, d_t[i], d_h[i], d_y[i], d_c[i], pt_y[n_pt + keep])
        iv_t, iv_h = _fit(iv_t, n_iv + n_int), _fit(iv_h, n_iv + n_int)
        iv_y, iv_c = _fit(iv_y, n_iv + n_int), _fit(iv_c, n_iv + n_int)
        iv_t[n_iv : n_iv + n_int] = d_t
        iv_h[n_iv : n_iv + n_int] = d_h
        iv_y[n_iv : n_iv + n_int] = d_y
        iv_c[n_iv : n_iv + n_int] = d_c
        pieces = _fit_int(pieces, n_pc + 1)
        pieces[n_pc, 0], pieces[n_pc, 1], pieces[n_pc, 2] = m, n_pt, n_pt + keep + extra
        pieces[n_pc, 3], pieces[n_pc, 4], pieces[n_pc, 5] = n_iv, n_iv + n_int, nfev
        n_pc += 1
        n_pt += keep + extra
        n_iv += n_int
        last = n_pt - 1
        t_prev = pt_t[last - 1] if keep + extra > 1 else pt_t[last]
        t = pt_t[last]
        x = pt_y[last].copy()
        if status == 0 and hidden_k < 0:  # the end
            if check_invariants and has_invariant and not _holds(model, m, t, x, p, tol, out):
                code = OUTSIDE_INVARIANT
                n_pt, n_iv, n_pc, n_tr, n_log, n_hp, n_rate, n_trans, n_cross = c_counts
                m, t, x, skip, forced = c_m, c_t, c_x, c_skip, c_forced
            break
        # -- the event (_Run.loop)
        at = hidden_k if hidden_k >= 0 else located
        _call(model[CONDITIONS], m, t, x, p, sigma, cond)
        for j in range(ng):
            fired[j] = False
        happened = _fit_int(happened, n_hp + ne)
        first = n_hp
        band_bits = 0
        crossings = 0
        for k in range(ne):
            band = events[k, 3] > 0.0
            if k != at and (
                band
                or not t_prev < t
                or not _crossed(ends[0][k], ends[1][k], events[k, 5], events[k, 2])
            ):
                continue
            r = int(events[k, 0])
            happened[n_hp] = 2 * r + band
            n_hp += 1
            if band:
                if r < ng:
                    band_bits |= 1 << r
            else:
                if r < ng:
                    fired[r] = cond[r] > 0.5
                else:
                    crossings += 1
        if check_invariants and has_invariant and not _holds(model, m, t, x, p, tol, out):
            code = OUTSIDE_INVARIANT
        j = _best(fired, guards, m, ng)
        if code < 0 and j >= 0:
            code = _take(model, guards, m, j, t, x, p, sigma, after)
        if code < 0:
            log_t[n_log] = t
            log_i[n_log, 1], log_i[n_log, 4] = m, 1
            if j >= 0:
                tr_t[n_tr] = t
                tr_i[n_tr, 0], tr_i[n_tr, 1], tr_i[n_tr, 2] = m, j, guards[m, j, TARGET]
                tr_xb[n_tr], tr_xa[n_tr] = x, after
                n_tr += 1
                n_trans += 1
                log_i[n_log, 0], log_i[n_log, 2], log_i[n_log, 3] = 0, j, 0
                m = guards[m, j, TARGET]
                x = after.copy()
                skip = 0
            else:
                n_cross += crossings
                log_i[n_log, 0], log_i[n_log, 2], log_i[n_log, 3] = 1, first, n_hp
                skip = band_bits  # the bands of guards left
            n_log += 1
            forced = no_force
            exceeded, n_rate = _limited(
                t, n_events + n_trans + n_cross, True, times, n_rate, max_events, max_rate, window
            )
            if exceeded:
                code = EVENT_LIMIT
        if code >= 0:
            n_pt, n_iv, n_pc, n_tr, n_log, n_hp, n_rate, n_trans, n_cross = c_counts
            m, t, x, skip, forced = c_m, c_t, c_x, c_skip, c_forced
            break
    return (
        code,
        m,
        t,
        x,
        skip,
        forced,
        n_trans,
        n_cross,
        pt_t[:n_pt],
        pt_y[:n_pt],
        iv_t[:n_iv],
        iv_h[:n_iv],
        iv_y[:n_iv],
        iv_c[:n_iv],
        pieces[:n_pc],
        tr_t[:n_tr],
        tr_i[:n_tr],
        tr_xb[:n_tr],
        tr_xa[:n_tr],
        log_t[:n_log],
        log_i[:n_log],
        happened[:n_hp],
    )


_MANY = (KERNEL, types.float64[:, ::1], types.float64, types.float64[:, ::1], types.int64)
_MANY += (SETTINGS, LIMITS)


@numba.njit(_MANY, cache=True, error_model="numpy")
def run_many(kernel, P, t, X, m, settings, limits):
    """:func:`run` for many parameter points in one call: point ``i`` has parameters ``P[i]``
    and starts in mode ``m`` at ``(t, X[i])``, with no events yet. Returns the list of their
    :func:`run` results."""
    records = []
    forced = np.full(max(kernel[4].shape[1], 1), np.nan)
    none = np.empty(0)
    for i in range(P.shape[0]):
        point = (P[i].copy(), t, X[i].copy(), m, 0, forced, settings, limits, 0, none)
        records.append(run(kernel, *point))
    return records

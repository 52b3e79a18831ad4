"""The compiled segment integrator: scipy's ``solve_ivp`` with terminal events, in numba.

:func:`segment` is :func:`scipy.integrate.solve_ivp` with terminal events, for one mode,
step for step: the same explicit Runge-Kutta pairs (RK45, DOP853) with the same tableaus
(taken from scipy's own classes), the same initial step, error norm and step-size control
(safety 0.9, factors 0.2 to 10, the smallest step ten spacings of ``t``), the same dense
output, the same event test (a sign change of the event function between the ends of a step,
in the event's direction) and the same root finder (Brent's method as in scipy's C code,
``xtol = rtol = 4 eps``) on the step's dense output. It then looks for the crossings that the
end-point test cannot see, as :mod:`hybridrill.guards.verify` does for scipy's segments.

The integrator is compiled once (numba's on-disk cache keeps it across processes) and knows
nothing of any model: the model comes in as the addresses of three C functions of the
signature :data:`MODEL_FUNCTION` (compiled by :mod:`hybridrill.compiled.source`): ``flow``,
``event_values`` (the raw event functions of the mode: its guards, then its surfaces) and
``event_rates`` (their time derivatives along the flow), each ``f(m, t, x, p, s, out)`` for
mode ``m``.

The events of a segment are raw functions as the segment sees them (see
:mod:`hybridrill.guards.events`): event ``k`` is raw function ``raw_index[k]`` minus
``shift[k]`` (a function on its surface at the start, shifted to be exactly zero there), or,
for a band (``band[k] > 0``), ``|raw - shift| - band``; at the segment's first instant it
shows ``shown[k]`` where that is not NaN.
"""

import math

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core.extending import intrinsic
from scipy.integrate import DOP853, RK45

__all__ = ["MODEL_FUNCTION", "segment", "interpolate"]

_VECTOR = types.float64[::1]
_POINTER = types.CPointer(types.float64)
MODEL_FUNCTION = types.void(types.int64, types.float64, _POINTER, _POINTER, _POINTER, _POINTER)
"""The C signature of a model function ``f(m, t, x, p, s, out)`` (the vectors as pointers to
their data)."""


@intrinsic
def _call(typingctx, address, m, t, x, p, s, out):
    """Call the model function at ``address`` with the data of four contiguous vectors: a
    plain C call, so that the integrator, compiled once, runs any model."""
    for vector in (x, p, s, out):
        if not (isinstance(vector, types.Array) and vector.ndim == 1 and vector.layout == "C"):
            raise numba.core.errors.TypingError(f"expected a contiguous vector, got {vector}")
    signature = types.void(types.intp, types.int64, types.float64, x, p, s, out)

    def codegen(context, builder, signature, arguments):
        where, mode, time, *vectors = arguments
        data = [
            context.make_array(kind)(context, builder, value=value).data
            for kind, value in zip(signature.args[3:], vectors)
        ]
        double = ir.DoubleType().as_pointer()
        kind = ir.FunctionType(ir.VoidType(), [ir.IntType(64), ir.DoubleType(), *[double] * 4])
        builder.call(builder.inttoptr(where, kind.as_pointer()), [mode, time, *data])
        return context.get_dummy_value()

    return signature, codegen


_jit = numba.njit(cache=True, error_model="numpy")


def _constant(table) -> tuple:
    """A tableau as nested tuples: compile-time constants that numba's cache can keep (it
    does not cache functions that read global arrays)."""
    table = np.asarray(table, dtype=float)
    return tuple(map(float, table)) if table.ndim == 1 else tuple(map(_constant, table))


RK45_A, RK45_B, RK45_C, RK45_E, RK45_P = map(_constant, (RK45.A, RK45.B, RK45.C, RK45.E, RK45.P))
DOP853_A, DOP853_B, DOP853_C = map(_constant, (DOP853.A, DOP853.B, DOP853.C))
DOP853_E3, DOP853_E5, DOP853_D = map(_constant, (DOP853.E3, DOP853.E5, DOP853.D))
DOP853_A_EXTRA, DOP853_C_EXTRA = map(_constant, (DOP853.A_EXTRA, DOP853.C_EXTRA))

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
EPS = np.finfo(np.float64).eps
RUNNING, FINISHED, EVENT, FAILED = 2, 0, 1, -1


@_jit
def _tableau(method):
    """``(A, B, C, E, E3, P, A_EXTRA, C_EXTRA)`` of a method as arrays (RK45: ``E3`` zeros
    and no extra stages; DOP853: ``E`` is ``E5`` and ``P`` is ``D``)."""
    if method == 0:
        return (
            np.array(RK45_A),
            np.array(RK45_B),
            np.array(RK45_C),
            np.array(RK45_E),
            np.zeros(len(RK45_E)),
            np.array(RK45_P),
            np.zeros((0, 0)),
            np.zeros(0),
        )
    return (
        np.array(DOP853_A),
        np.array(DOP853_B),
        np.array(DOP853_C),
        np.array(DOP853_E5),
        np.array(DOP853_E3),
        np.array(DOP853_D),
        np.array(DOP853_A_EXTRA),
        np.array(DOP853_C_EXTRA),
    )


@_jit
def _rms(v):
    total = 0.0
    for i in range(v.size):
        total += v[i] * v[i]
    return math.sqrt(total / v.size)


@_jit
def _initial_step(model, m, t0, y0, f0, t_bound, max_step, rtol, atol, order, p, s):
    """scipy's ``select_initial_step`` (one evaluation of the flow)."""
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y0) * rtol
    d0 = _rms(y0 / scale)
    d1 = _rms(f0 / scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = np.empty(y0.size)
    _call(model[0], m, t0 + h0, y0 + h0 * f0, p, s, f1)
    d2 = _rms((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, interval, max_step)


@_jit
def _stages(model, m, t, y, h, A, C, first, last, offset, K, p, s, work):
    """Stages ``first`` to ``last - 1`` of an explicit Runge-Kutta step into ``K``; stage
    ``st`` uses row ``st - offset`` of ``A`` and ``C``."""
    n = y.size
    for st in range(first, last):
        for i in range(n):
            acc = 0.0
            for j in range(st):
                acc += K[j, i] * A[st - offset, j]
            work[i] = y[i] + acc * h
        _call(model[0], m, t + C[st - offset] * h, work, p, s, K[st])


@_jit
def _error_norm(method, K, h, scale, n_stages, E, E3):
    n = scale.size
    if method == 0:
        total = 0.0
        for i in range(n):
            acc = 0.0
            for j in range(n_stages + 1):
                acc += K[j, i] * E[j]
            e = acc * h / scale[i]
            total += e * e
        return math.sqrt(total / n)
    err5 = 0.0
    err3 = 0.0
    for i in range(n):
        a5 = 0.0
        a3 = 0.0
        for j in range(n_stages + 1):
            a5 += K[j, i] * E[j]
            a3 += K[j, i] * E3[j]
        a5 /= scale[i]
        a3 /= scale[i]
        err5 += a5 * a5
        err3 += a3 * a3
    if err5 == 0.0 and err3 == 0.0:
        return 0.0
    return abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)


@_jit
def _dense_coefficients(model, method, m, t_old, h, y_old, y, f, K, p, s, work, out, tab):
    """The step's dense-output coefficients into ``out`` (DOP853: three more stages)."""
    n = y.size
    P = tab[5]  # RK45's P, DOP853's D
    if method == 0:  # Q = K.T @ P, y(x) = y_old + h * sum_j Q[:, j] x^(j+1)
        for j in range(P.shape[1]):
            for i in range(n):
                acc = 0.0
                for k in range(P.shape[0]):
                    acc += K[k, i] * P[k, j]
                out[j, i] = acc
        return 0
    _stages(model, m, t_old, y_old, h, tab[6], tab[7], 13, 16, 13, K, p, s, work)
    for i in range(n):
        delta = y[i] - y_old[i]
        out[0, i] = delta
        out[1, i] = h * K[0, i] - delta
        out[2, i] = 2.0 * delta - h * (f[i] + K[0, i])
        for r in range(P.shape[0]):
            acc = 0.0
            for k in range(P.shape[1]):
                acc += P[r, k] * K[k, i]
            out[3 + r, i] = h * acc
    return 3


@_jit
def _dense_at(method, tt, t_old, h, y_old, coef, out):
    x = (tt - t_old) / h
    n = y_old.size
    if method == 0:
        for i in range(n):
            acc = 0.0
            power = 1.0
            for j in range(coef.shape[0]):
                power *= x
                acc += coef[j, i] * power
            out[i] = y_old[i] + h * acc
        return
    rows = coef.shape[0]
    for i in range(n):
        acc = 0.0
        for r in range(rows):
            acc += coef[rows - 1 - r, i]
            if r % 2 == 0:
                acc *= x
            else:
                acc *= 1.0 - x
        out[i] = acc + y_old[i]


@numba.njit(
    (types.int64, _VECTOR, _VECTOR, _VECTOR, types.float64[:, ::1])
    + (types.float64[:, :, ::1], types.float64[:, ::1]),
    cache=True,
    error_model="numpy",
)
def interpolate(method, times, t_old, h, y_old, coef, out):
    """The dense output of a segment at ``times`` into the rows of ``out``: interval ``i``,
    ``(t_old[i], t_old[i + 1]]``, by the interpolant of its step (outside, the nearest)."""
    last = t_old.size - 1
    for i in range(times.size):
        k = min(max(np.searchsorted(t_old, times[i]) - 1, 0), last)
        _dense_at(method, times[i], t_old[k], h[k], y_old[k], coef[k], out[i])


@_jit
def _values(model, m, t, y, p, s, t0, raw_index, shift, band, shown, raw, out):
    """The segment's event functions at ``(t, y)`` into ``out``."""
    _call(model[1], m, t, y, p, s, raw)
    for k in range(raw_index.size):
        if t == t0 and not math.isnan(shown[k]):
            out[k] = shown[k]
            continue
        v = raw[raw_index[k]] - shift[k]
        if band[k] > 0.0:
            v = abs(v) - band[k]
        out[k] = v


@_jit
def _rates(model, m, t, y, p, s, raw_index, raw, out):
    _call(model[2], m, t, y, p, s, raw)
    for k in range(raw_index.size):
        out[k] = raw[raw_index[k]]


@_jit
def _event_at(model, k, method, m, tt, t_old, h, y_old, coef, p, s, t0, ev, work, raw, values):
    raw_index, shift, band, shown = ev
    _dense_at(method, tt, t_old, h, y_old, coef, work)
    _values(model, m, tt, work, p, s, t0, raw_index, shift, band, shown, raw, values)
    return values[k]


@_jit
def _brentq(model, k, a, b, method, m, t_old, h, y_old, coef, p, s, t0, ev, work, raw, values):
    """scipy's ``brentq`` (its C code) for event ``k`` on one step's dense output."""
    xtol = 4.0 * EPS
    rtol = 4.0 * EPS
    xpre, xcur = a, b
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = _event_at(
        model, k, method, m, xpre, t_old, h, y_old, coef, p, s, t0, ev, work, raw, values
    )
    fcur = _event_at(
        model, k, method, m, xcur, t_old, h, y_old, coef, p, s, t0, ev, work, raw, values
    )
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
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
            return xcur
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
        fcur = _event_at(
            model, k, method, m, xcur, t_old, h, y_old, coef, p, s, t0, ev, work, raw, values
        )
    return xcur


@_jit
def _extremum(g0, g1, d0, d1, h):
    """Where in ``[0, 1]`` (or NaN) the cubic Hermite model of one step has its extremum
    nearest zero (:func:`hybridrill.guards.verify.hidden_crossing`, for one step)."""
    a = 2.0 * (g0 - g1) + h * (d0 + d1)
    b = 3.0 * (g1 - g0) - h * (2.0 * d0 + d1)
    c = h * d0
    if abs(a) > 1e-12 * (abs(b) + abs(c)):
        disc = math.sqrt(max(b * b - 3.0 * a * c, 0.0))
        r1 = (-b - disc) / (3.0 * a)
        r2 = (-b + disc) / (3.0 * a)
    else:
        r1 = r2 = -c / (2.0 * b)
    best = math.nan
    best_value = math.inf
    for r in (r1, r2):
        if r > 0.0 and r < 1.0:
            toward = (((a * r + b) * r + c) * r + g0) * math.copysign(1.0, g0)
            if g0 == 0.0:
                toward = 0.0
            if toward < best_value:
                best = r
                best_value = toward
    return best


@_jit
def _hidden(model, method, m, p, s, t0, ev, direction, delta, located, steps, scratch):
    """The earliest crossing the end-point test missed, as ``(t, k)`` (``(inf, -1)`` if none):
    :func:`hybridrill.guards.verify.hidden_crossing` and ``unseen_crossing`` for every event
    but the bands, on the segment's steps (``ts, gv, gr, d_t, d_h, d_y, d_c``)."""
    ts, gv, gr, d_t, d_h, d_y, d_c = steps
    work, raw, values = scratch
    found = math.inf
    which = -1
    band = ev[2]
    for k in range(direction.size):
        if band[k] > 0.0:
            continue
        for i in range(ts.size - 1):  # a dip through zero and back within one step
            g0, g1, r0, r1 = gv[i, k], gv[i + 1, k], gr[i, k], gr[i + 1, k]
            start, end = ts[i], ts[i + 1]
            if start >= found:
                break
            if not (g0 * g1 > 0.0 and end > start and r0 * r1 < 0.0 and r0 * g0 < 0.0):
                continue
            x = _extremum(g0, g1, r0, r1, end - start)
            if not math.isfinite(x):
                continue
            middle = start + x * (end - start)
            dt, dh, dy, dc = d_t[i], d_h[i], d_y[i], d_c[i]
            low = _event_at(
                model, k, method, m, middle, dt, dh, dy, dc, p, s, t0, ev, work, raw, values
            )
            if low * g0 >= 0.0 or abs(low) <= delta[k]:
                continue
            into = 1 if g0 < 0.0 else -1
            a, b = (start, middle) if direction[k] == 0 or direction[k] == into else (middle, end)
            when = _brentq(
                model, k, a, b, method, m, dt, dh, dy, dc, p, s, t0, ev, work, raw, values
            )
            if when < found:
                found = when
                which = k
            break
        if k == located:
            continue
        for i in range(ts.size - 1):  # a sign change before the event the segment stopped at
            g0, g1 = gv[i, k], gv[i + 1, k]
            if ts[i] >= found:
                break
            rising = direction[k] >= 0 and g0 < -delta[k] and g1 > delta[k]
            falling = direction[k] <= 0 and g0 > delta[k] and g1 < -delta[k]
            if rising or falling:
                dt, dh, dy, dc = d_t[i], d_h[i], d_y[i], d_c[i]
                when = _brentq(
                    model,
                    k,
                    ts[i],
                    ts[i + 1],
                    method,
                    m,
                    dt,
                    dh,
                    dy,
                    dc,
                    p,
                    s,
                    t0,
                    ev,
                    work,
                    raw,
                    values,
                )
                if when < found:
                    found = when
                    which = k
                break
    return found, which


@_jit
def _grow(a):
    bigger = np.empty((2 * a.shape[0],) + a.shape[1:])
    bigger[: a.shape[0]] = a
    return bigger


_SIGNATURE = (
    # flow, event_values, event_rates, n_raw, m
    (types.intp, types.intp, types.intp, types.int64, types.int64)
    # t0, y0, t_bound, p, s
    + (types.float64, _VECTOR, types.float64, _VECTOR, _VECTOR)
    # rtol, atol, max_step, method, events
    + (types.float64, types.float64, types.float64, types.int64, types.float64[:, ::1])
)


@numba.njit(_SIGNATURE, cache=True, error_model="numpy")
def segment(
    flow,
    event_values,
    event_rates,
    n_raw,
    m,
    t0,
    y0,
    t_bound,
    p,
    s,
    rtol,
    atol,
    max_step,
    method,
    events,
):
    """Integrate mode ``m`` from ``(t0, y0)`` to ``t_bound`` or its first event.

    Parameters
    ----------
    flow, event_values, event_rates : int
        Addresses of the model functions (:data:`MODEL_FUNCTION`).
    n_raw : int
        The most raw event functions of a mode (the size of their output vector).
    m : int
        The mode.
    t0, y0, t_bound : float, numpy.ndarray, float
        Start, initial state, end.
    p, s : numpy.ndarray
        Parameters and branches.
    rtol, atol, max_step : float
        As for ``solve_ivp``.
    method : int
        0 RK45, 1 DOP853.
    events : numpy.ndarray, shape (n_events, 6)
        The events, one per row: raw index, shift, direction, band, shown (see the module
        docstring) and zero tolerance.

    Returns
    -------
    status : int
        0 reached ``t_bound``, 1 stopped at an event, -1 the step size underflowed.
    located : int
        The event stopped at (-1 for none).
    nfev : int
        Evaluations of the flow.
    ts, ys, values, rates : numpy.ndarray
        The step times, states, event values and event rates at those times.
    t_old, h, y_old, coef : numpy.ndarray
        One dense interpolant per interval ``(ts[i], ts[i + 1]]``.
    hidden_t, hidden_k : float, int
        The earliest crossing the end-point test missed and its event (``inf, -1``: none).
    ends : (numpy.ndarray, numpy.ndarray)
        The events' values at the last two points of the segment as it ends (at a hidden
        crossing, if there is one), for the simultaneity test.
    """
    model = (flow, event_values, event_rates)
    raw_index = events[:, 0].astype(np.int64)
    shift, band = events[:, 1].copy(), events[:, 3].copy()
    shown, delta = events[:, 4].copy(), events[:, 5].copy()
    direction = events[:, 2].astype(np.int64)
    n = y0.size
    ne = raw_index.size
    tab = _tableau(method)
    A, B, C = tab[0], tab[1], tab[2]
    n_stages = A.shape[0]
    if method == 0:
        order, n_coef = 4, tab[5].shape[1]
    else:
        order, n_coef = 7, tab[5].shape[0] + 3
    ev = (raw_index, shift, band, shown)
    cap = 64
    ts = np.empty(cap)
    ys = np.empty((cap, n))
    gv = np.empty((cap, ne))
    gr = np.empty((cap, ne))
    d_t = np.empty(cap)
    d_h = np.empty(cap)
    d_y = np.empty((cap, n))
    d_c = np.empty((cap, n_coef, n))
    raw = np.empty(n_raw)
    values = np.empty(ne)
    g = np.empty(ne)
    g_new = np.empty(ne)
    work = np.empty(n)
    K = np.empty((16, n))
    f = np.empty(n)
    f_new = np.empty(n)
    y_new = np.empty(n)
    y = y0.copy()
    t = t0
    _call(model[0], m, t, y, p, s, f)
    h_abs = _initial_step(model, m, t, y, f, t_bound, max_step, rtol, atol, order, p, s)
    nfev = 2
    exponent = -1.0 / (order + 1)
    ts[0] = t
    ys[0] = y
    _values(model, m, t, y, p, s, t0, raw_index, shift, band, shown, raw, g)
    gv[0] = g
    _rates(model, m, t, y, p, s, raw_index, raw, values)
    gr[0] = values
    npt = 1
    status = RUNNING
    located = -1
    while status == RUNNING:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        t_new = t
        h = 0.0
        while not accepted:
            if h_abs < min_step:
                status = FAILED
                break
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                K[0, i] = f[i]
            _stages(model, m, t, y, h, A, C, 1, n_stages, 0, K, p, s, work)
            for i in range(n):
                acc = 0.0
                for j in range(n_stages):
                    acc += K[j, i] * B[j]
                y_new[i] = y[i] + h * acc
            _call(model[0], m, t + h, y_new, p, s, f_new)
            for i in range(n):
                K[n_stages, i] = f_new[i]
            nfev += n_stages
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            error = _error_norm(method, K, h, scale, n_stages, tab[3], tab[4])
            if error < 1.0:
                if error == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * error**exponent)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                factor = SAFETY * error**exponent
                if not factor > MIN_FACTOR:  # also for a NaN error: reject and shrink
                    factor = MIN_FACTOR
                h_abs *= factor
                rejected = True
        if status == FAILED:
            break
        if npt == ts.shape[0]:
            ts, ys, gv, gr = _grow(ts), _grow(ys), _grow(gv), _grow(gr)
            d_t, d_h, d_y, d_c = _grow(d_t), _grow(d_h), _grow(d_y), _grow(d_c)
        slot = npt - 1  # the interpolant of this step
        d_t[slot] = t
        d_h[slot] = h
        d_y[slot] = y
        nfev += _dense_coefficients(
            model, method, m, t, h, y, y_new, f_new, K, p, s, work, d_c[slot], tab
        )
        t_old = t
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = f_new[i]
        if t - t_bound >= 0:
            status = FINISHED
        _values(model, m, t, y, p, s, t0, raw_index, shift, band, shown, raw, g_new)
        root = np.inf
        for k in range(ne):
            up = g[k] <= 0.0 and g_new[k] >= 0.0
            down = g[k] >= 0.0 and g_new[k] <= 0.0
            if (
                (direction[k] > 0 and up)
                or (direction[k] < 0 and down)
                or (direction[k] == 0 and (up or down))
            ):
                r = _brentq(
                    model,
                    k,
                    t_old,
                    t,
                    method,
                    m,
                    d_t[slot],
                    d_h[slot],
                    d_y[slot],
                    d_c[slot],
                    p,
                    s,
                    t0,
                    ev,
                    work,
                    raw,
                    values,
                )
                if r < root:
                    root = r
                    located = k
        for k in range(ne):
            g[k] = g_new[k]
        t_point = t
        if located >= 0:
            status = EVENT
            t_point = root
            _dense_at(method, root, d_t[slot], d_h[slot], d_y[slot], d_c[slot], work)
            if npt > 1 and ts[npt - 1] == root:
                break  # scipy keeps no zero-length interval
            ys[npt] = work
            _values(model, m, root, work, p, s, t0, raw_index, shift, band, shown, raw, values)
            gv[npt] = values
            _rates(model, m, root, work, p, s, raw_index, raw, values)
        else:
            ys[npt] = y
            gv[npt] = g_new
            _rates(model, m, t, y, p, s, raw_index, raw, values)
        gr[npt] = values
        ts[npt] = t_point
        npt += 1
    n_int = max(npt - 1, 0)
    ts, ys, gv, gr = ts[:npt], ys[:npt], gv[:npt], gr[:npt]
    d_t, d_h, d_y, d_c = d_t[:n_int], d_h[:n_int], d_y[:n_int], d_c[:n_int]
    hidden_t, hidden_k = math.inf, -1
    if status != FAILED:
        steps = (ts, gv, gr, d_t, d_h, d_y, d_c)
        hidden_t, hidden_k = _hidden(
            model, method, m, p, s, t0, ev, direction, delta, located, steps, (work, raw, values)
        )
    # the events at the segment's last two points, where it ends (a hidden crossing cuts it)
    before = np.zeros(ne)
    after = np.zeros(ne)
    if hidden_k >= 0:
        i = max(np.searchsorted(ts, hidden_t) - 1, 0)  # the interval that holds it
        before[:] = gv[i]
        _dense_at(method, hidden_t, d_t[i], d_h[i], d_y[i], d_c[i], work)
        _values(model, m, hidden_t, work, p, s, t0, raw_index, shift, band, shown, raw, after)
    elif status != FAILED:
        before[:] = gv[max(npt - 2, 0)]
        after[:] = gv[npt - 1]
    ends = (before, after)
    return status, located, nfev, ts, ys, d_t, d_h, d_y, d_c, hidden_t, hidden_k, ends

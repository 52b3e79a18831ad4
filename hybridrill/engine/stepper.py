"""The native segment integrator: scipy's explicit Runge-Kutta pairs, one step at a time.

:func:`step` is one accepted step of :class:`scipy.integrate.RK45` or
:class:`scipy.integrate.DOP853`, with the same tableaus (taken from scipy's classes), initial
step (:func:`initial_step`), error norm, step-size control (safety 0.9, factors 0.2 to 10, the
smallest step ten spacings of ``t``) and dense output (:func:`interpolant`, in the form of
:mod:`hybridrill.engine.dense`). It keeps no state of its own: the time, state, last flow and
step size live in the run's arrays, so that a segment can be paused between two steps and
resumed. The flow is the composed model's (:func:`hybridrill.engine.model.flow`); where it is
not finite (``log`` of a negative number), the error norm is NaN, the step is rejected and
shrunk, and if that goes on the step size underflows: the segment fails, as scipy's would.

This is the integrator of the compiled backend; the scipy backend drives scipy's own solvers
through the same contract (:mod:`hybridrill.engine.loop`).
"""

import functools
import math

import numpy as np
from scipy.integrate import DOP853 as _DOP853
from scipy.integrate import RK45 as _RK45

from .dense import DOP853, RK
from .jit import hot, jit
from .model import flow, slide

__all__ = ["tableau", "initial_step", "step", "interpolant", "evaluate"]


SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
METHOD_RK45, METHOD_DOP853 = 0, 1
TABLEAU = ("tA", "tB", "tC", "tE", "tE3", "tP", "tAx", "tCx")
"""The run's fields that hold the method's tableau (:mod:`hybridrill.engine.state`)."""


@functools.cache
def tableau(method: int) -> tuple[np.ndarray, ...]:
    """``(A, B, C, E, E3, P, A_EXTRA, C_EXTRA)`` of a method, from scipy's classes (RK45:
    ``E3`` zeros and no extra stages; DOP853: ``E`` is ``E5`` and ``P`` is ``D``): the run
    keeps them (fields :data:`TABLEAU`), so that the compiled code borrows them. Made once per
    method and shared by every run (the engine only reads them)."""
    arrays: list[np.ndarray]
    if method == METHOD_RK45:
        arrays = [_RK45.A, _RK45.B, _RK45.C, _RK45.E, np.zeros(len(_RK45.E)), _RK45.P]
        arrays += [np.zeros((0, 0)), np.zeros(0)]
    else:
        arrays = [_DOP853.A, _DOP853.B, _DOP853.C, _DOP853.E5, _DOP853.E3, _DOP853.D]
        arrays += [_DOP853.A_EXTRA, _DOP853.C_EXTRA]
    return tuple(np.ascontiguousarray(a, dtype=float) for a in arrays)


@jit
def _equivalent(sliding, mo, t, y, s, m, bad):
    """The equivalent branches of a sliding motion (:func:`hybridrill.engine.model.slide`);
    compiled to nothing when ``sliding`` is ``None``."""
    if sliding is not None:
        if not slide(mo, t, y, s, m, sliding[0], sliding[1], sliding[2], sliding[3]):
            bad[1] = 1.0


@hot
def evaluate(ctx, t, y, out):
    """The flow of a segment at ``(t, y)`` into ``out``. ``ctx`` is ``(model, branches,
    modes, sliding, bad)``: ``sliding`` is ``None`` (a segment without a sliding motion: the
    compiled code then has no sliding at all, which makes every flow evaluation cheaper) or
    ``(surfaces, owners, A, b)``, whose equivalent branches are solved for first
    (:func:`hybridrill.engine.model.slide`). ``bad[0]`` keeps the first time the flow was not
    finite (NaN: never; a flow that is not finite is returned as all NaN, which makes the
    step's error estimate NaN and the step rejected, without a floating-point warning),
    ``bad[1]`` is set when the equivalent branches could not be solved
    for."""
    mo, s, m, sliding, bad = ctx
    _equivalent(sliding, mo, t, y, s, m, bad)
    flow(mo, t, y, s, m, out)
    for i in range(out.size):
        if not math.isfinite(out[i]):  # all NaN, so that the step is quietly rejected
            if math.isnan(bad[0]):
                bad[0] = t
            out[:] = math.nan
            break


@jit
def _rms(v, scale):
    total = 0.0
    for i in range(v.size):
        q = v[i] / scale[i]
        total += q * q
    return math.sqrt(total / max(v.size, 1))


@jit
def initial_step(ctx, t0, y0, f0, t_bound, max_step, rtol, atol, order, work, f1):
    """scipy's ``select_initial_step`` (one evaluation of the flow)."""
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    n = y0.size
    scale = work
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    ahead = np.empty(n)
    for i in range(n):
        ahead[i] = y0[i] + h0 * f0[i]
    evaluate(ctx, t0 + h0, ahead, f1)
    for i in range(n):
        ahead[i] = f1[i] - f0[i]
    d2 = _rms(ahead, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, interval, max_step)


@hot
def _stages(ctx, t, y, h, A, C, first, last, offset, K, work):
    """Stages ``first`` to ``last - 1`` of an explicit Runge-Kutta step into ``K``; stage
    ``st`` uses row ``st - offset`` of ``A`` and ``C``."""
    n = y.size
    for st in range(first, last):
        for i in range(n):
            acc = 0.0
            for j in range(st):
                acc += K[j, i] * A[st - offset, j]
            work[i] = y[i] + acc * h
        evaluate(ctx, t + C[st - offset] * h, work, K[st])


@hot
def _error_norm(method, K, h, scale, n_stages, E, E3):
    n = scale.size
    if method == METHOD_RK45:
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


@hot
def step(ctx, tab, method, t, y, f, h_abs, t_bound, rtol, atol, max_step, K, y_new, f_new, work):
    """One accepted step from ``(t, y)`` with flow ``f`` and proposed size ``h_abs``
    (scipy's ``RungeKutta._step_impl``): the new state and flow into ``y_new``, ``f_new``,
    the stages into ``K``.

    Returns
    -------
    ok : bool
        False when the step size fell below the smallest step (the segment fails).
    t_new, h, h_abs_next : float
    nfev : int
    """
    A, B, C, E, E3 = tab[0], tab[1], tab[2], tab[3], tab[4]
    n_stages = A.shape[0]
    order = 4 if method == METHOD_RK45 else 7
    exponent = -1.0 / (order + 1)
    n = y.size
    min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    nfev = 0
    scale = work
    while True:
        if h_abs < min_step:
            return False, t, 0.0, h_abs, nfev
        t_new = t + h_abs
        if t_new - t_bound > 0:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        for i in range(n):
            K[0, i] = f[i]
        _stages(ctx, t, y, h, A, C, 1, n_stages, 0, K, work)
        for i in range(n):
            acc = 0.0
            for j in range(n_stages):
                acc += K[j, i] * B[j]
            y_new[i] = y[i] + h * acc
        evaluate(ctx, t + h, y_new, f_new)
        for i in range(n):
            K[n_stages, i] = f_new[i]
        nfev += n_stages
        for i in range(n):
            scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        error = _error_norm(method, K, h, scale, n_stages, E, E3)
        if error < 1.0:
            if error == 0.0:
                factor = MAX_FACTOR
            else:
                factor = min(MAX_FACTOR, SAFETY * error**exponent)
            if rejected:
                factor = min(1.0, factor)
            return True, t_new, h, h_abs * factor, nfev
        factor = SAFETY * error**exponent
        if not factor > MIN_FACTOR:  # also for a NaN error: reject and shrink
            factor = MIN_FACTOR
        h_abs *= factor
        rejected = True


@hot
def interpolant(ctx, tab, method, t_old, h, y_old, y, f, K, work, coef):
    """The dense output of the step just taken into ``coef``: ``(kind, rows, nfev)``
    (DOP853: three more stages, scipy's ``_dense_output_impl``)."""
    n = y.size
    P = tab[5]
    if method == METHOD_RK45:  # Q = K.T @ P: row j of coef is column j of Q
        for j in range(P.shape[1]):
            for i in range(n):
                acc = 0.0
                for k in range(P.shape[0]):
                    acc += K[k, i] * P[k, j]
                coef[j, i] = acc
        return RK, P.shape[1], 0
    _stages(ctx, t_old, y_old, h, tab[6], tab[7], 13, 16, 13, K, work)
    for i in range(n):
        delta = y[i] - y_old[i]
        coef[0, i] = delta
        coef[1, i] = h * K[0, i] - delta
        coef[2, i] = 2.0 * delta - h * (f[i] + K[0, i])
        for r in range(P.shape[0]):
            acc = 0.0
            for k in range(P.shape[1]):
                acc += P[r, k] * K[k, i]
            coef[3 + r, i] = h * acc
    return DOP853, 3 + P.shape[0], 3

"""Interpolants: the dense output of one integration step, whatever integrator made it.

Every step of a run, from the native Runge-Kutta stepper or from one of scipy's solvers, keeps
its interpolant in one form: a kind, the step's start ``t_old``, a reference time ``t_ref``,
the step ``h``, the number of coefficient rows, the state ``y_old`` at the start and the
coefficients (one row of ``n`` per power). :func:`dense_at` evaluates it as scipy's own dense
output classes do:

==============  ================================================================  =========
kind            value at ``t``                                                    scipy
==============  ================================================================  =========
:data:`RK`      ``y_old + h * sum_j c_j x**(j+1)``, ``x = (t - t_old)/h``         RK23, RK45
:data:`DOP853`  the nested form of ``Dop853DenseOutput`` in ``x`` and ``1 - x``   DOP853
:data:`RADAU`   ``y_old + sum_j c_j x**(j+1)``                                    Radau
:data:`BDF`     ``c_0 + sum_k c_k prod_{i<k} (t - t_ref + i h)/((i + 1) h)``      BDF
:data:`LSODA`   ``sum_j c_j ((t - t_ref)/h)**j``                                  LSODA
==============  ================================================================  =========
"""

from .jit import hot, jit

__all__ = ["RK", "DOP853", "RADAU", "BDF", "LSODA", "ROWS", "dense_at", "interpolate"]

RK, DOP853, RADAU, BDF, LSODA = range(5)
ROWS = {"RK23": 3, "RK45": 4, "DOP853": 7, "Radau": 3, "BDF": 6, "LSODA": 13}
"""The most coefficient rows of a step of each method."""


@hot
def dense_at(kind, rows, t_old, t_ref, h, y_old, coef, t, out):
    """The interpolant of one step at ``t`` into ``out`` (see the module docstring)."""
    n = y_old.size
    if kind == RK or kind == RADAU:
        x = (t - t_old) / h
        for i in range(n):
            acc = 0.0
            power = 1.0
            for j in range(rows):
                power *= x
                acc += coef[j, i] * power
            out[i] = y_old[i] + (h * acc if kind == RK else acc)
    elif kind == DOP853:
        x = (t - t_old) / h
        for i in range(n):
            acc = 0.0
            for r in range(rows):
                acc += coef[rows - 1 - r, i]
                if r % 2 == 0:
                    acc *= x
                else:
                    acc *= 1.0 - x
            out[i] = acc + y_old[i]
    elif kind == BDF:
        for i in range(n):
            out[i] = coef[0, i]
        p = 1.0
        for k in range(rows - 1):
            p *= (t - (t_ref - h * k)) / (h * (1 + k))
            for i in range(n):
                out[i] += coef[k + 1, i] * p
    else:
        x = (t - t_ref) / h
        for i in range(n):
            acc = 0.0
            power = 1.0
            for j in range(rows):
                acc += coef[j, i] * power
                power *= x
            out[i] = acc


@jit
def interpolate(times, which, kinds, spans, y_old, coef, out):
    """The dense output at ``times`` into the rows of ``out``: time ``k`` by the interpolant
    ``which[k]`` (``kinds[i]``: kind and rows; ``spans[i]``: ``t_old, t_ref, h``)."""
    for k in range(times.size):
        i = which[k]
        dense_at(
            kinds[i, 0],
            kinds[i, 1],
            spans[i, 0],
            spans[i, 1],
            spans[i, 2],
            y_old[i],
            coef[i],
            times[k],
            out[k],
        )

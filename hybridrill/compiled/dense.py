"""Dense output of a compiled segment: :class:`SegmentDense`."""

from __future__ import annotations

import numpy as np

__all__ = ["SegmentDense"]


class SegmentDense:
    """The state along a compiled segment at any time in it, like scipy's ``OdeSolution``.

    It is evaluated by the interpolant of the kernels
    (:func:`~hybridrill.compiled.integrator.interpolate`), so it gives the states they saw.
    Interval ``i`` is ``(t_old[i], t_old[i + 1]]`` (the last one up to the segment's end) and is
    interpolated by the dense output of the step that starts there; times outside the segment
    use the nearest interval.

    Parameters
    ----------
    t_old, h : numpy.ndarray
        The start and length of each interval's step.
    y_old : numpy.ndarray, shape (n_intervals, n)
        The state at the start of each step.
    coef : numpy.ndarray, shape (n_intervals, n_coef, n)
        The interpolants' coefficients (scipy's ``Q.T`` for RK45, ``F`` for DOP853).
    method : {"RK45", "DOP853"}
    """

    def __init__(self, t_old, h, y_old, coef, method: str):
        self.t_old, self.h, self.y_old, self.coef = t_old, h, y_old, coef
        self.method = method

    def __call__(self, t):
        """The state at ``t``: shape ``(n,)`` for a scalar, ``(n, len(t))`` for an array."""
        from .integrator import interpolate  # compiled with the integrator

        t = np.asarray(t, dtype=float)
        times = np.ascontiguousarray(np.atleast_1d(t).ravel())
        out = np.empty((times.size, self.y_old.shape[1]))
        code = 0 if self.method == "RK45" else 1
        interpolate(code, times, self.t_old, self.h, self.y_old, self.coef, out)
        return out[0] if t.ndim == 0 else out.T

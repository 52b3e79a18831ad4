"""Dense output of a compiled segment: :class:`SegmentDense`."""

from __future__ import annotations

import numpy as np

__all__ = ["SegmentDense"]


class SegmentDense:
    """The state along a compiled segment at any time in it, like scipy's ``OdeSolution``.

    Interval ``i`` is ``(ts[i], ts[i + 1]]`` and is interpolated by the dense output of the
    step that covers it (the last one may end early, at an event); times outside the segment
    use the nearest interval.

    Parameters
    ----------
    ts : numpy.ndarray
        The segment's step times.
    t_old, h : numpy.ndarray
        The start and length of each interval's step.
    y_old : numpy.ndarray, shape (n_intervals, n)
        The state at the start of each step.
    coef : numpy.ndarray, shape (n_intervals, n_coef, n)
        The interpolants' coefficients (scipy's ``Q.T`` for RK45, ``F`` for DOP853).
    method : {"RK45", "DOP853"}
    """

    def __init__(self, ts, t_old, h, y_old, coef, method: str):
        self.ts = ts
        self.t_old, self.h, self.y_old, self.coef = t_old, h, y_old, coef
        self.method = method

    def __call__(self, t):
        """The state at ``t``: shape ``(n,)`` for a scalar, ``(n, len(t))`` for an array."""
        t = np.asarray(t, dtype=float)
        scalar = t.ndim == 0
        times = np.atleast_1d(t)
        index = np.searchsorted(self.ts, times, side="left") - 1
        index = np.clip(index, 0, len(self.h) - 1)
        h = self.h[index]
        x = ((times - self.t_old[index]) / h)[:, None]
        coef = self.coef[index]  # (len, n_coef, n)
        if self.method == "RK45":
            powers = np.cumprod(np.repeat(x, coef.shape[1], axis=1), axis=1)  # x^1 .. x^n_coef
            y = self.y_old[index] + h[:, None] * np.einsum("kj,kji->ki", powers, coef)
        else:
            y = np.zeros((len(times), coef.shape[2]))
            for r in range(coef.shape[1]):
                y += coef[:, coef.shape[1] - 1 - r, :]
                y *= x if r % 2 == 0 else 1.0 - x
            y += self.y_old[index]
        return y[0] if scalar else y.T

"""Crossings that scipy's end-point test cannot see.

:func:`scipy.integrate.solve_ivp` detects an event by comparing the signs of the event function
at the two ends of each step. A guard that goes through zero *and back* within one step (a shallow
dip: the bit speed of a stick-slip oscillator that undershoots zero by a little) has the same sign
at both ends, and the event is silently missed. This module checks a finished segment for such
hidden double crossings:

1. For every step, the guard's values ``g0, g1`` and time derivatives ``d0, d1`` (the Lie
   derivative along the flow) at its ends define a cubic Hermite model of ``g`` over the step.
2. Where ``g0`` and ``g1`` have the same sign and the model has an extremum inside the step
   on the side of zero (a minimum for positive ``g``), the true guard is evaluated on the
   segment's dense output at that extremum.
3. If it is beyond zero there (by more than the guard's tolerance), the step holds two
   crossings; they are located by :func:`scipy.optimize.brentq` on the dense output, and the
   first in the guard's direction is returned.

The cost is two compiled-function calls per step and guard, and one dense-output evaluation per
suspected dip.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq

__all__ = ["hidden_crossing", "unseen_crossing"]

_EPS = np.finfo(float).eps


def _extremum(g0, g1, d0, d1, h):
    """Position in ``[0, 1]`` (or NaN) of the cubic Hermite model's extremum nearest zero."""
    a = 2 * (g0 - g1) + h * (d0 + d1)
    b = 3 * (g1 - g0) - h * (2 * d0 + d1)
    c = h * d0
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(b * b - 3 * a * c, 0.0))
        roots = np.stack([(-b - disc) / (3 * a), (-b + disc) / (3 * a)])
        linear = -c / (2 * b)
    roots = np.where(np.abs(a) > 1e-12 * (np.abs(b) + np.abs(c)), roots, linear)
    best = np.full(g0.shape, np.nan)
    best_value = np.full(g0.shape, np.inf)
    for s in roots:
        inside = (s > 0) & (s < 1)
        value = np.where(inside, ((a * s + b) * s + c) * s + g0, np.inf)
        towards_zero = value * np.sign(g0)  # small or negative: the model dips towards zero
        better = inside & (towards_zero < best_value)
        best = np.where(better, s, best)
        best_value = np.where(better, towards_zero, best_value)
    return best


def hidden_crossing(
    times: np.ndarray,
    values: np.ndarray,
    rates: np.ndarray,
    function: Callable[[float], float],
    direction: int,
    delta: float = 0.0,
) -> float | None:
    """The first hidden crossing of a guard in a segment, or ``None``.

    Parameters
    ----------
    times : numpy.ndarray
        The segment's step times.
    values, rates : numpy.ndarray
        The guard and its time derivative at those times.
    function : callable
        The guard along the segment's dense output, ``g(t)``.
    direction : int
        ``+1`` rising, ``-1`` falling, ``0`` either.
    delta : float
        The guard's zero tolerance: a dip that does not go further than ``delta`` past zero is
        noise on the surface, not a crossing.

    Returns
    -------
    float or None
        The time of the first crossing in ``direction`` inside a step whose end values have the
        same sign.
    """
    g0, g1 = values[:-1], values[1:]
    d0, d1 = rates[:-1], rates[1:]
    h = np.diff(times)
    same_side = (g0 * g1 > 0) & (h > 0)
    turning = d0 * d1 < 0
    suspects = np.nonzero(same_side & turning & (d0 * g0 < 0))[0]
    if suspects.size == 0:
        return None
    where = _extremum(g0[suspects], g1[suspects], d0[suspects], d1[suspects], h[suspects])
    for step, s in zip(suspects, where):
        if not np.isfinite(s):
            continue
        start, end = times[step], times[step + 1]
        middle = start + s * (end - start)
        low = function(middle)
        if low * g0[step] >= 0 or abs(low) <= delta:
            continue  # the model dipped, the guard did not (or only within its tolerance)
        first = brentq(function, start, middle, xtol=4 * _EPS, rtol=4 * _EPS)
        second = brentq(function, middle, end, xtol=4 * _EPS, rtol=4 * _EPS)
        into = 1 if g0[step] < 0 else -1  # the first crossing's direction
        if direction == 0 or direction == into:
            return first
        return second
    return None


def unseen_crossing(
    times: np.ndarray,
    values: np.ndarray,
    function: Callable[[float], float],
    direction: int,
    delta: float = 0.0,
) -> float | None:
    """The first crossing in ``direction`` between two points of a segment that scipy did not
    report, or ``None``.

    When scipy stops a segment at one event, the segment's last interval is the part of a step
    up to that event. A guard may change sign over that part although it has the same sign at
    both ends of the whole step (it dipped through zero and was on its way back): scipy saw
    nothing, and the crossing happened before the event. Only changes that go beyond ``delta``
    on the far side count (a function within ``delta`` of zero at the end crosses *at* the
    event, see :func:`hybridrill.guards.events.crossed`).
    """
    g0, g1 = values[:-1], values[1:]
    if direction >= 0:
        rising = (g0 < -delta) & (g1 > delta)
    else:
        rising = np.zeros(g0.shape, bool)
    if direction <= 0:
        falling = (g0 > delta) & (g1 < -delta)
    else:
        falling = np.zeros(g0.shape, bool)
    steps = np.nonzero(rising | falling)[0]
    if steps.size == 0:
        return None
    step = steps[0]
    return brentq(function, times[step], times[step + 1], xtol=4 * _EPS, rtol=4 * _EPS)

"""Crossings that an end-point test cannot see: the cubic model of one step.

An integrator's event detection compares the signs of an event function at the two ends of
each step. A guard that goes through zero *and back* within one step (a shallow dip: the bit
speed of a stick-slip oscillator that undershoots zero by a little) has the same sign at both
ends, and the event is missed. For every step and every event function with a rate, the event
loop (:func:`hybridrill.engine.rules.detect`) checks for such hidden double crossings:

1. The function's values ``g0, g1`` and time derivatives ``d0, d1`` (along the flow) at the
   step's ends define a cubic Hermite model of it over the step.
2. Where ``g0`` and ``g1`` have the same sign, the rate changes sign (``d0*d1 < 0``) and the
   function starts moving towards zero (``d0*g0 < 0``), the model's extremum inside the step
   (:func:`extremum`) is where the true function is evaluated, on the step's interpolant.
3. If it is beyond zero there (by more than the function's tolerance), the step holds two
   crossings; both are located by Brent's method on the interpolant, and the first in the
   function's direction is the event.

The cost is one evaluation of the rates per step, and one of the function per suspected dip.
"""

from __future__ import annotations

import math

from ..engine.jit import jit

__all__ = ["suspect", "extremum"]


@jit
def suspect(g0: float, g1: float, d0: float, d1: float, h: float) -> bool:
    """Whether a step may hide a dip through zero (step 2 of the module docstring)."""
    return g0 * g1 > 0.0 and h > 0.0 and d0 * d1 < 0.0 and d0 * g0 < 0.0


@jit
def extremum(g0: float, g1: float, d0: float, d1: float, h: float) -> float:
    """Where in ``(0, 1)`` (NaN if nowhere) the cubic Hermite model of a step has its extremum
    nearest zero."""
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

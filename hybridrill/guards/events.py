"""The crossing rules of guards and surfaces: one implementation, compiled, for both backends.

The rules (all values are compared with a tolerance ``delta = guard_tol * (1 + m)`` where ``m``
is the function's magnitude, the sum of the absolute values of its terms):

* **On its surface.** A function whose value is within ``delta`` of zero is *on its surface*.
* **Entry.** When a mode is entered, an edge whose guard is already beyond its surface on the
  firing side (``g > delta`` for ``rising``, ``g < -delta`` for ``falling``) fires at once: this
  is the instantaneous cascade. ``either`` edges have no firing side and never fire at entry.
* **Zero at the start.** A guard on its surface when a segment starts does not fire by leaving
  it: it fires only when it has genuinely crossed, i.e. gone to the other side and come back
  through zero. For the segment, the guard is shifted to be exactly zero at its start, and
  shown, at the segment's first instant only, as ``±delta`` on the side the flow moves it to
  (:func:`moves`): leaving is then no sign change, coming back is.
* **Simultaneity.** When a segment stops at a crossing at ``t*``, every other function that
  went, between the last step point and ``t*``, from beyond ``delta`` on its starting side to
  within ``delta`` of zero or beyond, in its direction, has crossed at the same instant
  (:func:`crossed`).
* **Tangent starts.** A function on its surface whose first and second time derivatives are
  zero there (a flow that keeps the state on the surface) is watched by a band event
  ``|g - g(t0)| = 4*delta`` instead; leaving the band restarts the segment.
* **The side it moves to.** A function on its surface moves to the side of its first
  non-zero time derivative there, first or second order (:func:`moves`); a genuine rate,
  however small, decides: a ball that leaves the floor by less than ``delta`` still comes
  back down through it.
* **Branches.** A discontinuity surface of the flow that the state is on at the start of a
  segment takes the branch on whose side the flow moves the state (:func:`choose_branch` of
  the sides the flow of each branch moves it to); when the flow points onto the surface from
  both sides, the state slides along it.

These functions are compiled by numba (:mod:`hybridrill.engine.jit`) and called by the event
loop (:mod:`hybridrill.engine.rules`) on either backend; from Python they run as compiled code
too.
"""

from __future__ import annotations

from ..engine.jit import jit

__all__ = ["SLIDING", "tolerance", "fires_at_entry", "crossed", "moves", "choose_branch"]

SLIDING = 2.0
"""Returned by :func:`choose_branch` when the flow points onto the surface from both sides."""


@jit
def tolerance(guard_tol: float, magnitude: float) -> float:
    """The zero tolerance of a function whose terms have total size ``magnitude``."""
    return guard_tol * (1.0 + abs(magnitude))


@jit
def fires_at_entry(value: float, delta: float, direction: int) -> bool:
    """Whether a guard of this value fires when its mode is entered (see the module
    docstring)."""
    return (direction > 0 and value > delta) or (direction < 0 and value < -delta)


@jit
def crossed(before: float, now: float, delta: float, direction: int) -> bool:
    """Whether a function went through zero in ``direction`` between two values.

    ``before`` must be off its surface (beyond ``delta``, on the starting side); ``now`` may be
    within ``delta`` of zero. A function that starts a segment on its surface is shown as
    ``±delta`` at the start (see above), so it does not count as having crossed by staying
    there.
    """
    rising = before < -delta and now >= -delta
    falling = before > delta and now <= delta
    if direction > 0:
        return rising
    if direction < 0:
        return falling
    return rising or falling


@jit
def moves(rate: float, rate2: float) -> float:
    """The side a function on its surface moves to: the sign of its first non-zero time
    derivative, ``rate`` or else ``rate2`` (``0.0`` if both vanish: it stays, to second
    order)."""
    if rate > 0.0:
        return 1.0
    if rate < 0.0:
        return -1.0
    if rate2 > 0.0:
        return 1.0
    return -1.0 if rate2 < 0.0 else 0.0


@jit
def satisfied(value: float, delta: float, direction: int) -> bool:
    """Whether a guard is on its firing side or on its surface: what a partner of a
    synchronised edge needs (``either``: always)."""
    if direction > 0:
        return value >= -delta
    if direction < 0:
        return value <= delta
    return True


@jit
def choose_branch(rate_plus: float, rate_minus: float) -> float:
    """The branch ``σ`` of a surface that the state is on at the start of a segment.

    Parameters
    ----------
    rate_plus, rate_minus : float
        How the surface function moves with the flow evaluated on the ``σ = +1`` and
        ``σ = -1`` sides: its rate ``ds/dt``, or (as :func:`hybridrill.engine.rules.choose`
        gives them) the side it moves to, :func:`moves` of its first and second rates.

    Returns
    -------
    float
        ``+1.0`` or ``-1.0`` if exactly one side is consistent (the flow on that side moves the
        state into it); ``0.0`` if both are, or if the flow is tangent (the state stays on the
        surface, where every frozen form takes the function's value there); :data:`SLIDING` if
        the flow points onto the surface from both sides.
    """
    plus_ok = rate_plus > 0.0
    minus_ok = rate_minus < 0.0
    if plus_ok and not minus_ok:
        return 1.0
    if minus_ok and not plus_ok:
        return -1.0
    if rate_plus < 0.0 and rate_minus > 0.0:
        return SLIDING
    return 0.0

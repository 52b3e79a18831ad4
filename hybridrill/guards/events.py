"""Crossing semantics of guards and surfaces, and their adapters to scipy events.

The rules (all values are compared with a tolerance ``delta = guard_tol * (1 + m)`` where ``m``
is the guard's magnitude, the sum of the absolute values of its terms):

* **On its surface.** A function whose value is within ``delta`` of zero is *on its surface*.
* **Entry.** When a mode is entered, an edge whose guard is already beyond its surface on the
  firing side (``g > delta`` for ``rising``, ``g < -delta`` for ``falling``) fires at once: this
  is the instantaneous cascade. ``either`` edges have no firing side and never fire at entry.
* **Zero at the start.** A guard on its surface when a segment starts does not fire by leaving
  it: it fires only when it has genuinely crossed, i.e. gone to the other side and come back
  through zero. This is done by showing scipy, at the segment's first instant only, a value just
  on the side the guard would have to come *from* to fire: ``+delta`` for ``rising``, ``-delta``
  for ``falling``, and the side the flow moves it to for ``either``.
* **Simultaneity.** When scipy stops at a crossing at ``t*``, every other guard that crossed in
  the same step and is within ``delta`` of zero at ``t*`` has crossed at the same instant.
"""

from __future__ import annotations

from typing import Callable

__all__ = [
    "tolerance",
    "fires_at_entry",
    "crossed",
    "choose_branch",
    "make_event",
    "SLIDING",
]

SLIDING = "sliding"
"""Returned by :func:`choose_branch` when the flow points onto the surface from both sides."""


def tolerance(guard_tol: float, magnitude: float) -> float:
    """The zero tolerance of a function whose terms have total size ``magnitude``."""
    return guard_tol * (1.0 + abs(magnitude))


def fires_at_entry(value: float, delta: float, direction: int) -> bool:
    """Whether a guard of this value fires when its mode is entered (see module docstring)."""
    return (direction > 0 and value > delta) or (direction < 0 and value < -delta)


def crossed(before: float, now: float, delta: float, direction: int) -> bool:
    """Whether a function went through zero in ``direction`` between two values.

    ``before`` must be strictly on the starting side; ``now`` may be within ``delta`` of zero.
    """
    rising = before < 0.0 and now >= -delta
    falling = before > 0.0 and now <= delta
    if direction > 0:
        return rising
    if direction < 0:
        return falling
    return rising or falling


def choose_branch(rate_plus: float, rate_minus: float) -> float | str:
    """The branch ``σ`` of a surface that the state is on at the start of a segment.

    Parameters
    ----------
    rate_plus, rate_minus : float
        ``ds/dt`` with the flow evaluated on the ``σ = +1`` and ``σ = -1`` sides.

    Returns
    -------
    float or str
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


def make_event(
    value: Callable[[float, object], float],
    direction: int,
    t0: float,
    start_value: float | None,
) -> Callable[[float, object], float]:
    """Wrap ``value(t, x)`` as a terminal :func:`scipy.integrate.solve_ivp` event.

    Parameters
    ----------
    value : callable
        The guard or surface function of ``(t, x)``.
    direction : int
        scipy's event direction.
    t0 : float
        The segment's start time.
    start_value : float or None
        The value to show scipy at ``t0`` instead of the true one (for a function that starts on
        its surface, see the module docstring); ``None`` to show the true value, in which case
        ``value`` itself is returned (it must be a function object of this segment alone).
    """
    if start_value is None:
        event = value
    else:

        def event(t, x):
            return start_value if t == t0 else value(t, x)

    event.terminal = True
    event.direction = direction
    return event

"""Crossing semantics of guards and surfaces, and their adapters to scipy events.

The rules (all values are compared with a tolerance ``delta = guard_tol * (1 + m)`` where ``m``
is the guard's magnitude, the sum of the absolute values of its terms):

* **On its surface.** A function whose value is within ``delta`` of zero is *on its surface*.
* **Entry.** When a mode is entered, an edge whose guard is already beyond its surface on the
  firing side (``g > delta`` for ``rising``, ``g < -delta`` for ``falling``) fires at once: this
  is the instantaneous cascade. ``either`` edges have no firing side and never fire at entry.
* **Zero at the start.** A guard on its surface when a segment starts does not fire by leaving
  it: it fires only when it has genuinely crossed, i.e. gone to the other side and come back
  through zero. For the segment, the guard is shifted to be exactly zero at its start, and
  scipy is shown, at the segment's first instant only, ``±delta`` on the side the flow moves it
  to (the sign of its time derivative there): leaving is then no sign change, coming back is.
* **Simultaneity.** When scipy stops at a crossing at ``t*``, every other guard that crossed in
  the same step and is within ``delta`` of zero at ``t*`` has crossed at the same instant.
* **Tangent starts.** A function on its surface whose time derivative is zero there too (a
  flow that keeps the state on the surface) is watched by a band event ``|g - g(t0)| = 4*delta``
  instead; leaving the band restarts the segment, and the function is then off its surface.

A discontinuity surface of the flow that the state is on at the start of a segment takes the
branch on which the flow moves the state into that side (:func:`choose_branch`); when the flow
points onto the surface from both sides the motion is a sliding one, which a single flow cannot
follow, and the run stops with a diagnosis.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from ..compile import CompiledMode, bind

__all__ = [
    "SLIDING",
    "GuardProbe",
    "SegmentEvent",
    "tolerance",
    "fires_at_entry",
    "crossed",
    "choose_branch",
    "initial_branches",
    "segment_events",
    "event_name",
]

SLIDING = "sliding"
"""Returned by :func:`choose_branch` when the flow points onto the surface from both sides."""

Function = Callable[[float, object], float]


def tolerance(guard_tol: float, magnitude: float) -> float:
    """The zero tolerance of a function whose terms have total size ``magnitude``."""
    return guard_tol * (1.0 + abs(magnitude))


def fires_at_entry(value: float, delta: float, direction: int) -> bool:
    """Whether a guard of this value fires when its mode is entered (see module docstring)."""
    return (direction > 0 and value > delta) or (direction < 0 and value < -delta)


def crossed(before: float, now: float, delta: float, direction: int) -> bool:
    """Whether a function went through zero in ``direction`` between two values.

    ``before`` must be off its surface (beyond ``delta``, on the starting side); ``now`` may be
    within ``delta`` of zero. A function that starts a segment on its surface is shown to scipy
    as ``±delta`` at the start (see above), so it does not count as having crossed by staying
    there.
    """
    rising = before < -delta and now >= -delta
    falling = before > delta and now <= delta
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


def initial_branches(
    cm: CompiledMode,
    t: float,
    x,
    p: tuple,
    guard_tol: float,
    forced: Mapping[int, float] | None = None,
) -> tuple[tuple[float, ...], frozenset[int]]:
    """The branch of every discontinuity surface of a mode at the start of a segment.

    ``forced`` gives the branch of surfaces the state is known to leave to one side: those a
    sliding motion has just left (its equivalent branch reached that side).

    Returns
    -------
    sigma : tuple of float
        One branch per surface (inner first, so each surface sees the branches before it).
    sliding : frozenset of int
        The surfaces the flow slides along (pushes the state onto from both sides); their
        branch here is 0, a placeholder: the sliding variant of the mode replaces it by the
        equivalent value (:meth:`~hybridrill.compile.CompiledMode._slide`).
    """
    sigma = [0.0] * len(cm.surfaces)
    if not sigma:
        return (), frozenset()
    sliding: set[int] = set()
    sizes = cm.surface_magnitudes(t, x, p, tuple(sigma))
    for i in range(len(sigma)):
        value = cm.surface_values[i](t, x, p, tuple(sigma))
        if abs(value) > tolerance(guard_tol, sizes[i]):
            sigma[i] = 1.0 if value > 0 else -1.0
            continue
        if forced and i in forced:
            sigma[i] = forced[i]
            continue
        rate = cm.lie_derivative("surface", i)
        rates = []
        for side in (1.0, -1.0):
            sigma[i] = side
            rates.append(rate(t, x, p, tuple(sigma)))
        choice = choose_branch(*rates)
        if choice == SLIDING:
            sliding.add(i)
            choice = 0.0
        sigma[i] = choice
    return tuple(sigma), frozenset(sliding)


class GuardProbe:
    """The guards of a mode at one instant ``(t, x)`` with branches ``sigma``: their values
    and zero tolerances, computed once and shared by the entry check
    (:meth:`hybridrill.simulate._Run.enter`) and the next segment's events
    (:func:`segment_events`).

    Attributes
    ----------
    values : list of float
        ``g(t, x)`` of each guard, with the branches frozen.
    deltas : list of float
        The zero tolerance of each guard (:func:`tolerance` of its magnitude).
    """

    def __init__(self, cm: CompiledMode, t: float, x, p: tuple, sigma, guard_tol: float):
        self.values = [g.value(t, x, p, sigma) for g in cm.guards]
        sizes = cm.guard_sizes(t, x, p) if cm.guards else ()
        self.deltas = [tolerance(guard_tol, size) for size in sizes]


@dataclass(slots=True)
class SegmentEvent:
    """One terminal event of a segment and what its crossing means.

    Attributes
    ----------
    kind : {"edge", "surface", "slide"}
        An edge's guard, a discontinuity surface of the flow, or the end of a sliding motion
        along a surface (its equivalent branch reaching +1 or -1).
    index : int
        The guard's or surface's index in the compiled mode.
    function : callable or None
        The scipy event function ``(t, x) -> float`` (with ``terminal`` and ``direction``);
        ``None`` when the segment is integrated by the compiled backend.
    rate : callable or None
        Its time derivative along the flow, ``(t, x) -> float`` (``None`` for a band, and on
        the compiled backend).
    delta : float
        Its zero tolerance.
    direction : int
    band : bool
        Whether this is the band of a function that started tangent to its surface: leaving
        the band only restarts the segment.
    raw : int
        The index of the function among the mode's guards followed by its surfaces (the order
        of the compiled backend's kernels); -1 for a slide event.
    shift, width, shown : float
        What :attr:`function` is, in numbers: ``raw - shift``, or ``|raw - shift| - width``
        for a band (``width > 0``); at the segment's first instant ``shown`` instead, unless it
        is NaN.
    """

    kind: str
    index: int
    function: Function | None
    rate: Function | None
    delta: float
    direction: int
    band: bool = False
    raw: int = -1
    shift: float = 0.0
    width: float = 0.0
    shown: float = math.nan


def _scipy_event(function: Function, direction: int, t0: float, start: float | None) -> Function:
    """Make ``function`` a terminal scipy event, showing ``start`` at ``t0`` if given."""
    if start is not None:
        inner = function

        def function(t, x):
            return start if t == t0 else inner(t, x)

    function.terminal = True
    function.direction = direction
    return function


def _event(kind, index, raw, value, rate, direction, delta, moving, at, functions):
    """One segment event of raw function ``raw``; ``moving`` is the sign of motion if it
    starts on its surface; ``at`` is ``(t0, x0, p, sigma)``; ``functions``: also make its
    scipy event function and rate."""
    t0, x0, p, sigma = at
    event = SegmentEvent(kind, index, None, None, delta, direction, raw=raw)
    if moving is not None:
        event.shift = value(t0, x0, p, sigma)
        if moving == 0:  # tangent: restart once it has left a band around the surface
            event.band, event.width, event.direction = True, 4.0 * delta, 1
        else:  # leaving it: zero at t0, shown on the side it moves to (see the module doc)
            event.shown = delta if moving > 0 else -delta
    if functions:
        _attach(event, value, rate, t0, p, sigma)
    return event


def _attach(event: SegmentEvent, value, rate, t0: float, p, sigma) -> None:
    """Give ``event`` its scipy event function and rate, made from its numbers."""
    start, band = event.shift, event.width
    if event.band:
        event.function = _scipy_event(
            lambda t, y: abs(value(t, y, p, sigma) - start) - band, 1, t0, None
        )
        return
    event.rate = bind(rate, p, sigma)
    if math.isnan(event.shown):  # off its surface: the function itself
        event.function = _scipy_event(bind(value, p, sigma), event.direction, t0, None)
    else:
        event.function = _scipy_event(
            lambda t, y: value(t, y, p, sigma) - start, event.direction, t0, event.shown
        )


def _motion(cm: CompiledMode, kind: str, index: int, t0, x0, p, sigma) -> float:
    """The side a function on its surface moves to: the sign of its first non-zero time
    derivative (first or second order); 0 if both vanish."""
    rate = cm.lie_derivative(kind, index)(t0, x0, p, sigma)
    if rate != 0:
        return rate
    return cm.lie_derivative(kind, index, order=2)(t0, x0, p, sigma)


def segment_events(
    cm: CompiledMode,
    t0: float,
    x0,
    p: tuple,
    sigma: Sequence[float],
    guard_tol: float,
    functions: bool = True,
    probe: GuardProbe | None = None,
) -> list[SegmentEvent]:
    """The events of a segment of mode ``cm`` that starts at ``(t0, x0)`` with branches
    ``sigma``: one per guard, then one per surface that depends on time or the state and is
    a discontinuity for these parameter values (see :meth:`CompiledMode.inert`).
    Without ``functions``, only their numbers (for the compiled backend, which evaluates them
    in its kernels); ``probe``: the guards at ``(t0, x0)``, if the caller has them."""
    specs = []  # (kind, index, raw index, value, rate, direction, delta, moving)
    n = len(cm.guards)
    if probe is None:
        probe = GuardProbe(cm, t0, x0, p, sigma, guard_tol)
    for j, guard in enumerate(cm.guards):
        delta = probe.deltas[j]
        rate = cm.lie_derivative("guard", j) if functions else None
        moving = None
        if abs(probe.values[j]) <= delta:  # as the segment will see it
            moving = _motion(cm, "guard", j, t0, x0, p, sigma)
        specs.append(("edge", j, j, guard.value, rate, guard.direction, delta, moving))
    sizes = cm.surface_magnitudes(t0, x0, p, sigma) if cm.surfaces else ()
    inert = cm.inert(p)
    for i, dynamic in enumerate(cm.dynamic):
        if not dynamic or i in inert:
            continue
        delta = tolerance(guard_tol, sizes[i])
        moving = None
        if abs(cm.surface_values[i](t0, x0, p, sigma)) <= delta:
            moving = sigma[i]  # the branch chosen is the side the flow moves the state to
        rate = cm.lie_derivative("surface", i) if functions else None
        specs.append(("surface", i, n + i, cm.surface_values[i], rate, 0, delta, moving))
    at = (t0, x0, p, sigma)
    events = [_event(*spec, at, functions) for spec in specs]
    for i, value in cm.slide_values.items():  # the sliding ends when |σ_eq| reaches 1
        branch = bind(value, p, sigma)
        for side in (1.0, -1.0):
            function = _scipy_event(
                lambda t, y, side=side, branch=branch: branch(t, y) - side, 0, t0, None
            )
            events.append(SegmentEvent("slide", i, function, None, guard_tol, int(side)))
    return events


def event_name(cm: CompiledMode, raw: int, band: bool) -> str:
    """What the crossing of raw event function ``raw`` of ``cm`` (its guards, then its
    surfaces) that did not take an edge was, for diagnoses; ``band``: leaving a band."""
    if band:
        return "a function left its surface tangentially"
    if raw >= len(cm.guards):
        return f"surface {cm.surfaces[raw - len(cm.guards)].origin}"
    return f"{cm.guards[raw].edge.label} (condition false)"

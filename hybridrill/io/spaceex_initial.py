"""The initial condition of a SpaceEx model: its configuration's ``initially`` read as
locations and a box of bounds, and the point of it a run starts from.

``initially`` is a conjunction of ``loc(INSTANCE) == LOCATION`` and of comparisons of one
variable (or constant) with a number (``10 <= x <= 10.2``, ``v == 0``, ``Tmax == 50``): a box.
A run starts from one point of it (:data:`POINTS`): its centre (the default), a corner, or a
random point; a variable with one bound starts there, one with none at 0. An instance without
a ``loc(...)`` starts in its only location, else in the first whose invariant holds at that
point. An input (a variable only invariants bound) takes the centre of those bounds.
"""

from __future__ import annotations

import random
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp

from ..errors import ModelError, ModelFileError
from ..symbolic import relax
from ..symbolic.expressions import parse_expression
from .spaceex import conjuncts
from .spaceex_cfg import Config
from .spaceex_network import Instance

__all__ = [
    "POINTS",
    "CONDITION_TOL",
    "InitialSet",
    "Point",
    "read_initial_set",
    "initial_location",
    "input_bounds",
]

POINTS = ("centre", "corner:K", "random:SEED")
"""How the initial point is taken from the initial set (``--initial``)."""
CONDITION_TOL = 1e-10
"""The relative tolerance of conditions (the default ``guard_tol``): of the edges' conditions
and of the invariants tested to choose an initial location."""

INFINITE = float("inf")


@dataclass
class InitialSet:
    """What ``initially`` says: ``{instance path: location}`` and ``{name: [low, high]}``."""

    locations: dict[str, str]
    bounds: dict[str, list[float]]

    def interval(self, name: str) -> list[float]:
        """The bounds of ``name`` (infinite where ``initially`` gives none)."""
        return self.bounds.get(name, [-INFINITE, INFINITE])


def read_initial_set(config: Config, instances: Sequence[Instance], names: set[str]) -> InitialSet:
    """The locations and bounds of ``initially``.

    Raises
    ------
    ModelFileError
        If the configuration has no ``initially``, or a part of it is neither
        ``loc(INSTANCE) == LOCATION`` nor a bound of one of ``names`` by a number; the message
        names the configuration file and ``initially``.
    """
    source = config.source
    if config.initially is None:
        raise ModelFileError(
            'no initial set: the configuration needs initially = "loc(...) == ... & x == ..."',
            ("initially",),
            source,
        )
    paths = {i.path for i in instances}
    initial = InitialSet({}, {})
    for part in conjuncts(config.initially):
        text = part.replace(" ", "")
        if text.startswith("loc("):
            inside, _, location = text[4:].partition(")==")
            if not inside and len(paths) == 1:  # loc() of a system that is one component
                inside = next(iter(paths))
            if inside not in paths or not location:
                raise ModelFileError(
                    f"{part!r}: expected loc(INSTANCE)==LOCATION with an instance of "
                    f"{', '.join(sorted(paths))}",
                    ("initially",),
                    source,
                )
            initial.locations[inside] = location
            continue
        _bound(part, initial.bounds, names, source)
    return initial


def _bound(part: str, bounds: dict[str, list[float]], names: set[str], source: str) -> None:
    """Narrow ``bounds`` by the comparison (possibly chained) ``part``."""
    pieces = re.split(r"(<=|>=|==|<|>)", part)
    if len(pieces) < 3 or len(pieces) % 2 == 0:
        raise ModelFileError(f"{part!r}: expected a comparison", ("initially",), source)
    sides = [p.strip() for p in pieces[0::2]]
    for left, op, right in zip(sides, pieces[1::2], sides[1:]):
        if left in names and right not in names:
            name, value, op = left, right, op
        elif right in names and left not in names:
            flip = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "=="}
            name, value, op = right, left, flip[op]
        else:
            raise ModelFileError(
                f"{part!r}: the initial set is read as bounds of single variables and "
                "constants by numbers (a box); this comparison is not one",
                ("initially",),
                source,
            )
        try:
            number = float(parse_expression(value.replace("^", "**"), {}))
        except (ModelError, TypeError):
            raise ModelFileError(
                f"{part!r}: {value!r} is not a number", ("initially",), source
            ) from None
        low, high = bounds.setdefault(name, [-INFINITE, INFINITE])
        if op in ("==", ">=", ">"):
            low = max(low, number)
        if op in ("==", "<=", "<"):
            high = min(high, number)
        if low > high:
            raise ModelFileError(
                f"{part!r}: the initial set of {name!r} is empty", ("initially",), source
            )
        bounds[name] = [low, high]


class Point:
    """A rule for the point of a box: ``centre``, ``corner:K`` (bit ``i`` of ``K`` picks the
    high bound of the ``i``-th variable with two bounds) or ``random:SEED``.

    Raises
    ------
    ModelError
        For any other text.
    """

    def __init__(self, text: str):
        kind, _, arg = text.partition(":")
        if not (kind == "centre" and not arg) and not (
            kind in ("corner", "random") and arg.isdigit()
        ):
            raise ModelError(
                f"initial point {text!r}: expected centre, corner:K (bit i of K: the high bound "
                "of the i-th variable with two bounds) or random:SEED"
            )
        self.kind, self.corner = kind, int(arg or 0)
        self.random = random.Random(self.corner)
        self.bounded = 0

    def pick(self, low: float, high: float) -> float:
        """The value of a variable with bounds ``low``, ``high`` (either may be infinite)."""
        finite = [v for v in (low, high) if abs(v) != INFINITE]
        if len(finite) < 2:
            return finite[0] if finite else 0.0
        bit, self.bounded = (self.corner >> self.bounded) & 1, self.bounded + (low != high)
        if self.kind == "corner":
            return high if bit else low
        if self.kind == "random":
            return self.random.uniform(low, high)
        return 0.5 * (low + high)


def initial_location(
    instance: Instance, initial: InitialSet, point: Mapping[sp.Symbol, float], cfg_source: str
) -> str:
    """The initial location of ``instance``: the one ``initially`` names, else its only one,
    else the first whose invariant holds at the initial point."""
    locations = instance.component.locations
    location = initial.locations.get(instance.path)
    if location is None and len(locations) == 1:
        location = next(iter(locations))
    if location is None:
        tol = sp.Float(CONDITION_TOL)
        for name, candidate in locations.items():
            held = [relax(instance.rename(r), tol).xreplace(point) for r in candidate.invariant]
            if all(h == sp.true for h in held):
                return name
        raise ModelFileError(
            f"no initial location of instance {instance.path!r}: initially names none and no "
            f"location's invariant holds at the initial point; give loc({instance.path})=="
            f"LOCATION (one of {', '.join(locations)})",
            ("initially",),
            cfg_source,
        )
    if location not in locations:
        raise ModelFileError(
            f"loc({instance.path})=={location}: no such location (one of {', '.join(locations)})",
            ("initially",),
            cfg_source,
        )
    return location


def input_bounds(
    name: str,
    instances: Sequence[Instance],
    initial: InitialSet,
    constants: Mapping[sp.Symbol, float],
) -> list[float]:
    """The bounds of an input: from the initial set if it names it, else from the bounds the
    invariants put on it alone (``-9 <= aL <= acc_max``, with the ``constants``' values)."""
    if name in initial.bounds:
        return initial.bounds[name]
    low, high = -INFINITE, INFINITE
    symbol = sp.Symbol(name)
    for instance in instances:
        for location in instance.component.locations.values():
            for relation in location.invariant:
                relation = instance.rename(relation).xreplace(constants)
                if relation is sp.false or relation.free_symbols != {symbol}:
                    continue
                solved = sp.solve_univariate_inequality(relation, symbol, relational=False)
                if isinstance(solved, sp.Interval):
                    low, high = max(low, float(solved.start)), min(high, float(solved.end))
    return [low, high]

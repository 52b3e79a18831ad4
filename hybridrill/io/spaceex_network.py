"""A SpaceEx network, instantiated and composed: the instances of its base components, and
the product of their locations reachable from the initial ones.

:func:`instantiate` follows the ``<bind>`` maps from the system component down to the base
components (networks nest): each instance of a base component gets a *scope*, the name or
number every one of its params stands for. A param mapped to a name of the enclosing network
is that name (renamed variables and labels: several instances then share a variable or
synchronise on a label); one mapped to a number is a constant of that instance; one left
unmapped is the instance's own (``INSTANCE.NAME``, as a configuration names it:
``osc.osci.y``).

:func:`product` composes the instances as SpaceEx does: a location of the network is a
location of every instance; a transition without a label is taken by its instance alone; a
transition with a label is taken together with one transition of that label of every other
instance whose alphabet has the label (none of them if one of them has no such transition
from its location). The guard of the joint transition is the conjunction of the guards, its
reset the union of the resets. Only the locations reachable from the initial ones by
transitions are built, at most :data:`MAX_LOCATIONS`.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp

from ..errors import ModelFileError
from .spaceex import BaseComponent, Document, NetworkComponent, Relation, Transition

__all__ = [
    "MAX_LOCATIONS",
    "MAX_INSTANCES",
    "MAX_TRANSITIONS",
    "Instance",
    "JointTransition",
    "instantiate",
    "product",
]

MAX_LOCATIONS = 10_000
"""The most locations of a network composed; beyond, the model is refused."""
MAX_INSTANCES = 1_000
"""The most instances of base components in a network."""
MAX_TRANSITIONS = 100_000
"""The most joint transitions of a network composed; beyond, the model is refused."""


@dataclass(frozen=True)
class Instance:
    """An instance of a base component: its path (``osc.osci``), the component and
    ``{param: global name}`` (the names of the system component, ``PATH.PARAM`` for an
    unmapped param, ``BIND PATH.KEY`` for a number a bind gives)."""

    path: str
    component: BaseComponent
    scope: Mapping[str, str]

    @property
    def alphabet(self) -> frozenset[str]:
        """The global labels this instance synchronises on."""
        return frozenset(
            str(self.scope[p.name]) for p in self.component.params.values() if p.kind == "label"
        )

    def rename(self, expr: sp.Basic) -> sp.Basic:
        """``expr`` in global names: every param replaced by what it stands for."""
        return expr.xreplace({sp.Symbol(k): sp.Symbol(v) for k, v in self.scope.items()})


@dataclass(frozen=True)
class JointTransition:
    """A transition of the network: source and target location vectors, the global label
    (``None``: local), the guard (a conjunction, global names), the reset, and which instance
    transitions take part (``instance path: source->target``)."""

    source: tuple[str, ...]
    target: tuple[str, ...]
    label: str | None
    guard: tuple[Relation, ...]
    reset: Mapping[str, sp.Expr]
    parts: tuple[str, ...]


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def instantiate(document: Document, system: str) -> tuple[list[Instance], dict[str, float]]:
    """The instances of base components under the network ``system``, and the constants
    that binds give numbers (``{BIND PATH.KEY: value}``: the param ``c`` that the bind ``f4``
    maps to ``-5`` is ``f4.c``, and the instances inside that map ``c`` on share it).

    Raises
    ------
    ModelFileError
        If ``system`` is not a component of the file, a bind names an unknown component or
        maps a key that is not a param of it, or a map's value is neither a number nor a
        param of the enclosing network; the message names the component and the bind.
    """
    components = document.components
    if system not in components:
        raise ModelFileError(
            f"system {system!r} is not a component of the SpaceEx file (its components: "
            f"{', '.join(components)})",
            ("system",),
            document.source,
        )
    top = components[system]
    found: list[Instance] = []
    numbers: dict[str, float] = {}

    def visit(
        component: BaseComponent | NetworkComponent, path: str, scope: dict, inside: tuple
    ) -> None:
        if len(found) > MAX_INSTANCES:
            raise ModelFileError(
                f"the network has more than {MAX_INSTANCES} instances", (), document.source
            )
        if isinstance(component, BaseComponent):
            found.append(Instance(path or component.id, component, scope))
            return
        for bind in component.binds:
            where = f"component {component.id!r} bind {bind.name!r}"
            child = components.get(bind.component)
            if child is None:
                raise ModelFileError(
                    f"{where}: unknown component {bind.component!r}", (), document.source
                )
            if child.id in inside:
                cycle = " -> ".join([*inside, child.id])
                raise ModelFileError(
                    f"{where}: the binds form a cycle ({cycle})", (), document.source
                )
            inner = f"{path}.{bind.name}" if path else bind.name
            child_scope: dict[str, str] = {}
            for key, text in bind.maps.items():
                if key not in child.params:
                    raise ModelFileError(
                        f"{where}: {key!r} is not a param of component {child.id!r}",
                        (),
                        document.source,
                    )
                value = _number(text)
                if value is not None:
                    numbers[f"{inner}.{key}"] = value
                    child_scope[key] = f"{inner}.{key}"
                elif text in scope:
                    child_scope[key] = scope[text]
                else:
                    raise ModelFileError(
                        f"{where} map {key!r}: {text!r} is neither a number nor a param of "
                        f"component {component.id!r}",
                        (),
                        document.source,
                    )
            for name in child.params:
                child_scope.setdefault(name, f"{inner}.{name}")
            visit(child, inner, child_scope, (*inside, child.id))

    visit(top, "", {name: name for name in top.params}, (top.id,))
    return found, numbers


def _joint(
    instances: Sequence[Instance], vector: tuple[str, ...], moves: Sequence[tuple[int, Transition]]
) -> JointTransition:
    """The joint transition of instance transitions ``moves`` (``(index, Transition)``)."""
    target = list(vector)
    guard: list[Relation] = []
    reset: dict[str, sp.Expr] = {}
    parts: list[str] = []
    for index, transition in moves:
        instance = instances[index]
        target[index] = transition.target
        guard.extend(instance.rename(g) for g in transition.guard)
        for variable, value in transition.reset.items():
            name = str(instance.scope[variable])
            value = instance.rename(value)
            if name in reset and sp.simplify(reset[name] - value) != 0:
                raise ModelFileError(
                    f"instances {', '.join(parts)} and {instance.path} reset {name!r} "
                    "differently in one synchronised transition"
                )
            reset[name] = value
        parts.append(f"{instance.path}: {transition.source}->{transition.target}")
    label = moves[0][1].label
    glabel = None if label is None else str(instances[moves[0][0]].scope[label])
    return JointTransition(vector, tuple(target), glabel, tuple(guard), reset, tuple(parts))


def _leaving(instances: Sequence[Instance], vector: tuple[str, ...]) -> list[JointTransition]:
    """The joint transitions from location vector ``vector``."""
    joint = []
    by_label: dict[str, list[list[tuple[int, Transition]]]] = {}
    for index, instance in enumerate(instances):
        out = [tr for tr in instance.component.transitions if tr.source == vector[index]]
        for tr in out:
            if tr.label is None:
                joint.append(_joint(instances, vector, [(index, tr)]))
        for label in instance.alphabet:
            local = [(index, tr) for tr in out if tr.label and instance.scope[tr.label] == label]
            by_label.setdefault(label, []).append(local)
    for label in sorted(by_label):
        count = math.prod(len(moves) for moves in by_label[label])
        if len(joint) + count > MAX_TRANSITIONS:
            raise ModelFileError(
                f"more than {MAX_TRANSITIONS} joint transitions leave one location of the network"
            )
        for moves in itertools.product(*by_label[label]):
            joint.append(_joint(instances, vector, list(moves)))
    return joint


def product(
    instances: Sequence[Instance], initial: tuple[str, ...]
) -> tuple[list[tuple[str, ...]], list[JointTransition]]:
    """The location vectors reachable from ``initial`` and the joint transitions leaving
    them, breadth first.

    Raises
    ------
    ModelFileError
        If more than :data:`MAX_LOCATIONS` location vectors are reachable.
    """
    vectors, seen = [initial], {initial}
    edges: list[JointTransition] = []
    queue = deque(vectors)
    while queue:
        for transition in _leaving(instances, queue.popleft()):
            if len(edges) >= MAX_TRANSITIONS:
                raise ModelFileError(
                    f"more than {MAX_TRANSITIONS} joint transitions of the network are reachable"
                )
            edges.append(transition)
            if transition.target not in seen:
                if len(vectors) >= MAX_LOCATIONS:
                    raise ModelFileError(
                        f"more than {MAX_LOCATIONS} locations of the network are reachable"
                    )
                seen.add(transition.target)
                vectors.append(transition.target)
                queue.append(transition.target)
    return vectors, edges

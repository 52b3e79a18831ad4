"""The automaton of a composed SpaceEx network: its locations as modes, its transitions as
edges, SpaceEx's semantics written in hybridrill's rules (``docs/spaceex.md``, "The semantics
chosen").

:class:`NetworkAutomaton` makes, from the instances and the joint transitions of
:mod:`hybridrill.io.spaceex_network`,

* a mode per location vector, its flow the instances' flows (a variable without one keeps its
  value; one location's flow ``false`` makes the mode **urgent**: its invariant is false, time
  cannot pass there), its invariant their conjunction;
* per joint transition, its **enabling condition**, the guard and the target's invariant after
  the reset; an edge per comparison of it that can become true in the source (not a bound of
  the source's invariant; only the equalities, if it has some), crossed towards its true side
  (:func:`_surface`), or out through the source's bound it lies on (:func:`_through`), its
  condition the rest (:func:`_enabled`: within the tolerance at the crossing, by more than it
  at an entry); a transition enabled wherever its source is has the guard :data:`ALWAYS`; one
  that changes nothing is dropped;
* per bound of every invariant an edge of priority -1 into :data:`BLOCKED`, crossed outwards.
"""

from __future__ import annotations

import keyword
from collections import Counter
from collections.abc import Mapping, Sequence

import sympy as sp

from ..automaton import Edge, Mode
from ..errors import ModelFileError
from ..symbolic import magnitude, relax
from ..symbolic.expressions import is_valid_name
from .spaceex import Relation
from .spaceex_initial import CONDITION_TOL
from .spaceex_network import Instance, JointTransition

__all__ = ["ALWAYS", "BLOCKED", "NetworkAutomaton", "identifiers", "roles"]

BLOCKED = "blocked"
"""The name of the location a run enters where it reaches the boundary of an invariant."""
ALWAYS = "_enabled"
"""The parameter (value 1) that is the guard of a transition enabled wherever its source is."""
TOL = sp.Float(CONDITION_TOL)


def identifiers(names: Sequence[str], taken: set[str]) -> dict[str, str]:
    """``{SpaceEx global name: hybridrill identifier}``: the last part of a dotted name when
    that is unique, else the whole path with ``_``; ``t`` as ``t_``."""
    last = [n.rsplit(".", 1)[-1] for n in names]
    out = {}
    for name, short in zip(names, last):
        candidate = short if last.count(short) == 1 else name.replace(".", "_")
        if candidate == "t" or keyword.iskeyword(candidate) or not is_valid_name(candidate):
            candidate += "_"
        base, k = candidate, 2
        while candidate in taken or not is_valid_name(candidate):
            candidate, k = f"{base}{k}", k + 1
        taken.add(candidate)
        out[name] = candidate
    return out


def _surface(relation: Relation) -> tuple[sp.Expr, str]:
    """The guard surface of a comparison and the direction in which it becomes true."""
    g = relation.lhs - relation.rhs
    if isinstance(relation, (sp.Le, sp.Lt)):
        return g, "falling"
    if isinstance(relation, (sp.Ge, sp.Gt)):
        return g, "rising"
    return g, "either"


def _outward(relation: Relation) -> tuple[sp.Expr, str] | None:
    """The surface of a bound of an invariant and the direction in which it is left; ``None``
    for an equality (a flow cannot stay on it and leave it by crossing)."""
    g, direction = _surface(relation)
    if direction == "either":
        return None
    return g, "rising" if direction == "falling" else "falling"


def _through(g: sp.Expr, bounds: set[Relation]) -> str | None:
    """The direction in which ``g`` crosses zero out of one of ``bounds`` (the source
    location's invariant) whose surface it is (``x1 == 1`` on ``x1 <= 1``: rising); ``None``
    if it is on none."""
    for bound in bounds:
        outward = _outward(bound) if bound is not sp.false else None
        if outward is None:
            continue
        if sp.expand(outward[0] - g) == 0:
            return outward[1]
        if sp.expand(outward[0] + g) == 0:
            return "falling" if outward[1] == "rising" else "rising"
    return None


def _slack(relation: Relation) -> sp.Expr:
    """The tolerance of a comparison ``a op b``: ``tol*(1 + |a| + |b|)`` (as :func:`relax`)."""
    return TOL * (1 + magnitude(relation.lhs) + magnitude(relation.rhs))


def _with_margin(relation: Relation) -> sp.Basic:
    """A comparison that holds by more than its tolerance (an equality never does)."""
    g, direction = _surface(relation)
    if direction == "either":
        return sp.false
    return sp.Le(g, -_slack(relation)) if direction == "falling" else sp.Ge(g, _slack(relation))


def _enabled(trigger: Relation, others: Sequence[Relation]) -> sp.Basic:
    """The condition of the edge that watches ``trigger``: at its crossing (the trigger
    within its tolerance of its surface) the other conjuncts hold within theirs; anywhere
    else (the entry of a location where the trigger is past its surface) they hold by more
    than theirs, so that a conjunct the state sits on (``x1 == 1`` just crossed) does not
    send it back at once."""
    g, _ = _surface(trigger)
    crossing = sp.And(sp.Le(sp.Abs(g), _slack(trigger)), *(relax(r, TOL) for r in others))
    if isinstance(trigger, sp.Eq):  # the condition lies on its surface: only a crossing
        return crossing
    return sp.Or(crossing, sp.And(*(_with_margin(r) for r in others)))


class NetworkAutomaton:
    """The modes and edges of a composed network, in hybridrill names.

    Parameters
    ----------
    instances : sequence of Instance
    vectors : sequence of tuple of str
        The location vectors (:func:`~hybridrill.io.spaceex_network.product`).
    transitions : sequence of JointTransition
    table : mapping of str to str
        ``{SpaceEx global name: hybridrill name}`` (:func:`identifiers`).
    states : sequence of str
        The states, in hybridrill names.
    parameters : mapping of str to float
        The parameters so far; :data:`ALWAYS` is added if a transition needs it.
    source : str
        The XML file, for messages.

    Attributes
    ----------
    modes : list of Mode
    edges : list of Edge
    names : dict
        ``{location vector: mode name}``.
    parameters : dict of str to float
    boundaries : dict of str to str
        ``{edge label: "location 'NAME' (BOUND)"}`` of the edges into :data:`BLOCKED`.
    urgent : list of str
        The urgent modes.
    """

    def __init__(
        self,
        instances: Sequence[Instance],
        vectors: Sequence[tuple[str, ...]],
        transitions: Sequence[JointTransition],
        table: Mapping[str, str],
        states: Sequence[str],
        parameters: Mapping[str, float],
        source: str,
    ):
        self.instances, self.source = instances, source
        self.table = {sp.Symbol(k): sp.Symbol(v) for k, v in table.items()}
        self.states = list(states)
        self.parameters = dict(parameters)
        self.names = {v: self._mode_name(v) for v in vectors}
        self.urgent: list[str] = []
        self.modes = [self._mode(v) for v in vectors]
        self.boundaries: dict[str, str] = {}
        self.edges: list[Edge] = []
        labels: set[str] = set()
        self.counts = Counter(t.label for t in transitions if t.label is not None)
        for transition in transitions:
            self._transition(transition, labels)
        for vector in vectors:
            self._boundary(vector, labels)
        if self.boundaries:
            zero = {s: 0 for s in self.states}
            self.modes.append(Mode(BLOCKED, zero, sp.false))

    def _mode_name(self, vector: tuple[str, ...]) -> str:
        """The locations of the instances with more than one, joined by ``__``."""
        shown = [
            location
            for instance, location in zip(self.instances, vector)
            if len(instance.component.locations) > 1
        ]
        name = "__".join(shown) if shown else vector[0]
        if name == BLOCKED:
            name += "_"
        return name

    def named(self, expr: sp.Basic) -> sp.Basic:
        return expr.xreplace(self.table)

    def invariant(self, vector: tuple[str, ...]) -> list[Relation]:
        out: list[Relation] = []
        for instance, location in zip(self.instances, vector):
            for relation in instance.component.locations[location].invariant:
                out.append(self.named(instance.rename(relation)))
        return out

    def _mode(self, vector: tuple[str, ...]) -> Mode:
        flow: dict[str, sp.Expr] = {}
        owner: dict[str, str] = {}
        for instance, location in zip(self.instances, vector):
            for variable, value in instance.component.locations[location].flow.items():
                name = str(self.named(sp.Symbol(str(instance.scope[variable]))))
                value = self.named(instance.rename(value))
                if name in flow and sp.simplify(flow[name] - value) != 0:
                    raise ModelFileError(
                        f"instances {owner[name]} and {instance.path} give {name!r} different "
                        f"flows in location {self.names[vector]!r} ({flow[name]} and {value})",
                        (),
                        self.source,
                    )
                flow[name], owner[name] = value, instance.path
        full = {s: flow.get(s, sp.Integer(0)) for s in self.states}
        if self.is_urgent(vector):  # time cannot pass: the run may only leave at once
            self.urgent.append(self.names[vector])
            return Mode(self.names[vector], full, sp.false)
        invariant = self.invariant(vector)
        return Mode(self.names[vector], full, sp.And(*invariant) if invariant else None)

    def is_urgent(self, vector: tuple[str, ...]) -> bool:
        """Whether an instance's location in ``vector`` lets no time pass."""
        return any(
            instance.component.locations[location].urgent
            for instance, location in zip(self.instances, vector)
        )

    def _label(self, base: str, labels: set[str]) -> str:
        label, k = base, 2
        while label in labels:
            label, k = f"{base}_{k}", k + 1
        labels.add(label)
        return label

    def _edge_name(self, transition: JointTransition) -> str:
        """The label of the transition if no other has it, else ``SOURCE->TARGET`` and the
        label (``charging->discharging_hop``)."""
        name = f"{self.names[transition.source]}->{self.names[transition.target]}"
        if transition.label is None:
            return name
        label = transition.label.rsplit(".", 1)[-1]
        return label if self.counts[transition.label] == 1 else f"{name}_{label}"

    def _transition(self, transition: JointTransition, labels: set[str]) -> None:
        reset = {str(self.named(sp.Symbol(k))): self.named(v) for k, v in transition.reset.items()}
        reset = {k: v for k, v in reset.items() if v != sp.Symbol(k)}
        if transition.source == transition.target and not reset:
            return  # changes nothing: taking it alone does nothing
        substitute = {sp.Symbol(k): v for k, v in reset.items()}
        enabled = [self.named(g) for g in transition.guard]
        enabled += [r.xreplace(substitute) for r in self.invariant(transition.target)]
        kept: list[Relation] = []
        for relation in enabled:
            if relation is sp.true or relation == sp.true:
                continue
            if relation is sp.false or relation == sp.false:
                return  # never enabled
            if relation not in kept:
                kept.append(relation)
        inside = set(self.invariant(transition.source))
        states = {sp.Symbol(s) for s in self.states}
        triggers = [r for r in kept if r not in inside and r.free_symbols & states]
        equalities = [r for r in triggers if isinstance(r, sp.Eq)]
        if equalities:  # the guard lies on their surfaces: only crossing them reaches it
            triggers = equalities
        name = self._edge_name(transition)
        source, target = self.names[transition.source], self.names[transition.target]
        if not triggers:
            condition = relax(sp.And(*kept), TOL) if kept else None
            self.parameters[ALWAYS] = 1.0
            self.edges.append(
                Edge(
                    source,
                    target,
                    sp.Symbol(ALWAYS),
                    "rising",
                    reset,
                    name=self._label(name, labels),
                    condition=condition,
                )
            )
            return
        for relation in triggers:
            g, direction = _surface(relation)
            if direction == "either":  # on a bound of the source: crossed outwards
                direction = _through(g, inside) or direction
            self.edges.append(
                Edge(
                    source,
                    target,
                    g,
                    direction,
                    reset,
                    name=self._label(name, labels),
                    condition=_enabled(relation, [r for r in kept if r is not relation]),
                )
            )

    def _boundary(self, vector: tuple[str, ...], labels: set[str]) -> None:
        if self.is_urgent(vector):
            return
        states = {sp.Symbol(s) for s in self.states}
        for relation in self.invariant(vector):
            if relation is sp.false or not (relation.free_symbols & states):
                continue
            outward = _outward(relation)
            if outward is None:
                continue
            label = self._label(f"{self.names[vector]}->{BLOCKED}", labels)
            self.boundaries[label] = f"location {self.names[vector]!r} ({sp.sstr(relation)})"
            self.edges.append(
                Edge(self.names[vector], BLOCKED, outward[0], outward[1], name=label, priority=-1)
            )


def roles(instances: Sequence[Instance]) -> tuple[list[str], list[str], list[str]]:
    """Global names of the states (a flow or a reset somewhere), the inputs (other variables
    the expressions use) and the constants, in order of appearance."""
    states: list[str] = []
    used: list[str] = []
    constants: list[str] = []
    variables: list[str] = []
    for instance in instances:
        comp = instance.component
        for param in comp.params.values():
            target = instance.scope[param.name]
            if param.kind == "label":
                continue
            (constants if param.const else variables).append(target)
        for location in comp.locations.values():
            states.extend(str(instance.scope[v]) for v in location.flow)
            for expr in [*location.flow.values(), *location.invariant]:
                used.extend(s.name for s in instance.rename(expr).free_symbols)
        for transition in comp.transitions:
            states.extend(str(instance.scope[v]) for v in transition.reset)
            for expr in [*transition.reset.values(), *transition.guard]:
                used.extend(s.name for s in instance.rename(expr).free_symbols)
    unique = lambda seq: list(dict.fromkeys(seq))  # noqa: E731
    states = unique(states)
    inputs = [v for v in unique(used) if v in variables and v not in states]
    return states, inputs, unique(c for c in constants if c not in states)

"""A SpaceEx model (XML and configuration) as a hybridrill :class:`~hybridrill.model.Model`.

:func:`load_spaceex` reads the two files, instantiates the network and composes it
(:mod:`hybridrill.io.spaceex_network`), and writes the result as one
:class:`~hybridrill.HybridAutomaton` with SpaceEx's semantics mapped onto hybridrill's rules
(``docs/spaceex.md``):

* a transition is taken as soon as it is **enabled**: its guard holds and the target's
  invariant admits the state after its reset. Each comparison of that conjunction that can
  become true while the source location's invariant holds is a guard surface crossed towards
  it (``x >= 5``: ``x - 5`` rising; ``x == 5``: either way, or out through the bound of the
  source it lies on); a conjunction with equalities lies on their surfaces, and only they are
  crossed. The edge's condition is the rest of the conjunction: within its tolerance at the
  crossing, by more than its tolerance where the edge fires at the entry of a location
  (hybridrill's entry rule), so that a state on a bound it has just crossed does not go back
  at once. A transition enabled wherever its source is (a guard ``true``) fires at entry;
* the edge's condition is tested with a tolerance relative to the scale of its terms
  (:func:`hybridrill.symbolic.relax`, as the invariants are), so that a crossing located a
  rounding error short of a bound does not block the transition;
* a run cannot leave a location's invariant: each bound of it is a surface crossed outwards
  whose edge, of lower priority than every transition, leads to a location ``blocked`` where
  the run stops, with the status ``blocked`` (:class:`BlockedError`);
* a transition that changes nothing (a self-loop without a reset) is dropped: taking it alone
  does nothing.

Variables that no location gives a flow and no transition resets are **inputs**; those bounded
only by invariants (nondeterministic in SpaceEx) become parameters, by default the centre of
their bounds (``--set`` chooses another value). A variable without a flow in a location keeps
its value there. A variable named ``t`` is an ordinary state (``t_``: ``t`` is hybridrill's
time).
"""

from __future__ import annotations

import dataclasses
import keyword
import os
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp

from ..automaton import Edge, HybridAutomaton, Mode
from ..errors import ModelError, ModelFileError, SimulationStopped, SolverError
from ..model import Model
from ..options import SimulationOptions
from ..reading import MAX_MODEL_BYTES, read_limited
from ..result import Result
from ..symbolic import magnitude, relax
from ..symbolic.expressions import is_valid_name
from .spaceex import Document, Relation, read_document
from .spaceex_cfg import read_config
from .spaceex_initial import (
    CONDITION_TOL,
    POINTS,
    Point,
    initial_location,
    input_bounds,
    read_initial_set,
)
from .spaceex_network import Instance, JointTransition, instantiate, product

__all__ = [
    "BLOCKED",
    "CONDITION_TOL",
    "POINTS",
    "BlockedError",
    "SpaceExImport",
    "load_spaceex",
    "loads_spaceex",
]

BLOCKED = "blocked"
"""The name of the location a run enters where it reaches the boundary of an invariant."""
ALWAYS = "_enabled"
"""The parameter (value 1) that is the guard of a transition enabled wherever its source is."""


class BlockedError(SimulationStopped):
    """The run reached the boundary of a location's invariant where no transition is enabled:
    under SpaceEx's semantics it can go no further."""

    status = "blocked"


@dataclass(frozen=True)
class SpaceExImport(Model):
    """A model read from a SpaceEx file: a :class:`~hybridrill.model.Model` whose runs stop
    with :class:`BlockedError` where they reach an invariant's boundary.

    Attributes
    ----------
    boundaries : dict of str to str
        ``{edge label: "location 'NAME' (BOUND)"}`` of the edges into :data:`BLOCKED`.
    urgent : tuple of str
        The modes where time cannot pass (a location whose flow is ``false``): a run that
        settles in one ends there.
    inputs : tuple of str
        The parameters that are SpaceEx inputs (variables bounded only by invariants).
    document : Document
        The SpaceEx file as read (the export writes it again).
    system, initially : str
        The configuration's ``system`` and ``initially``.
    """

    boundaries: Mapping[str, str] = dataclasses.field(default_factory=dict)
    urgent: tuple[str, ...] = ()
    inputs: tuple[str, ...] = ()
    document: Document | None = None
    system: str = ""
    initially: str = ""

    def options(self, **overrides: object) -> SimulationOptions:
        """The settings of a run; see :meth:`Model.options`.

        Raises
        ------
        ModelError
            For the time-stepping solver, which takes an edge at the end of the step its guard
            crossed in, past the crossing, where the tolerances of these edges' conditions do
            not reach.
        """
        options = super().options(**overrides)
        if options.solver == "stepping":
            raise ModelError(
                "a SpaceEx model runs with the event-driven solver (events): its "
                "transitions are taken where their guards are crossed, which the stepping "
                "solver overshoots by up to a step",
                ("solver",),
                self.source,
            )
        return options

    def simulate(self, **kwargs: Any) -> Result:
        """Simulate; see :meth:`Model.simulate`. A run that reaches an invariant's boundary
        raises :class:`BlockedError`."""
        try:
            result = super().simulate(**kwargs)
        except SolverError as exc:
            raise self._blocked(exc.result) or exc from None
        blocked = self._blocked(result)  # without invariant checks the run goes on in blocked
        if blocked is not None:
            raise blocked
        return result

    def simulate_many(
        self, parameter_sets: Sequence[Mapping[str, float]], **kwargs: Any
    ) -> list[Result]:
        """Simulate many points; see :meth:`Model.simulate_many`. A blocked run is returned
        with the status ``blocked``."""
        results = super().simulate_many(parameter_sets, **kwargs)
        out = []
        for result in results:
            blocked = self._blocked(result)
            out.append(result if blocked is None else blocked.result)
        return out

    def _blocked(self, result: Result) -> BlockedError | None:
        """The stop of a run that ended in :data:`BLOCKED` or an urgent mode, else ``None``;
        its time is the entry there (a run without invariant checks goes on in it, frozen)."""
        if not len(result.trace):
            return None
        stopped = result.trace[len(result.trace) - 1].t_start
        at = f"t = {stopped:.12g}"
        if result.final_mode in self.urgent:
            message = (
                f"the run entered location {result.final_mode!r} at {at}, where time cannot "
                "pass (its flow is false) and no transition is enabled; it ends there"
            )
        elif result.final_mode == BLOCKED and len(result.trace) > 1:
            edge = result.trace[len(result.trace) - 2].edge
            where = self.boundaries.get(edge or "", "an invariant")
            message = (
                f"the run reached the boundary of the invariant of {where} at {at}, where no "
                "transition is enabled (SpaceEx semantics: a run cannot leave an invariant); "
                "the run is kept up to there"
            )
        else:
            return None
        return BlockedError(
            message,
            dataclasses.replace(result, status="blocked", message=message, t_final=stopped),
        )


# -- names ---------------------------------------------------------------------------------------
def _identifiers(names: Sequence[str], taken: set[str]) -> dict[str, str]:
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


# -- the automaton -------------------------------------------------------------------------------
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


TOL = sp.Float(CONDITION_TOL)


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


class _Builder:
    """The automaton of a composed network, in hybridrill names."""

    def __init__(
        self,
        instances: Sequence[Instance],
        vectors,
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


def _roles(instances: Sequence[Instance]) -> tuple[list[str], list[str], list[str]]:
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


def loads_spaceex(
    xml: str,
    cfg: str,
    *,
    source: str = "<string>",
    cfg_source: str = "<string>",
    point: str = "centre",
) -> SpaceExImport:
    """Read a SpaceEx model from the texts of its XML and configuration; see
    :func:`load_spaceex`."""
    rule = Point(point)
    config = read_config(cfg, cfg_source)
    document: Document = read_document(xml, source)
    if config.system is None:
        raise ModelFileError(
            "no system: the configuration needs system = NAME", ("system",), cfg_source
        )
    instances, numbered = instantiate(document, config.system)
    states, inputs, constants = _roles(instances)
    constants = [c for c in constants if c not in numbered]
    every = [*states, *inputs, *constants, *numbered]
    initial = read_initial_set(config, instances, set(every))
    table = _identifiers(every, {ALWAYS})
    parameters: dict[str, float] = {}
    for name in constants:
        low, high = initial.bounds.get(name, [None, None])
        if low is None or low != high:
            raise ModelFileError(
                f"constant {name!r} has no value: bind it to a number in the XML or give "
                f"{name} == VALUE in initially",
                ("initially",),
                cfg_source,
            )
        parameters[table[name]] = float(low)
    for name, value in numbered.items():
        parameters[table[name]] = value
    known = {sp.Symbol(n): parameters[table[n]] for n in [*constants, *numbered]}
    for name in inputs:
        bounds = input_bounds(name, instances, initial, known)
        parameters[table[name]] = Point("centre").pick(*bounds)
    values = {name: rule.pick(*initial.interval(name)) for name in states}
    initial_state = {table[n]: v for n, v in values.items()}
    at = {sp.Symbol(n): v for n, v in values.items()}
    at.update({sp.Symbol(n): parameters[table[n]] for n in every if table[n] in parameters})
    vector = [initial_location(instance, initial, at, cfg_source) for instance in instances]
    try:
        vectors, transitions = product(instances, tuple(vector))
        builder = _Builder(
            instances, vectors, transitions, table, [table[s] for s in states], parameters, source
        )
        automaton = HybridAutomaton(
            [table[s] for s in states],
            builder.modes,
            builder.edges,
            parameters=builder.parameters,
            initial_mode=builder.names[tuple(vector)],
            initial_state=initial_state,
            name=config.system,
        )
    except ModelError as exc:
        raise exc.located(file=source) from None
    return SpaceExImport(
        name=config.system,
        automaton=automaton,
        t_end=config.time_horizon,
        source=source,
        boundaries=builder.boundaries,
        urgent=tuple(builder.urgent),
        document=document,
        system=config.system,
        initially=config.initially or "",
        inputs=tuple(table[n] for n in inputs),
    )


def load_spaceex(
    path: str | os.PathLike, cfg: str | os.PathLike | None, *, point: str = "centre"
) -> SpaceExImport:
    """Read a SpaceEx model: the XML file and its configuration.

    Parameters
    ----------
    path : str or path-like
        The SpaceEx XML file.
    cfg : str or path-like
        The configuration file (``.cfg``): ``system``, ``initially`` and ``time-horizon``.
    point : str, optional
        Which point of the initial set to start from: ``centre`` (default), ``corner:K``
        (bit ``i`` of ``K`` picks the high bound of the ``i``-th variable with two bounds) or
        ``random:SEED``.

    Returns
    -------
    SpaceExImport

    Raises
    ------
    ModelFileError
        If a file cannot be read, or does not follow the language; the message names the
        file, the element or key, and what was expected. Without ``cfg`` the error says that
        the configuration is needed and what it gives.
    """
    name = os.fspath(path)
    if cfg is None:
        raise ModelFileError(
            "a SpaceEx model needs its configuration file: --cfg MODEL.cfg (Python: "
            "load_model(path, cfg=...)), which gives the system, the initial location and set "
            "(initially) and the time horizon",
            (),
            name,
        )
    cfg_name = os.fspath(cfg)
    texts = []
    for file, what in ((name, "the SpaceEx file"), (cfg_name, "the SpaceEx configuration")):
        raw = read_limited(file, MAX_MODEL_BYTES, what)
        try:
            texts.append(raw.decode("utf-8"))
        except UnicodeDecodeError:
            texts.append(raw.decode("latin-1"))  # the files SpaceEx writes say iso-8859-1
    return loads_spaceex(texts[0], texts[1], source=name, cfg_source=cfg_name, point=point)

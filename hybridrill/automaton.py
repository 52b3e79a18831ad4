"""Hybrid automata: modes, edges and the automaton that holds them.

A :class:`HybridAutomaton` is pure, immutable, validated data:

* a list of continuous **states** and of **parameters** with default values;
* **modes**, each with a **flow** ``{state: sympy expression}`` giving the time derivative of
  every state, and an optional **invariant** (a condition that holds while the mode is active);
* **edges** between modes, each with a **guard** surface ``g(t, x) = 0`` that fires the edge when
  ``g`` crosses zero in the edge's **direction** (``rising``: from negative to positive,
  ``falling``: from positive to negative, ``either``), a **reset** ``{state: expression}``
  applied at the crossing (all right-hand sides are evaluated at the state before the reset),
  and a **priority** (larger wins when several edges fire at the same instant);
* the **initial mode** and **initial state**.

Expressions may use the time symbol ``t`` (:data:`hybridrill.t`), the states and the parameters.
They can be given as sympy objects, numbers, or strings, which are parsed safely
(:mod:`hybridrill.symbolic.expressions`).

Examples
--------
>>> from hybridrill import HybridAutomaton, Mode, Edge
>>> ball = HybridAutomaton(
...     states=["h", "v"],
...     parameters={"g": 9.81, "e": 0.8},
...     modes=[Mode("fall", flow={"h": "v", "v": "-g"})],
...     edges=[Edge("fall", "fall", guard="h", direction="falling", reset={"v": "-e*v"})],
...     initial_mode="fall",
...     initial_state={"h": 1.0, "v": 0.0},
... )
>>> ball.edges[0].label
'fall->fall'
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import cast

import sympy as sp

from .errors import ModelError, did_you_mean
from .symbolic import (
    canonical_symbols,
    check_expression,
    condition_text,
    t,
    to_condition,
    to_expr,
)
from .symbolic.expressions import is_valid_name

__all__ = [
    "Mode",
    "Edge",
    "Automaton",
    "HybridAutomaton",
    "DIRECTIONS",
    "check_states",
    "check_parameters",
]

DIRECTIONS: Mapping[str, int] = MappingProxyType({"rising": 1, "falling": -1, "either": 0})
"""Crossing directions of a guard, and the sign convention of :func:`scipy.integrate.solve_ivp`
events (``+1`` from negative to positive)."""


def _frozen(mapping: Mapping[str, sp.Basic]) -> Mapping[str, sp.Basic]:
    return MappingProxyType(dict(mapping))


def _expressions(values: object, path: Sequence[str]) -> Mapping[str, sp.Expr]:
    """A read-only ``{name: sympy expression}`` from user input (see :func:`to_expr`)."""
    if not isinstance(values, Mapping):
        raise ModelError("expected a mapping {name: expression}", path)
    return _frozen({str(k): to_expr(v, (*path, str(k))) for k, v in values.items()})


@dataclass(frozen=True, eq=False)
class Mode:
    """A mode of a hybrid automaton: where the state evolves by one flow.

    Parameters
    ----------
    name : str
        The mode's name (no white space; model files ask for an identifier).
    flow : mapping of str to expression
        The time derivative of every state in this mode.
    invariant : condition, optional
        A condition (e.g. ``"abs(w) < Dv"``) that holds while the mode is active. The simulator
        checks it when the mode is entered and left; a violation means the guards do not cover
        the mode's boundary.
    outputs : mapping of str to expression, optional
        Values of the automaton's outputs in this mode, overriding the automaton's defaults
        (e.g. the friction torque of a bit, which differs between stick and slip).
    """

    name: str
    flow: Mapping[str, sp.Expr]
    invariant: sp.Basic | None = None
    outputs: Mapping[str, sp.Expr] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or any(c.isspace() for c in self.name):
            raise ModelError(
                f"invalid mode name {self.name!r}; expected a name without spaces", ("modes",)
            )
        if not isinstance(self.flow, Mapping):
            raise ModelError("expected a mapping {state: expression}", ("modes", self.name, "flow"))
        object.__setattr__(self, "flow", _expressions(self.flow, ("modes", self.name, "flow")))
        if self.invariant is not None:
            path = ("modes", self.name, "invariant")
            object.__setattr__(self, "invariant", to_condition(self.invariant, path))
        object.__setattr__(
            self, "outputs", _expressions(self.outputs, ("modes", self.name, "outputs"))
        )

    def __repr__(self) -> str:
        flow = ", ".join(f"{s}' = {e}" for s, e in self.flow.items())
        inv = f", invariant {self.invariant}" if self.invariant is not None else ""
        return f"Mode({self.name!r}: {flow}{inv})"


@dataclass(frozen=True, eq=False)
class Edge:
    """A discrete transition between two modes.

    Parameters
    ----------
    source, target : str
        The names of the modes the edge leaves and enters (they may be equal).
    guard : expression
        The guard surface ``g``: the edge fires when ``g`` crosses zero in ``direction``.
    direction : {"rising", "falling", "either"}
        ``rising`` fires when ``g`` goes from negative to positive, ``falling`` from positive to
        negative, ``either`` on both.
    reset : mapping of str to expression, optional
        New values of some states, evaluated at the state just before the crossing. States not
        named keep their values.
    priority : int, optional
        When several edges fire at the same instant, the largest priority wins (ties: the edge
        declared first).
    name : str, optional
        A label for the edge in the mode trace; by default ``"source->target"``.
    condition : condition, optional
        A condition that must also hold at the crossing (evaluated exactly, at the state before
        the reset) for the edge to fire: the guard set is the crossing of ``g = 0`` restricted
        to ``condition``. Two edges with the same guard and complementary conditions send the
        state to one target or the other.
    sync : str, optional
        A synchronisation label. In a composition, the edges of several components that carry
        the same label fire together: when one of them fires (its guard crosses), every other
        component whose edges use the label takes one of its edges with that label at the same
        instant, or, if one of them cannot (no such edge from its mode has its condition true
        and its guard on its firing side), none does. An edge with a label may have no guard
        (``guard=None``): it then fires only with a partner.
    """

    source: Hashable  # a mode's name; a mode key of a composition (a tuple) for its product
    target: Hashable
    guard: sp.Expr | None
    direction: str
    reset: Mapping[str, sp.Expr] = field(default_factory=dict)
    priority: int = 0
    name: str | None = None
    condition: sp.Basic | None = None
    sync: str | None = None

    def __post_init__(self) -> None:
        where = (f"edges[{self.label}]",)
        if self.sync is not None and not is_valid_name(self.sync):
            raise ModelError(
                f"invalid synchronisation label {self.sync!r}; expected an identifier",
                (*where, "sync"),
            )
        if self.guard is None:
            if self.sync is None:
                raise ModelError(
                    f"edge {self.label!r} has no guard: only an edge with a synchronisation "
                    "label (sync) may go without one",
                    (*where, "guard"),
                )
        else:
            object.__setattr__(self, "guard", to_expr(self.guard, (*where, "guard")))
        object.__setattr__(self, "reset", _expressions(self.reset, (*where, "reset")))
        if self.condition is not None:
            condition = to_condition(self.condition, (*where, "condition"))
            object.__setattr__(self, "condition", condition)

    @property
    def label(self) -> str:
        """The edge's name, or ``"source->target"``."""
        return self.name if self.name is not None else f"{self.source}->{self.target}"

    @property
    def sign(self) -> int:
        """The direction as a sign: ``+1`` rising, ``-1`` falling, ``0`` either."""
        return DIRECTIONS[self.direction]

    def __repr__(self) -> str:
        reset = ", ".join(f"{s} := {e}" for s, e in self.reset.items())
        reset = f", reset {reset}" if reset else ""
        when = f" if {self.condition}" if self.condition is not None else ""
        sync = f" sync {self.sync}" if self.sync is not None else ""
        crossing = "with its partners" if self.guard is None else f"{self.guard} {self.direction}"
        return f"Edge({self.label!r}: {crossing}{when}{sync}{reset})"

    def describe(self) -> list[str]:
        """Readable lines: the crossing, the condition, the reset."""
        if self.guard is None:
            when = f"its partners on label {self.sync} fire"
        else:
            when = f"{sp.sstr(self.guard)} crosses 0 ({self.direction})"
        line = f"edge {self.label}: {self.source} -> {self.target} when {when}"
        if self.condition is not None:
            line += f" and {sp.sstr(self.condition)}"
        if self.sync is not None and self.guard is not None:
            line += f", sync {self.sync}"
        if self.priority:
            line += f", priority {self.priority}"
        return [line, *(f"  reset {s} := {sp.sstr(e)}" for s, e in self.reset.items())]


# the compiled test of Automaton.constraints_hold: parameter values -> whether each holds
_ConstraintTest = Callable[[tuple[float, ...]], list[bool]]


class Automaton:
    """The interface of an automaton, as the compiler and the simulator see it.

    :class:`HybridAutomaton` stores its modes explicitly; a composed port graph
    (:class:`hybridrill.compose.Composition`) builds the product modes it is asked for, for
    analysis (the simulator never does: it runs each component's own modes).
    Modes are identified by hashable *keys*: a name here, a tuple of component modes there.

    Attributes
    ----------
    name : str
    states : tuple of str
        The continuous states, in state-vector order.
    parameters : mapping of str to float
        The parameters and their default values, in parameter-vector order.
    inputs : tuple of str
        External signals the expressions may use; an automaton with inputs is *open* (a
        subsystem) and must be connected before it can be simulated.
    output_names : tuple of str
        The algebraic outputs every mode defines.
    symbols : mapping of str to sympy.Symbol
        ``t``, the states, the parameters and the inputs.
    initial_mode : hashable
    initial_state : mapping of str to float
    components : tuple of str
        The names of the components whose modes make up a mode label.
    """

    name: str
    states: tuple[str, ...]
    parameters: Mapping[str, float]
    inputs: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    symbols: Mapping[str, sp.Symbol]
    initial_mode: Hashable
    initial_state: Mapping[str, float]
    components: tuple[str, ...] = ("main",)

    @property
    def state_symbols(self) -> tuple[sp.Symbol, ...]:
        """The state symbols, in state-vector order."""
        return tuple(self.symbols[s] for s in self.states)

    @property
    def parameter_symbols(self) -> tuple[sp.Symbol, ...]:
        """The parameter symbols, in parameter-vector order."""
        return tuple(self.symbols[p] for p in self.parameters)

    def mode(self, key: Hashable) -> Mode:
        """The mode ``key``, with a flow for every state and a value for every output."""
        raise NotImplementedError

    def edges_from(self, key: Hashable) -> tuple[Edge, ...]:
        """The edges that leave mode ``key``, in declaration order."""
        raise NotImplementedError

    def mode_label(self, key: Hashable) -> dict[str, str]:
        """The mode ``key`` as ``{component: mode name}``."""
        raise NotImplementedError

    def describe(self) -> str:
        """A readable listing of the automaton."""
        raise NotImplementedError

    constraints: tuple[sp.Basic, ...] = ()
    """Conditions the parameter values must meet (``Jb > 0``, ``0 < mu_cb < mu_sb``)."""

    def constraints_hold(self, values: Mapping[str, float]) -> bool:
        """Whether parameter values meet every constraint: a compiled test, built on first
        use (by a simulation; loading a model never generates code), for every run's check;
        :meth:`check_parameter_values` says which condition fails."""
        if not self.constraints:
            return True
        test: _ConstraintTest | None = self.__dict__.get("_constraint_test")
        if test is None:
            from .symbolic.codegen import Argument, generate

            # generate() of a list of conditions makes a function returning a list of bools
            test = cast(
                _ConstraintTest,
                generate(
                    [Argument("p", self.parameter_symbols)], list(self.constraints), "constraints"
                ),
            )
            self.__dict__["_constraint_test"] = test
        try:
            return all(test(tuple(float(values[n]) for n in self.parameters)))
        except (ArithmeticError, ValueError):  # let the exact check explain it
            return False

    def check_parameter_values(self, values: Mapping[str, float]) -> None:
        """Check parameter values against :attr:`constraints`.

        Raises
        ------
        ModelError
            Naming the condition, the values and, in ``path``, its first parameter.
        """
        for condition in self.constraints:
            names = sorted(s.name for s in condition.free_symbols)
            numbers = {self.symbols[n]: float(values[n]) for n in names}
            if not bool(condition.xreplace(numbers)):
                given = ", ".join(f"{n} = {values[n]:g}" for n in names)
                raise ModelError(
                    f"the parameters must satisfy {condition_text(condition)}; got {given}",
                    ("parameters", names[0]) if names else ("parameters",),
                )


class HybridAutomaton(Automaton):
    """An explicit hybrid automaton: states, parameters, modes, edges, initial condition.

    The automaton is validated on construction and immutable afterwards.

    Parameters
    ----------
    states : sequence of str
        The continuous states, in the order used for state vectors (may be empty only for an
        open automaton, i.e. a subsystem with inputs or outputs).
    modes : sequence of Mode, or mapping of name to Mode
        The modes. Every mode gives a flow for every state.
    edges : sequence of Edge, optional
        The discrete transitions.
    parameters : mapping of str to float, optional
        The parameters and their default values.
    initial_mode : str
        The mode at the start of a run (default: the first mode).
    initial_state : mapping of str to float, optional
        The state at the start of a run; all states must be given (default: all zero).
    name : str, optional
        The automaton's name.
    inputs : sequence of str, optional
        External signals that flows, guards, resets and outputs may use (see :class:`Automaton`).
    outputs : mapping of str to expression or None, optional
        Algebraic outputs and their values in every mode; a mode may override them
        (:attr:`Mode.outputs`). An output declared with ``None`` has no default: every mode
        must give it.
    constraints : sequence of conditions, optional
        Conditions on the parameters (``"Jb > 0"``, ``"0 < mu_cb < mu_sb"``), checked for the
        defaults here and for the values of every run by :func:`~hybridrill.simulate`.

    Raises
    ------
    ModelError
        Naming the mode, edge, state or symbol at fault, if anything does not validate: every
        state needs a flow in every mode; expressions may use only ``t``, the states, the
        parameters and the inputs, and supported functions; edges must name existing modes;
        parameters and initial values must be finite.
    """

    def __init__(
        self,
        states: Sequence[str],
        modes: Sequence[Mode] | Mapping[str, Mode],
        edges: Sequence[Edge] = (),
        *,
        parameters: Mapping[str, float] | None = None,
        initial_mode: str | None = None,
        initial_state: Mapping[str, float] | None = None,
        name: str = "automaton",
        inputs: Sequence[str] = (),
        outputs: Mapping[str, object] | None = None,
        constraints: Sequence[object] = (),
    ):
        self.name = str(name)
        outputs = dict(outputs or {})
        declared = tuple(outputs)
        outputs = _expressions({k: v for k, v in outputs.items() if v is not None}, ("outputs",))
        self.states: tuple[str, ...] = check_states(states, open_=bool(inputs or outputs))
        self.parameters: Mapping[str, float] = _frozen(
            check_parameters(parameters or {}, self.states)
        )
        self.inputs: tuple[str, ...] = _check_names(
            inputs, "input", (*self.states, *self.parameters)
        )
        taken = (*self.states, *self.parameters, *self.inputs)
        self.output_names: tuple[str, ...] = _check_names(declared, "output", taken)
        self.symbols: Mapping[str, sp.Symbol] = _frozen(
            {"t": t, **{n: sp.Symbol(n) for n in taken}}
        )
        self.outputs: Mapping[str, sp.Expr] = _frozen(
            {n: self._checked(e, ("outputs", n)) for n, e in outputs.items()}
        )
        self.modes: Mapping[str, Mode] = _frozen(self._check_modes(modes))
        self.edges: tuple[Edge, ...] = tuple(self._check_edges(edges))
        self._edges_from: dict[str, tuple[Edge, ...]] = {
            m: tuple(e for e in self.edges if e.source == m) for m in self.modes
        }
        if initial_mode is None:
            initial_mode = next(iter(self.modes))
        if initial_mode not in self.modes:
            raise ModelError(_unknown("mode", initial_mode, self.modes), ("initial_mode",))
        self.initial_mode: str = initial_mode
        self.initial_state: Mapping[str, float] = _frozen(
            _check_initial_state(initial_state, self.states)
        )
        self.constraints: tuple[sp.Basic, ...] = tuple(
            self._check_constraint(c, i) for i, c in enumerate(constraints)
        )
        self.check_parameter_values(self.parameters)

    def _check_constraint(self, constraint: object, index: int) -> sp.Basic:
        path = (f"constraints[{index}]",)
        condition = canonical_symbols(to_condition(constraint, path), self.symbols)
        check_expression(condition, self.parameters, path, condition=True)
        return condition

    # -- the interface used by the compiler and the simulator -------------------------------
    def mode(self, key: Hashable) -> Mode:
        """The mode named ``key``."""
        if isinstance(key, str) and key in self.modes:
            return self.modes[key]
        raise ModelError(_unknown("mode", key, self.modes))

    def edges_from(self, key: Hashable) -> tuple[Edge, ...]:
        """The edges that leave mode ``key``, in declaration order."""
        return self._edges_from[self.mode(key).name]

    def mode_label(self, key: Hashable) -> dict[str, str]:
        """The mode ``key`` as ``{component: mode name}`` (here ``{"main": key}``)."""
        return {"main": str(key)}

    # -- validation --------------------------------------------------------------------------
    def _checked(self, expr: sp.Basic, path: Sequence[str], condition: bool = False) -> sp.Basic:
        expr = canonical_symbols(expr, self.symbols)
        check_expression(expr, tuple(self.symbols), path, condition=condition)
        return expr

    def _check_modes(self, modes) -> dict[str, Mode]:
        if isinstance(modes, Mapping):
            items = list(modes.items())
        else:
            items = [(getattr(m, "name", None), m) for m in modes]
        if not items:
            raise ModelError("an automaton needs at least one mode", ("modes",))
        checked: dict[str, Mode] = {}
        for key, mode in items:
            if not isinstance(mode, Mode):
                raise ModelError(f"expected a Mode, got {type(mode).__name__}", ("modes", str(key)))
            if key != mode.name:
                raise ModelError(f"mode {mode.name!r} is filed under {key!r}", ("modes", str(key)))
            if mode.name in checked:
                raise ModelError(f"mode {mode.name!r} is declared twice", ("modes", mode.name))
            checked[mode.name] = self._check_mode(mode)
        return checked

    def _check_mode(self, mode: Mode) -> Mode:
        where = ("modes", mode.name)
        missing = [s for s in self.states if s not in mode.flow]
        if missing:
            raise ModelError(
                f"mode {mode.name!r} has no flow for state(s) {', '.join(map(repr, missing))}",
                (*where, "flow"),
            )
        for state in mode.flow:
            if state not in self.states:
                raise ModelError(_unknown("state", state, self.states), (*where, "flow", state))
        for output in mode.outputs:
            if output not in self.output_names:
                raise ModelError(
                    _unknown("output", output, self.output_names), (*where, "outputs", output)
                )
        undefined = [
            o for o in self.output_names if o not in mode.outputs and o not in self.outputs
        ]
        if undefined:
            raise ModelError(
                f"mode {mode.name!r} gives no value for output(s) "
                f"{', '.join(map(repr, undefined))}, which have no default",
                (*where, "outputs"),
            )
        flow = {s: self._checked(mode.flow[s], (*where, "flow", s)) for s in self.states}
        outputs = {
            o: self._checked(mode.outputs[o], (*where, "outputs", o))
            if o in mode.outputs
            else self.outputs[o]
            for o in self.output_names
        }
        invariant = mode.invariant
        if invariant is not None:
            invariant = self._checked(invariant, (*where, "invariant"), condition=True)
        return Mode(mode.name, flow, invariant, outputs)

    def _check_edges(self, edges: Iterable[Edge]) -> list[Edge]:
        checked: list[Edge] = []
        labels: set[str] = set()
        for i, edge in enumerate(edges):
            where = (f"edges[{i}]",)
            if not isinstance(edge, Edge):
                raise ModelError(f"expected an Edge, got {type(edge).__name__}", where)
            for end in ("source", "target"):
                if getattr(edge, end) not in self.modes:
                    raise ModelError(
                        _unknown("mode", getattr(edge, end), self.modes), (*where, end)
                    )
            if edge.direction not in DIRECTIONS:
                raise ModelError(
                    f"direction {edge.direction!r} of edge {edge.label!r} is not one of "
                    "rising, falling, either",
                    (*where, "direction"),
                )
            if isinstance(edge.priority, bool) or not isinstance(edge.priority, int):
                raise ModelError("expected an integer priority", (*where, "priority"))
            if edge.label in labels:
                raise ModelError(
                    f"two edges are labelled {edge.label!r}; give them distinct names",
                    (*where, "name"),
                )
            labels.add(edge.label)
            guard = None if edge.guard is None else self._checked(edge.guard, (*where, "guard"))
            if guard is not None and not guard.free_symbols:
                raise ModelError(
                    f"the guard of edge {edge.label!r} is the constant {guard}: "
                    "it never crosses zero",
                    (*where, "guard"),
                )
            reset = {}
            for state, expr in edge.reset.items():
                if state not in self.states:
                    raise ModelError(
                        _unknown("state", state, self.states), (*where, "reset", state)
                    )
                reset[state] = self._checked(expr, (*where, "reset", state))
            condition = edge.condition
            if condition is not None:
                condition = self._checked(condition, (*where, "condition"), condition=True)
            checked.append(
                Edge(
                    edge.source,
                    edge.target,
                    guard,
                    edge.direction,
                    reset,
                    edge.priority,
                    edge.name,
                    condition,
                    edge.sync,
                )
            )
        return checked

    # -- presentation ------------------------------------------------------------------------
    def __repr__(self) -> str:
        return (
            f"HybridAutomaton({self.name!r}, states={list(self.states)}, "
            f"modes={list(self.modes)}, edges={[e.label for e in self.edges]})"
        )

    def describe(
        self,
        indent: str = "  ",
        title: str | None = None,
        parameters: Sequence[str] | None = None,
    ) -> str:
        """A readable listing of states, parameters, modes (flows, invariants) and edges.

        Parameters
        ----------
        indent : str, optional
            The indent of a level.
        title : str, optional
            The first line (default ``automaton NAME``).
        parameters : sequence of str, optional
            The lines that say the parameters, instead of ``parameters: NAME = VALUE, ...``
            (a component says which values its model sets, and which it leaves at their
            defaults).
        """
        title = f"automaton {self.name}" if title is None else title
        lines = [title, f"{indent}states: {', '.join(self.states) or '-'}"]
        if parameters is not None:
            lines.extend(f"{indent}{line}" for line in parameters)
        elif self.parameters:
            params = ", ".join(f"{k} = {v:g}" for k, v in self.parameters.items())
            lines.append(f"{indent}parameters: {params}")
        if self.inputs:
            lines.append(f"{indent}inputs: {', '.join(self.inputs)}")
        if self.states:
            init = ", ".join(f"{k} = {v:g}" for k, v in self.initial_state.items())
            lines.append(f"{indent}initial: mode {self.initial_mode}; {init}")
        for mode in self.modes.values():
            lines.append(f"{indent}mode {mode.name}")
            lines.extend(f"{indent * 2}d{s}/dt = {sp.sstr(e)}" for s, e in mode.flow.items())
            lines.extend(f"{indent * 2}{o} = {sp.sstr(e)}" for o, e in mode.outputs.items())
            if mode.invariant is not None:
                lines.append(f"{indent * 2}invariant: {sp.sstr(mode.invariant)}")
        for edge in self.edges:
            lines.extend(indent + line for line in edge.describe())
        return "\n".join(lines)


def _unknown(kind: str, name: object, known: Iterable[str]) -> str:
    known = list(known)
    hint = did_you_mean(name, known) if isinstance(name, str) else ""
    return f"unknown {kind} {name!r}{hint}; expected one of: {', '.join(known)}"


def check_states(states: Sequence[str], open_: bool = False) -> tuple[str, ...]:
    """Validate a list of state names: unique identifiers other than ``t``; non-empty unless
    the automaton is open (``open_``: it has inputs or outputs)."""
    if isinstance(states, str) or not isinstance(states, Sequence):
        raise ModelError("expected a list of state names", ("states",))
    if not states and not open_:
        raise ModelError("an automaton needs at least one state", ("states",))
    seen: set[str] = set()
    for name in states:
        if not is_valid_name(name):
            raise ModelError(
                f"invalid state name {name!r}; expected an identifier other than 't'", ("states",)
            )
        if name in seen:
            raise ModelError(f"state {name!r} is declared twice", ("states",))
        seen.add(name)
    return tuple(states)


def _check_names(names: Sequence[str], kind: str, taken: Sequence[str]) -> tuple[str, ...]:
    if isinstance(names, str) or not isinstance(names, Sequence):
        raise ModelError(f"expected a list of {kind} names", (f"{kind}s",))
    seen: set[str] = set()
    for name in names:
        if not is_valid_name(name):
            raise ModelError(f"invalid {kind} name {name!r}; expected an identifier", (f"{kind}s",))
        if name in taken or name in seen:
            raise ModelError(f"{kind} {name!r} clashes with another name", (f"{kind}s", name))
        seen.add(name)
    return tuple(names)


def _finite(value: object, path: Sequence[str]) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelError(f"expected a number, got {value!r}", path)
    value = float(value)
    if not math.isfinite(value):
        raise ModelError(f"expected a finite number, got {value!r}", path)
    return value


def check_parameters(parameters: Mapping[str, float], states: Sequence[str]) -> dict[str, float]:
    """Validate parameters: identifiers, not states, with finite values."""
    if not isinstance(parameters, Mapping):
        raise ModelError("expected a mapping {name: value}", ("parameters",))
    checked = {}
    for name, value in parameters.items():
        if not is_valid_name(name):
            raise ModelError(
                f"invalid parameter name {name!r}; expected an identifier other than 't'",
                ("parameters",),
            )
        if name in states:
            raise ModelError(f"{name!r} is both a state and a parameter", ("parameters", name))
        checked[name] = _finite(value, ("parameters", name))
    return checked


def _check_initial_state(values: Mapping[str, float] | None, states: Sequence[str]) -> dict:
    if values is None:
        return {s: 0.0 for s in states}
    if not isinstance(values, Mapping):
        raise ModelError("expected a mapping {state: value}", ("initial_state",))
    for name in values:
        if name not in states:
            raise ModelError(_unknown("state", name, states), ("initial_state", str(name)))
    missing = [s for s in states if s not in values]
    if missing:
        raise ModelError(
            f"no initial value for state(s) {', '.join(map(repr, missing))}", ("initial_state",)
        )
    return {s: _finite(values[s], ("initial_state", s)) for s in states}

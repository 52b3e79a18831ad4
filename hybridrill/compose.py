"""The composed model of a port graph: components with a mode each, never a product.

A :class:`Composition` is what :meth:`hybridrill.graph.PortGraph.compose` gives, and what the
simulator runs. Its mode is a **vector**, one mode per component; the simulator runs each
component's own kernel (compiled once per distinct component definition, see
:mod:`hybridrill.kernels`) and evaluates the outputs that drive inputs in :attr:`order`, the
topological order of the port-level signal graph. A mode change of one component compiles
nothing.

For users and for analysis it is an :class:`~hybridrill.automaton.Automaton` like any other,
named as follows:

* its states are the components' states, named ``component.state``;
* its parameters are the graph's model-level parameters plus every component parameter that was
  given as a number (or left at its default), named ``component.parameter``; a component
  parameter given as an expression of model-level parameters follows them;
* its outputs are ``component.output``; a mode key is a tuple of component modes in the order
  of :attr:`components`, and :meth:`mode_label` makes it ``{component: mode}``;
* each of its edges is one component's edge, labelled ``component.edge``.

:meth:`mode` and :meth:`edges_from` build a product mode symbolically, with the inputs replaced
by the outputs that drive them, for analysis (the linearisation of a mode, exports, the
property tests' independent evaluator). The simulator never calls them;
:attr:`built_modes` lists what they built.
"""

from __future__ import annotations

from collections.abc import Collection, Hashable, Mapping
from dataclasses import dataclass
from functools import cached_property

import networkx as nx
import numpy as np
import sympy as sp

from .automaton import Automaton, Edge, HybridAutomaton, Mode
from .errors import ModelError
from .symbolic import condition_text
from .symbolic import t as TIME
from .symbolic.codegen import Argument, generate

__all__ = ["Composition", "Part"]


@dataclass(frozen=True)
class Part:
    """One component of a composition.

    Attributes
    ----------
    name : str
    automaton : HybridAutomaton
        Its definition (the subsystem's automaton, in local names).
    type_name : str
    values : mapping of str to float or sympy.Expr
        Its parameters that were set: numbers, or expressions of the model-level parameters.
    """

    name: str
    automaton: HybridAutomaton
    type_name: str
    values: Mapping[str, float | sp.Expr]

    def parameter(self, local: str) -> str | sp.Expr:
        """Where the value of parameter ``local`` comes from: the name of a parameter of the
        composition, or an expression of model-level parameters."""
        value = self.values.get(local)
        return value if isinstance(value, sp.Expr) else f"{self.name}.{local}"


class Composition(Automaton):
    """The composed model of a port graph (see the module docstring).

    Make one with :meth:`hybridrill.graph.PortGraph.compose`.

    Attributes
    ----------
    graph : PortGraph
        The port graph: the one store of the components and connections.
    parts : tuple of Part
        The components, in the order they were added.
    order : tuple of (str, str)
        Every output as ``(component, output)``, in an order in which each comes after the
        outputs it depends on directly.
    levels : dict of (str, str) to int
        Each output's level: 0 if it depends on no other output directly, else one more than
        the highest level of those it depends on (the outputs of one level are independent).
    """

    def __init__(self, graph, signals: nx.DiGraph):
        self.graph = graph
        self.name = graph.name
        self.parts = tuple(
            Part(c, graph.subsystem(c).automaton, graph.subsystem(c).type_name, graph.values(c))
            for c in graph.graph
        )
        self._parts = {p.name: p for p in self.parts}
        self.components = tuple(self._parts)
        outputs = {(p.name, o) for p in self.parts for o in p.automaton.output_names}
        level: dict[tuple[str, str], int] = {}
        for node in nx.topological_sort(signals):  # an input's level: its driver's
            above = [level[n] for n in signals.predecessors(node)]
            level[node] = 1 + max(above, default=-1) if node in outputs else max(above, default=-1)
        self.order = tuple(node for node in level if node in outputs)
        self.levels = {node: level[node] for node in self.order}
        states: list[str] = []
        output_names: list[str] = []
        parameters: dict[str, float] = dict(graph.parameters)
        initial: dict[str, float] = {}
        for part in self.parts:
            a, c = part.automaton, part.name
            states.extend(f"{c}.{s}" for s in a.states)
            start = {**a.initial_state, **graph.initial(c)}
            initial.update({f"{c}.{s}": v for s, v in start.items()})
            for p, default in a.parameters.items():
                value = part.values.get(p, default)
                if not isinstance(value, sp.Expr):
                    parameters[f"{c}.{p}"] = float(value)
            output_names.extend(f"{c}.{o}" for o in a.output_names)
        self.states = tuple(states)
        self.parameters = parameters
        self.inputs = ()
        self.output_names = tuple(output_names)
        self.symbols = {"t": TIME, **{n: sp.Symbol(n) for n in (*states, *parameters)}}
        self.initial_state = initial
        self.initial_mode = tuple(graph.initial_mode(p.name) for p in self.parts)
        self._static = {p.name: self._static_substitution(p) for p in self.parts}
        self._values: tuple | None = None  # the numeric map of part_values, made on first use
        self._held: tuple | None = None  # the last parameter values that met the constraints
        self.check_parameter_values(self.parameters)
        self._modes: dict[tuple, Mode] = {}
        self._edges: dict[tuple, tuple[Edge, ...]] = {}

    @cached_property
    def constraints(self) -> tuple[sp.Basic, ...]:  # type: ignore[override]
        """The components' constraints, in the composition's names."""
        return tuple(
            condition.xreplace(self._static[part.name])
            for part in self.parts
            for condition in part.automaton.constraints
        )

    def part(self, name: str) -> Part:
        """The component ``name``."""
        return self._parts[name]

    def _static_substitution(self, part: Part) -> dict[sp.Symbol, sp.Expr]:
        a = part.automaton
        replace: dict[sp.Symbol, sp.Expr] = {
            a.symbols[s]: self.symbols[f"{part.name}.{s}"] for s in a.states
        }
        for p in a.parameters:
            source = part.parameter(p)
            replace[a.symbols[p]] = self.symbols[source] if isinstance(source, str) else source
        return replace

    def part_values(self, values: Mapping[str, float]) -> np.ndarray:
        """The value of every component parameter for the composition's parameter ``values``,
        component after component, each in its own parameter order (the parameter vector of
        the instances, see :mod:`hybridrill.engine.layout`)."""
        if self._values is None:
            sources = [part.parameter(p) for part in self.parts for p in part.automaton.parameters]
            names = list(self.parameters)
            index = np.array([names.index(s) if isinstance(s, str) else -1 for s in sources])
            exprs = list(dict.fromkeys(s for s in sources if not isinstance(s, str)))
            where = np.flatnonzero(index < 0)
            slot = np.array([exprs.index(sources[k]) for k in where], dtype=np.int64)
            symbols = [self.symbols[n] for n in names]
            function = generate([Argument("p", symbols)], exprs, "parameters") if exprs else None
            self._values = (index, where, slot, function)
        index, where, slot, function = self._values
        given = np.array([float(values[n]) for n in self.parameters])
        out = given[np.maximum(index, 0)] if len(index) else np.empty(0)
        if function is not None:
            out[where] = np.asarray(function(tuple(given.tolist())), dtype=float)[slot]
        return out

    def constraints_hold(self, values: Mapping[str, float]) -> bool:
        """Whether parameter values meet every component's constraints: each definition's
        compiled test on the values of each of its instances (remembered for the last
        values that held, which repeated runs of one point ask again)."""
        point = tuple(float(values[n]) for n in self.parameters)
        if point == self._held:
            return True
        local = self.part_values(values)
        start = 0
        for part in self.parts:
            n = len(part.automaton.parameters)
            if part.automaton.constraints and not part.automaton.constraints_hold(
                dict(zip(part.automaton.parameters, local[start : start + n].tolist()))
            ):
                return False
            start += n
        self._held = point
        return True

    def check_parameter_values(self, values: Mapping[str, float]) -> None:
        """Check parameter values against the components' constraints, exactly (with sympy:
        no code is generated, so loading a model runs none; a simulation tests its values with
        the compiled :meth:`constraints_hold` first). Each condition of a definition is
        decided once per distinct set of values: a thousand identical inertias, once.

        Raises
        ------
        ModelError
            Naming the component, its condition in its own names, and the values; ``path`` is
            ``(component, parameter)``.
        """
        decided: dict[tuple, bool] = {}
        worked: dict[sp.Expr, float] = {}
        for part in self.parts:
            a = part.automaton
            for local in a.constraints:
                names = sorted(s.name for s in local.free_symbols)
                numbers = tuple(self._local(part, n, values, worked) for n in names)
                key = (local, numbers)
                if key not in decided:
                    bound = dict(zip((a.symbols[n] for n in names), numbers))
                    decided[key] = bool(local.xreplace(bound))
                if not decided[key]:
                    given = ", ".join(f"{n} = {v:g}" for n, v in zip(names, numbers))
                    raise ModelError(
                        f"component {part.name!r} ({part.type_name}) "
                        f"needs {condition_text(local)}; got {given}",
                        (part.name, names[0]) if names else (part.name,),
                    )

    def _local(self, part: Part, name: str, values: Mapping[str, float], worked) -> float:
        """The value of parameter ``name`` of ``part`` for the composition's ``values``."""
        source = part.parameter(name)
        if isinstance(source, str):
            return float(values[source])
        if source not in worked:
            numbers = {s: float(values[s.name]) for s in source.free_symbols}
            worked[source] = float(source.xreplace(numbers))
        return worked[source]

    # -- the Automaton interface -------------------------------------------------------------
    def check_key(self, key: Hashable) -> tuple:
        """``key`` as a mode of the composition, checked.

        Raises
        ------
        ModelError
            If it is not a tuple of one mode per component.
        """
        if not isinstance(key, tuple) or len(key) != len(self.components):
            raise ModelError(
                f"a mode of {self.name!r} is a tuple of {len(self.components)} component modes "
                f"({', '.join(self.components)}), got {key!r}"
            )
        for part, m in zip(self.parts, key):
            if m not in part.automaton.modes:
                modes = ", ".join(part.automaton.modes)
                raise ModelError(f"component {part.name!r} has no mode {m!r}; its modes: {modes}")
        return key

    def mode(self, key: Hashable) -> Mode:
        """The product mode ``key``, built symbolically (for analysis; see the module
        docstring)."""
        key = self.check_key(key)
        if key not in self._modes:
            self._modes[key] = self._build_mode(key)
        return self._modes[key]

    def edges_from(self, key: Hashable) -> tuple[Edge, ...]:
        """The edges that leave the product mode ``key``, built symbolically (for analysis)."""
        key = self.check_key(key)
        if key not in self._edges:
            self._edges[key] = self._build_edges(key)
        return self._edges[key]

    def mode_label(self, key: Hashable) -> dict[str, str]:
        return dict(zip(self.components, self.check_key(key)))

    @property
    def built_modes(self) -> tuple[tuple, ...]:
        """The product modes built so far by :meth:`mode` (the simulator builds none)."""
        return tuple(self._modes)

    # -- product modes, for analysis ---------------------------------------------------------
    def _substitutions(self, key: tuple) -> dict[str, dict[sp.Symbol, sp.Expr]]:
        """For each component, the composed expression of each local symbol in mode ``key``:
        an input is replaced by the output that drives it, itself resolved through the inputs
        it depends on directly (the graph has no algebraic loop, so this ends)."""
        modes = dict(zip(self.components, key))
        resolved: dict[tuple[str, str], sp.Expr] = {}

        def input_value(c: str, name: str) -> sp.Expr:
            driver = self.graph.driver(c, name)
            if driver is None:
                return sp.Float(self.graph.subsystem(c).inputs[name].default)
            return output_value(*driver)

        def output_value(c: str, name: str) -> sp.Expr:
            if (c, name) not in resolved:
                a = self._parts[c].automaton
                local = a.modes[modes[c]].outputs[name]
                replace = dict(self._static[c])
                for symbol in local.free_symbols:
                    if symbol.name in a.inputs:
                        replace[symbol] = input_value(c, symbol.name)
                resolved[(c, name)] = local.xreplace(replace)
            return resolved[(c, name)]

        result = {}
        for part in self.parts:
            a, c = part.automaton, part.name
            replace = dict(self._static[c])
            replace.update({a.symbols[i]: input_value(c, i) for i in a.inputs})
            result[c] = replace
        return result

    def _build_mode(self, key: tuple) -> Mode:
        subs = self._substitutions(key)
        flow, outputs, invariants = {}, {}, []
        for part, m in zip(self.parts, key):
            local, c = part.automaton.modes[m], part.name
            replace = subs[c]
            flow.update({f"{c}.{s}": e.xreplace(replace) for s, e in local.flow.items()})
            outputs.update({f"{c}.{o}": e.xreplace(replace) for o, e in local.outputs.items()})
            if local.invariant is not None:
                invariants.append(local.invariant.xreplace(replace))
        name = ";".join(f"{c}={m}" for c, m in zip(self.components, key))
        invariant = sp.And(*invariants) if invariants else None
        return Mode(name, flow, invariant, outputs)

    def _build_edges(self, key: tuple) -> tuple[Edge, ...]:
        subs = self._substitutions(key)
        edges = []
        for i, part in enumerate(self.parts):
            replace, c = subs[part.name], part.name
            for edge in part.automaton.edges_from(key[i]):
                target = (*key[:i], edge.target, *key[i + 1 :])
                edges.append(
                    Edge(
                        source=key,
                        target=target,
                        guard=None if edge.guard is None else edge.guard.xreplace(replace),
                        direction=edge.direction,
                        reset={f"{c}.{s}": e.xreplace(replace) for s, e in edge.reset.items()},
                        priority=edge.priority,
                        name=f"{c}.{edge.label}",
                        condition=None
                        if edge.condition is None
                        else edge.condition.xreplace(replace),
                        sync=edge.sync,
                    )
                )
        return tuple(edges)

    # -- presentation ------------------------------------------------------------------------
    def __repr__(self) -> str:
        return (
            f"Composition({self.name!r}: {len(self.components)} components, "
            f"{len(self.states)} states)"
        )

    def describe(self, only: Collection[str] | None = None) -> str:
        """The port graph, then every component's automaton in its local names, with the
        values its parameters are given (``parameters set: ...``) apart from the defaults it
        leaves them (``parameters left at their defaults: ...``); ``only``: of those
        components."""
        lines = [self.graph.describe(only)]
        if self.graph.parameters:
            params = ", ".join(f"{k} = {v:g}" for k, v in self.graph.parameters.items())
            lines.append(f"model parameters: {params}")
        for part in self.parts:
            if only is not None and part.name not in only:
                continue
            title = f"component {part.name} ({part.type_name})"
            lines.append(part.automaton.describe("    ", title, self._parameter_lines(part)))
        return "\n".join(lines)

    def _parameter_lines(self, part: Part) -> list[str]:
        """What ``part``'s parameters are: the values the model sets (an expression with its
        value), then the defaults it leaves; nothing for a part without parameters."""
        if not part.automaton.parameters:
            return []
        model = {sp.Symbol(k): sp.Float(v) for k, v in self.graph.parameters.items()}

        def shown(value: float | sp.Expr) -> str:
            if not isinstance(value, sp.Expr):
                return f"{value:g}"
            number = value.xreplace(model)
            return sp.sstr(value) + (f" (= {float(number):g})" if number.is_number else "")

        given = ", ".join(f"{k} = {shown(v)}" for k, v in part.values.items()) or "none"
        lines = [f"parameters set: {given}"]
        defaults = self.graph.defaults(part.name)
        if defaults:
            left = ", ".join(f"{k} = {v:g}" for k, v in defaults.items())
            lines.append(f"parameters left at their defaults: {left}")
        return lines

"""Port graphs: subsystems wired output-to-input, checked, and flattened into one automaton.

A :class:`PortGraph` holds named components (:class:`~hybridrill.ports.Subsystem`) and the
connections between their ports, in a :mod:`networkx` graph. :meth:`PortGraph.check` verifies
that every input is driven exactly once (or has a default), that connected ports carry the same
kind, and that there is no algebraic loop (a cycle through outputs that depend directly on
inputs). :meth:`PortGraph.flatten` then gives a :class:`FlatAutomaton`:

* its states are the components' states, named ``component.state``;
* its parameters are the graph's model-level parameters plus every component parameter that was
  given as a number (or left at its default), named ``component.parameter``; a component
  parameter given as an expression of model-level parameters is substituted;
* its modes are tuples of component modes, built only when a run reaches them;
* each of its edges is one component's edge (its guard, condition and reset, with the inputs
  replaced by the outputs that drive them in the current mode), labelled
  ``component.edge``; the other components keep their modes.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from dataclasses import dataclass

import networkx as nx
import sympy as sp

from .automaton import Automaton, Edge, Mode, check_parameters
from .errors import ModelError, PortGraphError
from .io.expressions import is_valid_identifier, parse_expression
from .ports import Subsystem
from .symbolic import canonical_symbols, check_expression, condition_text, to_expr
from .symbolic import t as TIME

__all__ = ["PortGraph", "FlatAutomaton"]


@dataclass(frozen=True)
class _Component:
    name: str
    subsystem: Subsystem
    values: Mapping[str, float | sp.Expr]  # parameter -> number or model-level expression


def _article(kind: str) -> str:
    return f"{'an' if kind[0] in 'aeiou' else 'a'} {kind}"


def _split(reference: str, what: str) -> tuple[str, str]:
    if not isinstance(reference, str) or reference.count(".") != 1:
        raise PortGraphError(f"{what} {reference!r} is not of the form 'component.port'")
    component, port = reference.split(".")
    return component, port


class PortGraph:
    """Subsystems connected through typed ports.

    Parameters
    ----------
    parameters : mapping of str to float, optional
        Model-level parameters; component parameters may be expressions of them.
    name : str, optional

    Examples
    --------
    >>> from hybridrill.components import rotary_table, pid
    >>> graph = PortGraph({"Omega": 16.0})
    >>> graph.add("table", rotary_table()).add("pid", pid(), Omega="Omega")
    PortGraph('model': 2 components, 0 connections)
    >>> graph.connect("pid.torque", "table.drive").connect("table.angle", "pid.angle")
    PortGraph('model': 2 components, 2 connections)
    """

    def __init__(self, parameters: Mapping[str, float] | None = None, *, name: str = "model"):
        self.name = name
        self.parameters: dict[str, float] = check_parameters(parameters or {}, ())
        self._symbols = {n: sp.Symbol(n) for n in self.parameters}  # parameters are constants
        self.graph = nx.MultiDiGraph()
        self._components: dict[str, _Component] = {}
        self._drivers: dict[tuple[str, str], tuple[str, str]] = {}

    # -- building ----------------------------------------------------------------------------
    def add(self, name: str, subsystem: Subsystem, **values: float | str | sp.Expr) -> PortGraph:
        """Add a component; ``values`` set its parameters (numbers, or expressions of the
        model-level parameters). Returns the graph."""
        if not is_valid_identifier(name):
            raise PortGraphError(f"invalid component name {name!r}; expected an identifier")
        if name in self._components:
            raise PortGraphError(f"component {name!r} is added twice")
        if name in self.parameters:
            raise PortGraphError(f"component {name!r} has the name of a model parameter")
        if not isinstance(subsystem, Subsystem):
            raise PortGraphError(f"component {name!r}: expected a Subsystem")
        known = subsystem.automaton.parameters
        checked: dict[str, float | sp.Expr] = {}
        for key, value in values.items():
            if key not in known:
                raise PortGraphError(
                    f"component {name!r} ({subsystem.type_name}) has no parameter {key!r}; "
                    f"its parameters: {', '.join(known) or 'none'}",
                    (name, key),
                )
            checked[key] = self._value(name, key, value)
        self._components[name] = _Component(name, subsystem, checked)
        self.graph.add_node(name, type=subsystem.type_name)
        return self

    def _value(self, component: str, key: str, value: object) -> float | sp.Expr:
        path = (component, key)
        if isinstance(value, str):
            return parse_expression(value, self._symbols, path=path)
        expr = to_expr(value, path)
        if expr.is_Number:
            return float(expr)
        expr = canonical_symbols(expr, self._symbols)
        check_expression(expr, self.parameters, path)
        return expr

    def connect(self, source: str, target: str) -> PortGraph:
        """Connect output ``source`` (``"component.port"``) to input ``target``. Returns the
        graph."""
        c_out, p_out = _split(source, "source")
        c_in, p_in = _split(target, "target")
        out = self._port(c_out, p_out, "output")
        into = self._port(c_in, p_in, "input")
        if out.kind != into.kind:
            raise PortGraphError(
                f"kind mismatch: {source!r} gives {_article(out.kind)} but {target!r} takes "
                f"{_article(into.kind)}"
            )
        if (c_in, p_in) in self._drivers:
            other = ".".join(self._drivers[(c_in, p_in)])
            raise PortGraphError(f"input {target!r} is driven twice: by {other!r} and {source!r}")
        self._drivers[(c_in, p_in)] = (c_out, p_out)
        self.graph.add_edge(c_out, c_in, source=p_out, target=p_in, kind=out.kind)
        return self

    def _port(self, component: str, port: str, direction: str):
        if component not in self._components:
            raise PortGraphError(
                f"unknown component {component!r}; components: "
                f"{', '.join(self._components) or 'none'}"
            )
        subsystem = self._components[component].subsystem
        ports = subsystem.outputs if direction == "output" else subsystem.inputs
        if port not in ports:
            other = subsystem.inputs if direction == "output" else subsystem.outputs
            hint = f" ({port!r} is an {'input' if direction == 'output' else 'output'})"
            raise PortGraphError(
                f"{component!r} ({subsystem.type_name}) has no {direction} {port!r}"
                f"{hint if port in other else ''}; its {direction}s: {', '.join(ports) or 'none'}"
            )
        return ports[port]

    # -- checking ----------------------------------------------------------------------------
    def check(self) -> None:
        """Check that every input is driven (or has a default) and that there is no
        algebraic loop.

        Raises
        ------
        PortGraphError
            Naming the undriven input(s) or the loop.
        """
        if not self._components:
            raise PortGraphError("the port graph has no components")
        undriven = [
            f"{c}.{p} ({port.kind})"
            for c, comp in self._components.items()
            for p, port in comp.subsystem.inputs.items()
            if port.default is None and (c, p) not in self._drivers
        ]
        if undriven:
            raise PortGraphError(
                f"input(s) not driven: {', '.join(undriven)}; connect an output of the same "
                "kind to each"
            )
        signals = nx.DiGraph()
        for (c_in, p_in), (c_out, p_out) in self._drivers.items():
            signals.add_edge(f"{c_out}.{p_out}", f"{c_in}.{p_in}")
        for c, comp in self._components.items():
            for output, depends in comp.subsystem.feedthrough().items():
                for port in depends:
                    signals.add_edge(f"{c}.{port}", f"{c}.{output}")
        try:
            cycle = nx.find_cycle(signals)
        except nx.NetworkXNoCycle:
            return
        path = " -> ".join([cycle[0][0], *(v for _, v in cycle)])
        raise PortGraphError(
            f"algebraic loop: {path} (each output on it depends directly on the input before it)"
        )

    def flatten(self) -> FlatAutomaton:
        """Check the graph and flatten it into one automaton (see the module docstring)."""
        self.check()
        return FlatAutomaton(self)

    # -- presentation ------------------------------------------------------------------------
    @property
    def components(self) -> Mapping[str, Subsystem]:
        """The components, by name."""
        return {name: comp.subsystem for name, comp in self._components.items()}

    @property
    def connections(self) -> list[tuple[str, str]]:
        """``(source, target)`` port references, in the order they were made."""
        return [(f"{co}.{po}", f"{ci}.{pi}") for (ci, pi), (co, po) in self._drivers.items()]

    def __repr__(self) -> str:
        return (
            f"PortGraph({self.name!r}: {len(self._components)} components, "
            f"{len(self._drivers)} connections)"
        )

    def describe(self) -> str:
        """The port graph drawn as text: components with their ports, then the wiring."""
        lines = [f"port graph {self.name}: {len(self._components)} components"]
        width = max((len(c) for c in self._components), default=0)
        for name, comp in self._components.items():
            sub = comp.subsystem
            modes = ", ".join(sub.automaton.modes)
            lines.append(f"  [{name:<{width}}] {sub.type_name}  (modes: {modes})")
            for port in sub.inputs.values():
                driver = self._drivers.get((name, port.name))
                source = ".".join(driver) if driver else f"default {port.default:g}"
                lines.append(f"  {'':<{width}}   >- {port.name:<14} {port.kind:<8} <- {source}")
            for port in sub.outputs.values():
                targets = [
                    f"{ci}.{pi}" for (ci, pi), d in self._drivers.items() if d == (name, port.name)
                ]
                lines.append(
                    f"  {'':<{width}}   -> {port.name:<14} {port.kind:<8} -> "
                    f"{', '.join(targets) or '(not connected)'}"
                )
        return "\n".join(lines)


class FlatAutomaton(Automaton):
    """The automaton of a port graph, with product modes built on demand.

    Use :meth:`PortGraph.flatten` to make one. Mode keys are tuples of component mode names in
    the order of :attr:`components`; :meth:`mode_label` turns a key into
    ``{component: mode}``.
    """

    def __init__(self, graph: PortGraph):
        self.graph = graph
        self.name = graph.name
        self._parts = dict(graph._components)
        self.components = tuple(self._parts)
        self._drivers = dict(graph._drivers)
        states, parameters, outputs, initial = [], dict(graph.parameters), [], {}
        for c, comp in self._parts.items():
            a = comp.subsystem.automaton
            states.extend(f"{c}.{s}" for s in a.states)
            initial.update({f"{c}.{s}": v for s, v in a.initial_state.items()})
            for p, default in a.parameters.items():
                value = comp.values.get(p, default)
                if not isinstance(value, sp.Expr):
                    parameters[f"{c}.{p}"] = float(value)
            outputs.extend(f"{c}.{o}" for o in a.output_names)
        self.states = tuple(states)
        self.parameters = parameters
        self.inputs = ()
        self.output_names = tuple(outputs)
        self.symbols = {"t": TIME, **{n: sp.Symbol(n) for n in (*states, *parameters)}}
        self.initial_state = initial
        self.initial_mode = tuple(c.subsystem.automaton.initial_mode for c in self._parts.values())
        self._static = {c: self._static_substitution(c) for c in self._parts}
        self._owners: list[tuple[str, sp.Basic]] = []  # (component, local condition)
        constraints = []
        for c, comp in self._parts.items():
            for condition in comp.subsystem.automaton.constraints:
                constraints.append(condition.xreplace(self._static[c]))
                self._owners.append((c, condition))
        self.constraints = tuple(constraints)
        self.check_parameter_values(self.parameters)
        self._modes: dict[tuple, Mode] = {}
        self._edges: dict[tuple, tuple[Edge, ...]] = {}

    def _static_substitution(self, c: str) -> dict[sp.Symbol, sp.Expr]:
        comp = self._parts[c]
        a = comp.subsystem.automaton
        replace: dict[sp.Symbol, sp.Expr] = {
            a.symbols[s]: self.symbols[f"{c}.{s}"] for s in a.states
        }
        for p in a.parameters:
            value = comp.values.get(p)
            flat = self.symbols.get(f"{c}.{p}")
            replace[a.symbols[p]] = flat if flat is not None else value
        return replace

    def check_parameter_values(self, values: Mapping[str, float]) -> None:
        """Check parameter values against the components' constraints.

        Raises
        ------
        ModelError
            Naming the component, its condition in its own names, and the values; ``path`` is
            ``(component, parameter)``.
        """
        for condition, (component, local) in zip(self.constraints, self._owners):
            numbers = {s: float(values[s.name]) for s in condition.free_symbols}
            if not bool(condition.xreplace(numbers)):
                names = sorted(s.name for s in local.free_symbols)
                given = ", ".join(
                    f"{n} = {float(self._static[component][sp.Symbol(n)].xreplace(numbers)):g}"
                    for n in names
                )
                raise ModelError(
                    f"component {component!r} ({self._parts[component].subsystem.type_name}) "
                    f"needs {condition_text(local)}; got {given}",
                    (component, names[0]) if names else (component,),
                )

    # -- the Automaton interface -------------------------------------------------------------
    def _check_key(self, key: Hashable) -> tuple:
        if not isinstance(key, tuple) or len(key) != len(self.components):
            raise ModelError(
                f"a mode of {self.name!r} is a tuple of {len(self.components)} component modes "
                f"({', '.join(self.components)}), got {key!r}"
            )
        for c, m in zip(self.components, key):
            if m not in self._parts[c].subsystem.automaton.modes:
                modes = ", ".join(self._parts[c].subsystem.automaton.modes)
                raise ModelError(f"component {c!r} has no mode {m!r}; its modes: {modes}")
        return key

    def mode(self, key: Hashable) -> Mode:
        key = self._check_key(key)
        if key not in self._modes:
            self._modes[key] = self._build_mode(key)
        return self._modes[key]

    def edges_from(self, key: Hashable) -> tuple[Edge, ...]:
        key = self._check_key(key)
        if key not in self._edges:
            self._edges[key] = self._build_edges(key)
        return self._edges[key]

    def mode_label(self, key: Hashable) -> dict[str, str]:
        return dict(zip(self.components, key))

    @property
    def built_modes(self) -> tuple[tuple, ...]:
        """The product modes built so far (those a run has reached)."""
        return tuple(self._modes)

    # -- building product modes --------------------------------------------------------------
    def _substitutions(self, key: tuple) -> dict[str, dict[sp.Symbol, sp.Expr]]:
        """For each component, the flat expression of each local symbol in mode ``key``.

        An input is replaced by the output that drives it, itself resolved through the inputs
        it depends on directly; :meth:`PortGraph.check` has ruled out loops, so this ends.
        """
        modes = dict(zip(self.components, key))
        resolved: dict[tuple[str, str], sp.Expr] = {}

        def input_value(c: str, name: str) -> sp.Expr:
            driver = self._drivers.get((c, name))
            if driver is None:
                return sp.Float(self._parts[c].subsystem.inputs[name].default)
            return output_value(*driver)

        def output_value(c: str, name: str) -> sp.Expr:
            if (c, name) not in resolved:
                a = self._parts[c].subsystem.automaton
                local = a.modes[modes[c]].outputs[name]
                replace = dict(self._static[c])
                for symbol in local.free_symbols:
                    if symbol.name in a.inputs:
                        replace[symbol] = input_value(c, symbol.name)
                resolved[(c, name)] = local.xreplace(replace)
            return resolved[(c, name)]

        result = {}
        for c in self.components:
            a = self._parts[c].subsystem.automaton
            replace = dict(self._static[c])
            replace.update({a.symbols[i]: input_value(c, i) for i in a.inputs})
            result[c] = replace
        return result

    def _build_mode(self, key: tuple) -> Mode:
        subs = self._substitutions(key)
        flow, outputs, invariants = {}, {}, []
        for c, m in zip(self.components, key):
            local = self._parts[c].subsystem.automaton.modes[m]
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
        for i, c in enumerate(self.components):
            a = self._parts[c].subsystem.automaton
            replace = subs[c]
            for edge in a.edges_from(key[i]):
                target = (*key[:i], edge.target, *key[i + 1 :])
                edges.append(
                    Edge(
                        source=key,
                        target=target,
                        guard=edge.guard.xreplace(replace),
                        direction=edge.direction,
                        reset={f"{c}.{s}": e.xreplace(replace) for s, e in edge.reset.items()},
                        priority=edge.priority,
                        name=f"{c}.{edge.label}",
                        condition=None
                        if edge.condition is None
                        else edge.condition.xreplace(replace),
                    )
                )
        return tuple(edges)

    # -- presentation ------------------------------------------------------------------------
    def __repr__(self) -> str:
        return (
            f"FlatAutomaton({self.name!r}: {len(self.components)} components, "
            f"{len(self.states)} states, {len(self._modes)} modes built)"
        )

    def describe(self) -> str:
        """The port graph, then every component's automaton in its local names."""
        lines = [self.graph.describe()]
        if self.graph.parameters:
            params = ", ".join(f"{k} = {v:g}" for k, v in self.graph.parameters.items())
            lines.append(f"model parameters: {params}")
        for c, comp in self._parts.items():
            title = f"component {c} ({comp.subsystem.type_name})"
            lines.append(comp.subsystem.automaton.describe("    ", title))
            for p, v in comp.values.items():
                lines.append(f"    {p} := {sp.sstr(v) if isinstance(v, sp.Expr) else f'{v:g}'}")
        return "\n".join(lines)

"""Port graphs: subsystems wired output-to-input, checked, and composed into one model.

A :class:`PortGraph` holds named components (:class:`~hybridrill.ports.Subsystem`) and the
connections between their ports, in one :mod:`networkx` multigraph, :attr:`PortGraph.graph`:
a node per component (attributes ``subsystem``, ``values``, ``type``, and ``initial`` and
``initial_mode`` where it starts from other values than its subsystem's), an edge per connection
(attributes ``source`` and ``target``, the ports, and ``kind``). It keeps nothing else.
:meth:`PortGraph.check` verifies that every input is driven exactly once (or has a default),
that connected ports carry the same kind, and that there is no algebraic loop (a cycle through
outputs that depend directly on inputs); :meth:`PortGraph.signals` is the port-level graph it
checks, whose topological order is the order in which a composed model evaluates its outputs.
:meth:`PortGraph.compose` then gives a :class:`~hybridrill.compose.Composition`.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterator, Mapping

import networkx as nx
import sympy as sp

from .automaton import check_parameters
from .errors import PortGraphError, did_you_mean
from .ports import Port, Subsystem
from .symbolic import canonical_symbols, check_expression, to_expr
from .symbolic.expressions import is_valid_identifier, parse_expression

__all__ = ["PortGraph"]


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

    Attributes
    ----------
    graph : networkx.MultiDiGraph
        The components and connections (see the module docstring): the one store of the data.
    parameters : dict of str to float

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

    # -- building ----------------------------------------------------------------------------
    def add(self, name: str, subsystem: Subsystem, **values: float | str | sp.Expr) -> PortGraph:
        """Add a component; ``values`` set its parameters (numbers, or expressions of the
        model-level parameters). Returns the graph."""
        if not is_valid_identifier(name):
            raise PortGraphError(f"invalid component name {name!r}; expected an identifier")
        if name in self.graph:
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
                    f"component {name!r} ({subsystem.type_name}) has no parameter {key!r}"
                    f"{did_you_mean(key, known)}; "
                    f"its parameters: {', '.join(known) or 'none'}",
                    (name, key),
                )
            checked[key] = self._value(name, key, value)
        self.graph.add_node(name, subsystem=subsystem, values=checked, type=subsystem.type_name)
        return self

    def set_initial(
        self, component: str, values: Mapping[str, float], mode: str | None = None
    ) -> PortGraph:
        """Start ``component`` from other values of its states than its subsystem's initial
        state (the states not named keep theirs), and in ``mode`` if given. Returns the graph.

        Raises
        ------
        PortGraphError
            If the component is unknown, a name is not one of its states (with the closest
            state), a value is not a finite number (located at ``(component, "initial",
            state)``), or ``mode`` is not one of its modes (at ``(component,
            "initial_mode")``).
        """
        if component not in self.graph:
            known = list(self.graph)
            raise PortGraphError(
                f"unknown component {component!r}{did_you_mean(component, known)}",
                (component, "initial"),
            )
        states = self.subsystem(component).automaton.states
        checked = dict(self.initial(component))
        for state, value in values.items():
            path = (component, "initial", state)
            if state not in states:
                raise PortGraphError(
                    f"component {component!r} ({self.subsystem(component).type_name}) has no "
                    f"state {state!r}{did_you_mean(state, states)}; its states: "
                    f"{', '.join(states) or 'none'}",
                    path,
                )
            number = value if isinstance(value, (int, float)) else math.nan
            if isinstance(value, bool) or not math.isfinite(number):
                raise PortGraphError(
                    f"the initial value of {component}.{state} must be a finite number, got "
                    f"{value!r}",
                    path,
                )
            checked[state] = float(number)
        modes = list(self.subsystem(component).automaton.modes)
        if mode is not None and mode not in modes:
            raise PortGraphError(
                f"component {component!r} has no mode {mode!r}{did_you_mean(mode, modes)}; its "
                f"modes: {', '.join(modes)}",
                (component, "initial_mode"),
            )
        self.graph.nodes[component]["initial"] = checked
        if mode is not None:
            self.graph.nodes[component]["initial_mode"] = mode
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
        driver = self.driver(c_in, p_in)
        if driver is not None:
            raise PortGraphError(
                f"input {target!r} is driven twice: by {'.'.join(driver)!r} and {source!r}"
            )
        self.graph.add_edge(c_out, c_in, source=p_out, target=p_in, kind=out.kind)
        return self

    def _port(self, component: str, port: str, direction: str) -> Port:
        if component not in self.graph:
            raise PortGraphError(
                f"unknown component {component!r}{did_you_mean(component, self.graph)}; "
                f"components: {', '.join(self.graph) or 'none'}"
            )
        subsystem = self.subsystem(component)
        ports = subsystem.outputs if direction == "output" else subsystem.inputs
        if port not in ports:
            other = subsystem.inputs if direction == "output" else subsystem.outputs
            hint = f" ({port!r} is an {'input' if direction == 'output' else 'output'})"
            if port not in other:
                hint = did_you_mean(port, ports)
            raise PortGraphError(
                f"{component!r} ({subsystem.type_name}) has no {direction} {port!r}"
                f"{hint}; its {direction}s: {', '.join(ports) or 'none'}"
            )
        return ports[port]

    # -- reading -----------------------------------------------------------------------------
    def subsystem(self, component: str) -> Subsystem:
        """The subsystem of ``component``."""
        return self.graph.nodes[component]["subsystem"]

    def values(self, component: str) -> Mapping[str, float | sp.Expr]:
        """The parameter values given to ``component`` (numbers or expressions)."""
        return self.graph.nodes[component]["values"]

    def defaults(self, component: str) -> dict[str, float]:
        """The parameters of ``component`` that no value is given to, with the defaults of its
        subsystem that they keep."""
        given = self.values(component)
        parameters = self.subsystem(component).automaton.parameters
        return {k: v for k, v in parameters.items() if k not in given}

    def initial(self, component: str) -> Mapping[str, float]:
        """The initial values given to states of ``component`` (:meth:`set_initial`)."""
        return self.graph.nodes[component].get("initial", {})

    def initial_mode(self, component: str) -> str:
        """The mode ``component`` starts in: as given to :meth:`set_initial`, else its
        subsystem's."""
        node = self.graph.nodes[component]
        return node.get("initial_mode", node["subsystem"].automaton.initial_mode)

    def driver(self, component: str, port: str) -> tuple[str, str] | None:
        """The output ``(component, port)`` that drives input ``port`` of ``component``, or
        ``None``."""
        if component not in self.graph:
            return None
        for source, _, data in self.graph.in_edges(component, data=True):
            if data["target"] == port:
                return source, data["source"]
        return None

    def wires(self) -> Iterator[tuple[str, str, str, str]]:
        """Every connection as ``(source component, output, target component, input)``, in
        the order made."""
        for c_out, c_in, data in self.graph.edges(data=True):
            yield c_out, data["source"], c_in, data["target"]

    # -- checking ----------------------------------------------------------------------------
    def signals(self) -> nx.DiGraph:
        """The port-level signal graph: a node ``(component, port)`` per output and input,
        an edge from each output to the inputs it drives and from each input to the outputs of
        its component that depend on it directly (in some mode)."""
        signals = nx.DiGraph()
        feedthrough = {}
        for c in self.graph:
            subsystem = self.subsystem(c)
            signals.add_nodes_from((c, p) for p in subsystem.outputs)
            signals.add_nodes_from((c, p) for p in subsystem.inputs)
            if subsystem not in feedthrough:
                feedthrough[subsystem] = subsystem.feedthrough()
            for output, depends in feedthrough[subsystem].items():
                signals.add_edges_from(((c, port), (c, output)) for port in depends)
        for c_out, p_out, c_in, p_in in self.wires():
            signals.add_edge((c_out, p_out), (c_in, p_in))
        return signals

    def check(self) -> nx.DiGraph:
        """Check that every input is driven (or has a default) and that there is no
        algebraic loop; returns the signal graph (:meth:`signals`).

        Raises
        ------
        PortGraphError
            Naming the undriven input(s) or the loop.
        """
        if not len(self.graph):
            raise PortGraphError("the port graph has no components")
        driven = {(c_in, p_in) for _, _, c_in, p_in in self.wires()}
        undriven = [
            f"{c}.{p} ({port.kind})"
            for c in self.graph
            for p, port in self.subsystem(c).inputs.items()
            if port.default is None and (c, p) not in driven
        ]
        if undriven:
            raise PortGraphError(
                f"input(s) not driven: {', '.join(undriven)}; connect an output of the same "
                "kind to each"
            )
        signals = self.signals()
        try:
            cycle = nx.find_cycle(signals)
        except nx.NetworkXNoCycle:
            return signals
        names = [".".join(cycle[0][0]), *(".".join(v) for _, v in cycle)]
        raise PortGraphError(
            f"algebraic loop: {' -> '.join(names)} (each output on it depends directly on the "
            "input before it)"
        )

    def compose(self):
        """Check the graph and compose it into one model (a
        :class:`~hybridrill.compose.Composition`)."""
        from .compose import Composition

        return Composition(self, self.check())

    # -- presentation ------------------------------------------------------------------------
    @property
    def components(self) -> Mapping[str, Subsystem]:
        """The components, by name."""
        return {name: self.subsystem(name) for name in self.graph}

    @property
    def connections(self) -> list[tuple[str, str]]:
        """``(source, target)`` port references, in the order they were made."""
        return [(f"{co}.{po}", f"{ci}.{pi}") for co, po, ci, pi in self.wires()]

    def __repr__(self) -> str:
        return (
            f"PortGraph({self.name!r}: {self.graph.number_of_nodes()} components, "
            f"{self.graph.number_of_edges()} connections)"
        )

    def describe(self, only: Collection[str] | None = None) -> str:
        """The port graph drawn as text: components with their ports, then the wiring
        (``only``: of those components)."""
        lines = [f"port graph {self.name}: {self.graph.number_of_nodes()} components"]
        names = [c for c in self.graph if only is None or c in only]
        width = max((len(c) for c in names), default=0)
        for name in names:
            sub = self.subsystem(name)
            modes = ", ".join(sub.automaton.modes)
            lines.append(f"  [{name:<{width}}] {sub.type_name}  (modes: {modes})")
            for port in sub.inputs.values():
                driver = self.driver(name, port.name)
                source = ".".join(driver) if driver else f"default {port.default:g}"
                lines.append(f"  {'':<{width}}   >- {port.name:<14} {port.kind:<8} <- {source}")
            targets: dict[str, list[str]] = {}
            for _, c_in, data in self.graph.out_edges(name, data=True):
                targets.setdefault(data["source"], []).append(f"{c_in}.{data['target']}")
            for port in sub.outputs.values():
                lines.append(
                    f"  {'':<{width}}   -> {port.name:<14} {port.kind:<8} -> "
                    f"{', '.join(targets.get(port.name, [])) or '(not connected)'}"
                )
        return "\n".join(lines)

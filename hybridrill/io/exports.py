"""Exports of a model: Graphviz DOT, SpaceEx XML and LaTeX.

Three text formats, one function each, and :func:`export`, which picks one for a
:class:`~hybridrill.model.Model` (the ``hybridrill export`` command):

* **DOT** (:func:`to_dot`, :func:`port_graph_dot`): the automaton with one node per mode and one
  arrow per edge, labelled with the edge's name, guard, direction, condition, priority and
  reset; and the port graph, one record node per component (inputs on the left, outputs on the
  right) and one arrow per connection. For a model of components :func:`export` writes one
  compact ``digraph``: the port graph (``cluster_ports``) and each component's own mode graph
  (``cluster_NAME``, for the components with more than one mode).
* **SpaceEx** (:func:`to_spaceex`, its configuration :func:`to_spaceex_config`; read back as
  a model by :mod:`hybridrill.io.spaceex_model`): the automaton in the SpaceEx model format
  (``sspaceex`` XML), a base component and a network component ``system`` that binds the
  parameters to their default values; a model imported from SpaceEx is written as the network
  it was read from (:func:`network_to_spaceex`). SpaceEx can express only polynomial
  arithmetic here; anything else is refused with a :class:`~hybridrill.errors.ModelError` that
  names the mode (or edge), the state and the function.
* **LaTeX** (:func:`to_latex`): a standalone document (``amsmath``) listing each mode's flows
  ``\\dot{x} = ...`` and invariant, and each edge's guard, direction, condition and reset.

A :class:`~hybridrill.HybridAutomaton` is exported whole. A
:class:`~hybridrill.compose.Composition` (the model of a port graph) has no product automaton;
for an export it builds the product modes reachable from the initial mode by following edges
(breadth-first, :func:`reachable`), and only those, never the whole product. A model with
synchronisation labels is refused (the exports write no synchronisation).

Names. DOT and SpaceEx need identifiers, and the names of a composition have dots
(``bit.omega``). :func:`safe_name` writes each ``.`` as ``__`` (``bit.omega`` ->
``bit__omega``) and :func:`original_name` reverses it; an edge label also writes ``->`` as
``___`` (:func:`safe_label`). A mode of a composition, a tuple of component modes, is
named by joining them with ``__`` (:func:`mode_name`). A name that would not come back
unchanged (one that contains ``__`` itself, or ends in ``_`` before a dot) is refused.

Examples
--------
>>> from hybridrill import Edge, HybridAutomaton, Mode
>>> ball = HybridAutomaton(["h", "v"], [Mode("fall", {"h": "v", "v": "-g"})],
...                        [Edge("fall", "fall", "h", "falling", reset={"v": "-e*v"})],
...                        parameters={"g": 9.81, "e": 0.8})
>>> print(to_spaceex_config(ball, t_end=3.0))
system = "system"
initially = "loc(automaton)==fall & h==0.0 & v==0.0"
time-horizon = 3.0
<BLANKLINE>
"""

from __future__ import annotations

import re
import textwrap
import xml.etree.ElementTree as ET
from collections import deque
from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import sympy as sp
from sympy.printing.precedence import precedence
from sympy.printing.str import StrPrinter

from ..automaton import Automaton, Edge, HybridAutomaton
from ..compose import Composition
from ..errors import ModelError
from ..symbolic import t as TIME
from ..symbolic.expressions import is_valid_identifier
from ..trace import mode_text
from .spaceex import BaseComponent, Document, NetworkComponent
from .spaceex_model import SpaceExImport

if TYPE_CHECKING:  # pragma: no cover
    from ..graph import PortGraph
    from ..model import Model
    from ..ports import Subsystem

__all__ = [
    "FORMATS",
    "MAX_MODES",
    "LABEL_WIDTH",
    "SPACEEX_NAMESPACE",
    "export",
    "reachable",
    "safe_name",
    "original_name",
    "safe_label",
    "original_label",
    "mode_name",
    "to_dot",
    "port_graph_dot",
    "to_spaceex",
    "to_spaceex_config",
    "network_to_spaceex",
    "spaceex_config",
    "to_latex",
]

FORMATS: tuple[str, ...] = ("dot", "spaceex", "latex")
"""The export formats, as ``hybridrill export --format`` names them."""

MAX_MODES = 10_000
"""Most product modes of a composition an export visits; beyond, it is refused."""

SPACEEX_NAMESPACE = "http://www-verimag.imag.fr/xml-namespaces/sspaceex"
"""The XML namespace of SpaceEx model files."""

DIRECTION_TEXT: Mapping[str, str] = {
    "rising": "from negative to positive",
    "falling": "from positive to negative",
    "either": "in either direction",
}
_SPACEEX_CROSSING = {"rising": ">=", "falling": "<=", "either": "=="}


# -- the model as a whole ----------------------------------------------------------------------
def export(model: Model, fmt: str) -> str:
    """The text of ``model`` in format ``fmt``, as ``hybridrill export`` writes it.

    Parameters
    ----------
    model : Model
        A model read from a file (:func:`~hybridrill.io.modelfile.load_model`).
    fmt : {"dot", "spaceex", "latex"}
        ``dot``: the automaton, or for a model of components the port graph and each
        switching component's own modes, as clusters of one digraph; ``spaceex``:
        :func:`to_spaceex`; ``latex``: :func:`to_latex`.

    Returns
    -------
    str

    Raises
    ------
    ModelError
        For an unknown format, or a model the format cannot express; the message names the
        model file.
    """
    if fmt not in FORMATS:
        raise ModelError(f"unknown export format {fmt!r}; expected one of: {', '.join(FORMATS)}")
    try:
        if fmt == "dot":
            if model.graph is None:
                return to_dot(model.automaton)
            return _combined_dot(model.name, model.graph)
        if fmt == "spaceex":
            if isinstance(model, SpaceExImport) and model.document is not None:
                return network_to_spaceex(model.document)
            return to_spaceex(model.automaton, t_start=model.t_start)
        return to_latex(model.automaton)
    except ModelError as exc:
        raise exc.located(file=model.source) from None


def reachable(automaton: Automaton) -> tuple[tuple[Hashable, ...], tuple[Edge, ...]]:
    """The modes and edges an export shows.

    Every mode and edge of a :class:`~hybridrill.HybridAutomaton`; for any other automaton (a
    composition of a port graph), the modes reachable from the initial mode by following edges,
    breadth-first, and the edges leaving them.

    Raises
    ------
    ModelError
        If more than :data:`MAX_MODES` modes are reachable, or an edge has a synchronisation
        label (the exports write no synchronisation).
    """
    if isinstance(automaton, HybridAutomaton):
        _unsynchronised(automaton.edges)
        return tuple(automaton.modes), automaton.edges
    if isinstance(automaton, Composition):
        _unsynchronised([e for p in automaton.parts for e in p.automaton.edges])
    modes: list[Hashable] = [automaton.initial_mode]
    seen = {automaton.initial_mode}
    edges: list[Edge] = []
    queue = deque(modes)
    while queue:
        for edge in automaton.edges_from(queue.popleft()):
            edges.append(edge)
            if edge.target not in seen:
                if len(modes) >= MAX_MODES:
                    raise ModelError(
                        f"more than {MAX_MODES} modes of {automaton.name!r} are reachable; "
                        "too many to export"
                    )
                seen.add(edge.target)
                modes.append(edge.target)
                queue.append(edge.target)
    return tuple(modes), tuple(edges)


def _unsynchronised(edges) -> None:
    for edge in edges:
        if edge.sync is not None:
            raise ModelError(
                f"edge {edge.label!r} has the synchronisation label {edge.sync!r}; the exports "
                "(DOT, SpaceEx, LaTeX) do not write synchronised edges"
            )


# -- names -------------------------------------------------------------------------------------
def safe_name(name: str) -> str:
    """The identifier of a state or parameter name: each ``.`` written as ``__``.

    >>> safe_name("bit.omega"), original_name("bit__omega")
    ('bit__omega', 'bit.omega')
    """
    return name.replace(".", "__")


def original_name(safe: str) -> str:
    """The name :func:`safe_name` made ``safe`` from: each ``__`` read as ``.``."""
    return safe.replace("__", ".")


def safe_label(label: str) -> str:
    """The identifier of an edge label: ``->`` written as ``___``, then ``.`` as ``__``.

    >>> safe_label("bit.stick->transition")
    'bit__stick___transition'
    """
    return safe_name(label.replace("->", "___"))


def original_label(safe: str) -> str:
    """The label :func:`safe_label` made ``safe`` from."""
    return original_name(safe.replace("___", "->"))


def mode_name(automaton: Automaton, key: Hashable) -> str:
    """The name of mode ``key`` in DOT and SpaceEx: the mode's own name, or, for a mode of a
    composition (a tuple of component modes), the component modes joined by ``__``
    (``("run", "linear", "stick")`` -> ``run__linear__stick``)."""
    return "__".join(automaton.mode_label(key).values())


def _mode_names(automaton: Automaton, modes: Sequence[Hashable], spaceex: bool) -> dict:
    """``{key: name}`` for ``modes``, checked to be distinct and to split back into the key;
    for SpaceEx also identifiers."""
    names = {}
    for key in modes:
        name, parts = mode_name(automaton, key), list(automaton.mode_label(key).values())
        if len(parts) > 1 and name.split("__") != parts:
            raise ModelError(
                f"mode {_mode_title(automaton, key)!r} cannot be named reversibly: a component "
                f"mode name contains '__' or ends in '_' (the name would be {name!r})"
            )
        if spaceex and not is_valid_identifier(name):
            raise ModelError(f"mode name {name!r} is not an identifier, as SpaceEx needs")
        names[key] = name
    return names


def _safe_names(automaton: Automaton, names: Iterable[str], kind: str) -> dict[str, str]:
    """``{name: safe name}``, checked to be reversible identifiers."""
    safe = {}
    for name in names:
        mapped = safe_name(name)
        if original_name(mapped) != name or not is_valid_identifier(mapped):
            raise ModelError(
                f"{kind} {name!r} of {automaton.name!r} cannot be written as an identifier "
                f"reversibly ({mapped!r}): a name may not contain '__' or end in '_' before '.'"
            )
        safe[name] = mapped
    return safe


def _mode_title(automaton: Automaton, key: Hashable) -> str:
    """A mode as people read it: ``stick``, or ``pid=high;bit=stick`` (see
    :func:`hybridrill.trace.mode_text`)."""
    return mode_text(automaton.mode_label(key))


# -- DOT ---------------------------------------------------------------------------------------
def _quote(text: str) -> str:
    """A DOT double-quoted string; line breaks become ``\\n``."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


LABEL_WIDTH = 48
"""The widest line of an arrow's label in DOT, in characters: a longer guard, condition or
reset is wrapped at its spaces (between the terms of a sum), so that no label stretches a
drawing."""


def _wrapped(text: str) -> list[str]:
    """``text`` in lines of at most :data:`LABEL_WIDTH` characters, broken at spaces (a term
    longer than that stays whole); continuation lines are indented."""
    return textwrap.wrap(
        text, LABEL_WIDTH, subsequent_indent="  ", break_long_words=False, break_on_hyphens=False
    ) or [text]


def _edge_text(edge: Edge) -> str:
    """An edge's DOT label: name, crossing, condition, priority, reset, one per line, each
    wrapped at :data:`LABEL_WIDTH` characters."""
    lines = [edge.label, *_wrapped(f"{sp.sstr(edge.guard)} crosses 0 ({edge.direction})")]
    if edge.condition is not None:
        lines.extend(_wrapped(f"if {sp.sstr(edge.condition)}"))
    if edge.priority:
        lines.append(f"priority {edge.priority}")
    for state, value in edge.reset.items():
        lines.extend(_wrapped(f"{state} := {sp.sstr(value)}"))
    return "\n".join(lines)


def _automaton_statements(automaton: Automaton, prefix: str = "") -> list[str]:
    """The DOT statements of the mode graph, node ids prefixed by ``prefix``."""
    modes, edges = reachable(automaton)
    ids = {key: _quote(prefix + name) for key, name in _mode_names(automaton, modes, False).items()}
    start = _quote(f"{prefix}initial mode")
    lines = [f'  {start} [shape=point, label=""];']
    for key in modes:
        title = _mode_title(automaton, key).replace(";", "\n")
        lines.append(f"  {ids[key]} [label={_quote(title)}];")
    lines.append(f"  {start} -> {ids[automaton.initial_mode]};")
    for edge in edges:
        lines.append(
            f"  {ids[edge.source]} -> {ids[edge.target]} [label={_quote(_edge_text(edge))}];"
        )
    return lines


def to_dot(automaton: Automaton) -> str:
    """The automaton as a Graphviz digraph: a node per mode, an arrow per edge.

    Node ids are :func:`mode_name`; node labels are the mode (for a composition one
    ``component=mode`` line per component with more than one mode); an arrow's label gives the
    edge's name, ``guard crosses 0 (direction)``, ``if condition``, the priority if not 0, and
    one ``state := value`` line per reset. A point node ``"initial mode"`` points at the initial
    mode. A composition shows the modes reachable from its initial mode
    (:func:`reachable`).

    Returns
    -------
    str
        DOT text (``dot -Tsvg``).
    """
    head = [
        f"digraph {_quote(automaton.name)} {{",
        "  rankdir=LR;",
        "  node [shape=box, style=rounded];",
    ]
    return "\n".join([*head, *_automaton_statements(automaton), "}"]) + "\n"


def _record(name: str, subsystem: Subsystem, driven: set[str]) -> str:
    """The record label of a component: inputs | name (type) | outputs; an input not in
    ``driven`` shows its default."""
    inputs = []
    for port in subsystem.inputs.values():
        text = port.name
        if port.name not in driven and port.default is not None:
            text += f" = {port.default:g}"
        inputs.append(f"<in_{port.name}> {text}")
    outputs = [f"<out_{port.name}> {port.name}" for port in subsystem.outputs.values()]
    fields = [f"{{{'|'.join(inputs)}}}"] if inputs else []
    fields.append(f"{name}\\n({subsystem.type_name})")
    if outputs:
        fields.append(f"{{{'|'.join(outputs)}}}")
    label = " | ".join(fields).replace('"', '\\"')
    return f'"{label}"'


def _graph_statements(graph: PortGraph, prefix: str = "") -> list[str]:
    """The DOT statements of the port graph, node ids prefixed by ``prefix``."""
    lines = []
    for name, subsystem in graph.components.items():
        driven = {
            target.split(".")[1] for _, target in graph.connections if target.startswith(f"{name}.")
        }
        lines.append(f"  {_quote(prefix + name)} [label={_record(name, subsystem, driven)}];")
    for source, target in graph.connections:
        (c_out, p_out), (c_in, p_in) = source.split("."), target.split(".")
        kind = graph.components[c_out].outputs[p_out].kind
        lines.append(
            f"  {_quote(prefix + c_out)}:{_quote('out_' + p_out)} -> "
            f"{_quote(prefix + c_in)}:{_quote('in_' + p_in)} [label={_quote(kind)}];"
        )
    return lines


def port_graph_dot(graph: PortGraph) -> str:
    """The port graph as a Graphviz digraph.

    One record node per component (id: the component's name), its inputs on the left (ports
    ``in_NAME``; an undriven input shows its default), its name and type in the middle, its
    outputs on the right (ports ``out_NAME``); one arrow per connection, from the output port
    to the input port, labelled with the kind of signal.

    Returns
    -------
    str
        DOT text.
    """
    head = [f"digraph {_quote(graph.name)} {{", "  rankdir=LR;", "  node [shape=record];"]
    return "\n".join([*head, *_graph_statements(graph), "}"]) + "\n"


def _combined_dot(name: str, graph: PortGraph) -> str:
    """A model of components in one digraph: the port graph (cluster ``cluster_ports``, node
    ids prefixed ``component.``) and, for every component with more than one mode, its own
    mode graph in its local names (cluster ``cluster_NAME``, node ids prefixed ``NAME.``); top
    to bottom, each cluster compact. The product of the modes is not drawn (its arrows repeat
    each component's edge once per mode of the others): :func:`to_dot` of the composition
    draws it."""
    lines = [
        f"digraph {_quote(name)} {{",
        "  rankdir=TB;",
        "  newrank=true;",
        "  node [fontsize=10];",
        "  edge [fontsize=9];",
        '  subgraph "cluster_ports" {',
        f"    label={_quote('port graph')};",
        "    node [shape=record];",
        *("  " + line for line in _graph_statements(graph, "component.")),
        "  }",
    ]
    for component, subsystem in graph.components.items():
        automaton = subsystem.automaton
        if len(automaton.modes) < 2:
            continue
        title = f"{component} ({subsystem.type_name}): its modes"
        lines += [
            f"  subgraph {_quote('cluster_' + component)} {{",
            f"    label={_quote(title)};",
            "    node [shape=box, style=rounded];",
            *("  " + line for line in _automaton_statements(automaton, f"{component}.")),
            "  }",
        ]
    return "\n".join([*lines, "}"]) + "\n"


# -- SpaceEx: writing --------------------------------------------------------------------------
_POLYNOMIAL = (sp.Add, sp.Mul, sp.Symbol, sp.Number, sp.NumberSymbol)


class _SpaceExPrinter(StrPrinter):
    """sympy's string printer with SpaceEx names, powers written ``^`` and floats written
    exactly (``repr``); number symbols (``pi``) are replaced by floats before printing."""

    def __init__(self, names: Mapping[str, str]):
        super().__init__()
        self._names = names

    def _print_Symbol(self, expr: sp.Symbol) -> str:
        return self._names[expr.name]

    def _print_Float(self, expr: sp.Float) -> str:
        return repr(float(expr))

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        exponent = int(expr.exp)
        if exponent < 0:
            return f"1/({self._print(sp.Pow(expr.base, -exponent, evaluate=False))})"
        base = self.parenthesize(expr.base, precedence(expr), strict=False)
        return f"{base}^{exponent}"


def _offence(expr: sp.Basic) -> str | None:
    """What in ``expr`` SpaceEx cannot express, or ``None``."""
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.Pow):
            if not (node.exp.is_Number and float(node.exp).is_integer()):
                return f"the power {sp.sstr(node)} (its exponent is not an integer)"
        elif not isinstance(node, _POLYNOMIAL):
            function = getattr(node, "func", type(node))
            return f"the function {function.__name__} (in {sp.sstr(node)})"
    return None


class _SpaceExWriter:
    """Expressions and conditions as SpaceEx text, refused where SpaceEx cannot express them."""

    ALLOWED = "numbers, names, + - * / and integer powers"
    RELATIONS = {
        sp.StrictLessThan: "<",
        sp.LessThan: "<=",
        sp.StrictGreaterThan: ">",
        sp.GreaterThan: ">=",
        sp.Equality: "==",
    }

    def __init__(self, names: Mapping[str, str]):
        self.printer = _SpaceExPrinter(names)

    def expression(self, expr: sp.Expr, where: str) -> str:
        offence = _offence(expr)
        if offence is not None:
            raise ModelError(
                f"cannot export to SpaceEx: {where} uses {offence}, which SpaceEx cannot express "
                f"(the export allows {self.ALLOWED})"
            )
        constants = {c: sp.Float(float(c)) for c in expr.atoms(sp.NumberSymbol)}  # pi
        return self.printer.doprint(expr.xreplace(constants) if constants else expr)

    def conjuncts(self, condition: sp.Basic, where: str) -> list[str]:
        if condition is sp.true:
            return []
        if condition is sp.false:
            return ["false"]
        parts = condition.args if isinstance(condition, sp.And) else (condition,)
        atoms = []
        for part in parts:
            op = self.RELATIONS.get(type(part))
            if op is None:
                name = type(part).__name__
                raise ModelError(
                    f"cannot export to SpaceEx: {where} is not a conjunction of comparisons "
                    f"(it has {name} in {sp.sstr(part)}), which SpaceEx cannot express"
                )
            left, right = (self.expression(side, where) for side in part.args)
            atoms.append(f"{left} {op} {right}")
        return atoms


def _uses_time(automaton: Automaton, modes: Sequence[Hashable], edges: Sequence[Edge]) -> bool:
    exprs: list[sp.Basic] = []
    for key in modes:
        mode = automaton.mode(key)
        exprs.extend(mode.flow.values())
        if mode.invariant is not None:
            exprs.append(mode.invariant)
    for edge in edges:
        exprs.extend([edge.guard, *edge.reset.values()])
        if edge.condition is not None:
            exprs.append(edge.condition)
    return any(TIME in e.free_symbols for e in exprs)


def _component_id(name: str) -> str:
    ident = re.sub(r"\W", "_", name)
    if not re.match(r"[A-Za-z]", ident):
        ident = f"model_{ident}"
    return "system_automaton" if ident == "system" else ident


def _param(parent: ET.Element, name: str, kind: str) -> None:
    """A ``<param>``: ``kind`` is ``variable``, ``constant`` or ``label``."""
    if kind == "label":
        ET.SubElement(parent, "param", name=name, type="label", local="false")
        return
    dynamics = "const" if kind == "constant" else "any"
    attributes = {"name": name, "type": "real", "local": "false", "d1": "1", "d2": "1"}
    ET.SubElement(parent, "param", attributes, dynamics=dynamics)


def _spaceex_labels(edges: Sequence[Edge], taken: set[str]) -> dict[str, str]:
    """``{edge label: SpaceEx label}``, checked to be reversible identifiers."""
    labels = {}
    for edge in edges:
        label = safe_label(edge.label)
        if original_label(label) != edge.label or not is_valid_identifier(label):
            raise ModelError(
                f"edge label {edge.label!r} cannot be written as a SpaceEx label reversibly "
                f"({label!r}); name the edge with an identifier"
            )
        if label in taken:
            raise ModelError(
                f"edge label {edge.label!r} ({label!r}) clashes with a state or parameter name"
            )
        labels[edge.label] = label
    return labels


class _SpaceExDocument:
    """The names, ids and writer of one automaton's SpaceEx file, and its parts."""

    def __init__(self, automaton: Automaton):
        if automaton.inputs:
            raise ModelError(
                f"cannot export {automaton.name!r} to SpaceEx: it has inputs "
                f"({', '.join(automaton.inputs)}); connect them first"
            )
        self.automaton = automaton
        self.modes, self.edges = reachable(automaton)
        self.names = _mode_names(automaton, self.modes, spaceex=True)
        self.ids = {key: str(i) for i, key in enumerate(self.modes, start=1)}
        self.safe = {
            **_safe_names(automaton, automaton.states, "state"),
            **_safe_names(automaton, automaton.parameters, "parameter"),
            "t": "t",
        }
        self.labels = _spaceex_labels(self.edges, set(self.safe.values()))
        self.writer = _SpaceExWriter(self.safe)
        self.time = _uses_time(automaton, self.modes, self.edges)
        self.base = _component_id(automaton.name)
        self.variables = [self.safe[s] for s in automaton.states] + (["t"] if self.time else [])
        self.constants = {self.safe[p]: v for p, v in automaton.parameters.items()}
        self.label_names = list(dict.fromkeys(self.labels.values()))

    def initially(self, t_start: float) -> str:
        """The ``initially`` setting of a SpaceEx configuration: the initial mode and state."""
        a, safe = self.automaton, self.safe
        terms = [f"loc({self.base})=={self.names[a.initial_mode]}"]
        terms += [f"{safe[s]}=={value!r}" for s, value in a.initial_state.items()]
        if self.time:
            terms.append(f"t=={float(t_start)!r}")
        return " & ".join(terms)

    def comment(self, t_start: float) -> ET.Element[Any]:
        """A comment with the ``initially`` setting of a SpaceEx configuration."""
        text = (
            f" exported by hybridrill from {self.automaton.name!r}; a '.' in a name is written "
            f"'__'. SpaceEx configuration: system = \"system\"; initially = "
            f'"{self.initially(t_start)}" '
        )
        return ET.Comment(text.replace("--", "- -"))

    def component(self, root: ET.Element) -> None:
        """The base component: parameters, locations, transitions."""
        component = ET.SubElement(root, "component", id=self.base)
        for name in self.variables:
            _param(component, name, "variable")
        for name in self.constants:
            _param(component, name, "constant")
        for name in self.label_names:
            _param(component, name, "label")
        for key in self.modes:
            self.location(component, key)
        for edge in self.edges:
            self.transition(component, edge)

    def network(self, root: ET.Element) -> None:
        """The network ``system``: the base component bound, parameters at their defaults."""
        network = ET.SubElement(root, "component", id="system")
        for name in self.variables:
            _param(network, name, "variable")
        for name in self.label_names:
            _param(network, name, "label")
        bind = ET.SubElement(network, "bind", {"component": self.base, "as": self.base})
        for name in [*self.variables, *self.label_names]:
            ET.SubElement(bind, "map", key=name).text = name
        for name, value in self.constants.items():
            ET.SubElement(bind, "map", key=name).text = repr(float(value))

    def location(self, parent: ET.Element, key: Hashable) -> None:
        """The ``<location>`` of mode ``key``: invariant and flow."""
        mode, write = self.automaton.mode(key), self.writer
        title = f"mode {_mode_title(self.automaton, key)!r}"
        flows = [
            f"{self.safe[s]}' == " + write.expression(e, f"the flow of state {s!r} in {title}")
            for s, e in mode.flow.items()
        ]
        if self.time:
            flows.append("t' == 1")
        invariant = []
        if mode.invariant is not None:
            invariant = write.conjuncts(mode.invariant, f"the invariant of {title}")
        location = ET.SubElement(parent, "location", id=self.ids[key], name=self.names[key])
        if invariant:
            ET.SubElement(location, "invariant").text = " & ".join(invariant)
        if flows:
            ET.SubElement(location, "flow").text = " & ".join(flows)

    def transition(self, parent: ET.Element, edge: Edge) -> None:
        """The ``<transition>`` of ``edge``: label, guard, assignment."""
        where, write = f"edge {edge.label!r}", self.writer
        crossing = _SPACEEX_CROSSING[edge.direction]
        guard = [f"{write.expression(edge.guard, f'the guard of {where}')} {crossing} 0"]
        if edge.condition is not None:
            guard.extend(write.conjuncts(edge.condition, f"the condition of {where}"))
        ends = {"source": self.ids[edge.source], "target": self.ids[edge.target]}
        transition = ET.SubElement(parent, "transition", ends)
        ET.SubElement(transition, "label").text = self.labels[edge.label]
        ET.SubElement(transition, "guard").text = " & ".join(guard)
        if edge.reset:
            assignment = [
                f"{self.safe[s]}' == " + write.expression(e, f"the reset of {s!r} by {where}")
                for s, e in edge.reset.items()
            ]
            ET.SubElement(transition, "assignment").text = " & ".join(assignment)


def to_spaceex(automaton: Automaton, *, t_start: float = 0.0) -> str:
    """The automaton in the SpaceEx model format (``sspaceex`` XML, version 0.2).

    The file holds a base component (named after the automaton) and a network component
    ``system`` that binds it (``as`` the same name), with

    * one ``<param>`` per state (``type="real"``, ``dynamics="any"``), per parameter
      (``dynamics="const"``; the network maps each to its default value) and per edge label
      (``type="label"``); if an expression uses the time ``t``, a variable ``t`` with
      ``t' == 1`` in every location;
    * one ``<location>`` per mode (``id`` 1, 2, ..., ``name`` :func:`mode_name`) with its
      ``<invariant>`` and ``<flow>`` (``x' == expr & ...``);
    * one ``<transition>`` per edge with its ``<label>`` (:func:`safe_label`), its ``<guard>``
      and, if it resets states, its ``<assignment>`` (``x' == expr & ...``; states not named
      keep their values).

    A hybridrill guard is a crossing of ``g = 0``; SpaceEx's is a condition, written
    ``g >= 0`` (rising), ``g <= 0`` (falling) or ``g == 0`` (either), then ``&`` the edge's
    condition, if any. Names are :func:`safe_name`. A comment at the top gives the
    ``initially`` setting of a SpaceEx configuration file for the initial mode and state.

    Parameters
    ----------
    automaton : Automaton
        A closed automaton. A composition exports the modes reachable from its initial mode.
    t_start : float, optional
        The initial time, for the ``initially`` comment when the model uses ``t``.

    Returns
    -------
    str
        The XML text.

    Raises
    ------
    ModelError
        If an expression uses anything but numbers, names, ``+ - * /`` and integer powers
        (``sign``, ``Abs``, ``exp``, ``sin``, ``sqrt``, ``Piecewise``, ...), naming the mode or
        edge, the state and the function; if a condition is not a conjunction of comparisons;
        if a name cannot be written as an identifier reversibly; if the automaton has inputs.
    """
    document = _SpaceExDocument(automaton)
    root = ET.Element("sspaceex", xmlns=SPACEEX_NAMESPACE, version="0.2", math="SpaceEx")
    root.append(document.comment(t_start))
    document.component(root)
    document.network(root)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def to_spaceex_config(
    automaton: Automaton, *, t_start: float = 0.0, t_end: float | None = None
) -> str:
    """The SpaceEx configuration (``.cfg``) that goes with :func:`to_spaceex`'s file: the
    system ``system``, ``initially`` the initial mode and state, and, given ``t_end``, the
    time horizon ``t_end - t_start``.

    Returns
    -------
    str
    """
    document = _SpaceExDocument(automaton)
    lines = ['system = "system"', f'initially = "{document.initially(t_start)}"']
    if t_end is not None:
        lines.append(f"time-horizon = {float(t_end) - float(t_start)!r}")
    return "\n".join(lines) + "\n"


def network_to_spaceex(document: Document) -> str:
    """A SpaceEx document as it was read (:func:`~hybridrill.io.spaceex.read_document`): its
    base and network components, binds and maps, written again, so that a model imported
    from SpaceEx is exported as the network it was, not as the product of its locations.

    Returns
    -------
    str
        The XML text.

    Raises
    ------
    ModelError
        If an expression uses what :func:`to_spaceex` refuses (a function other than
        ``+ - * /`` and integer powers), naming the component and the element.
    """
    root = ET.Element("sspaceex", xmlns=SPACEEX_NAMESPACE, version="0.2", math="SpaceEx")
    root.append(ET.Comment(" exported by hybridrill: the SpaceEx network as it was read "))
    for component in document.components.values():
        element = ET.SubElement(root, "component", id=component.id)
        for param in component.params.values():
            attributes = {"name": param.name, "type": param.kind, "local": str(param.local).lower()}
            if param.kind == "real":
                attributes.update(d1="1", d2="1", dynamics="const" if param.const else "any")
            ET.SubElement(element, "param", attributes)
        if isinstance(component, NetworkComponent):
            for bind in component.binds:
                ends = {"component": bind.component, "as": bind.name}
                item = ET.SubElement(element, "bind", ends)
                for key, text in bind.maps.items():
                    ET.SubElement(item, "map", key=key).text = text
        else:
            _base_component(element, component)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def _base_component(element: ET.Element, component: BaseComponent) -> None:
    """The locations and transitions of a base component read from SpaceEx."""
    write = _SpaceExWriter({name: name for name in component.params})
    ids = {name: str(i) for i, name in enumerate(component.locations, start=1)}

    def conjunction(relations: Sequence[sp.Basic], where: str) -> str:
        return " & ".join(atom for r in relations for atom in write.conjuncts(r, where))

    for location in component.locations.values():
        where = f"location {location.name!r} of component {component.id!r}"
        item = ET.SubElement(element, "location", id=ids[location.name], name=location.name)
        if location.invariant:
            ET.SubElement(item, "invariant").text = conjunction(
                location.invariant, f"the invariant of {where}"
            )
        flows = [
            f"{v}' == {write.expression(e, f'the flow of {v!r} in {where}')}"
            for v, e in location.flow.items()
        ]
        if location.urgent or flows:
            ET.SubElement(item, "flow").text = "false" if location.urgent else " & ".join(flows)
    for transition in component.transitions:
        where = f"transition {transition.source}->{transition.target} of {component.id!r}"
        ends = {"source": ids[transition.source], "target": ids[transition.target]}
        item = ET.SubElement(element, "transition", ends)
        if transition.label is not None:
            ET.SubElement(item, "label").text = transition.label
        if transition.guard:
            guard = conjunction(transition.guard, f"the guard of {where}")
            ET.SubElement(item, "guard").text = guard
        if transition.reset:
            ET.SubElement(item, "assignment").text = " & ".join(
                f"{v}' == {write.expression(e, f'the reset of {v!r} by {where}')}"
                for v, e in transition.reset.items()
            )


def spaceex_config(model: Model) -> str:
    """The SpaceEx configuration (``.cfg``) of :func:`export`'s SpaceEx text for ``model``:
    for a model imported from SpaceEx, the system, initial set and horizon it was read with;
    else :func:`to_spaceex_config` of its automaton, start and end times."""
    if isinstance(model, SpaceExImport):
        lines = [f'system = "{model.system}"', f'initially = "{model.initially}"']
        if model.t_end is not None:
            lines.append(f"time-horizon = {model.t_end!r}")
        return "\n".join(lines) + "\n"
    return to_spaceex_config(model.automaton, t_start=model.t_start, t_end=model.t_end)


# -- LaTeX -------------------------------------------------------------------------------------
_TEX_SPECIALS = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
}


def _tex_text(text: str) -> str:
    """Plain text with LaTeX's special characters escaped."""
    return "".join(_TEX_SPECIALS.get(c, c) for c in str(text))


def _latex_name(name: str) -> str:
    """The LaTeX of a symbol name: sympy's, with the component of a composed name as a
    superscript (``bit.omega`` -> ``\\omega^{\\mathrm{bit}}``)."""
    component, dot, local = name.rpartition(".")
    if not dot:
        return sp.latex(sp.Symbol(name))
    base = sp.latex(sp.Symbol(local))
    if "^" in base:
        base = f"{{{base}}}"
    return f"{base}^{{\\mathrm{{{_tex_text(component)}}}}}"


class _Latex:
    """sympy's LaTeX printer with the names of one automaton."""

    def __init__(self, automaton: Automaton):
        names = [*automaton.states, *automaton.parameters, *automaton.inputs]
        self.names = {sp.Symbol(n): _latex_name(n) for n in names if "." in n}

    def __call__(self, expr: sp.Basic) -> str:
        return sp.latex(expr, symbol_names=self.names)

    def name(self, name: str) -> str:
        return _latex_name(name)


def _latex_mode(automaton: Automaton, key: Hashable, tex: _Latex) -> list[str]:
    mode = automaton.mode(key)
    lines = [rf"\subsection*{{Mode \texttt{{{_tex_text(_mode_title(automaton, key))}}}}}"]
    rows = [rf"  \dot{{{tex.name(s)}}} &= {tex(e)}" for s, e in mode.flow.items()]
    if mode.invariant is not None:
        rows.append(rf"  &\text{{invariant: }} {tex(mode.invariant)}")
    if not rows:
        return [*lines, "No states and no invariant.", ""]
    return [*lines, r"\begin{align*}", " \\\\\n".join(rows), r"\end{align*}", ""]


def _latex_edge(automaton: Automaton, edge: Edge, tex: _Latex) -> list[str]:
    source = _tex_text(_mode_title(automaton, edge.source))
    target = _tex_text(_mode_title(automaton, edge.target))
    title = rf"\texttt{{{_tex_text(edge.label)}}}: \texttt{{{source}}} $\to$ \texttt{{{target}}}"
    if edge.priority:
        title += f", priority {edge.priority}"
    rows = [
        rf"  &\text{{guard: }} {tex(edge.guard)} = 0"
        rf"\text{{, crossed {edge.direction} ({DIRECTION_TEXT[edge.direction]})}}"
    ]
    if edge.condition is not None:
        rows.append(rf"  &\text{{condition: }} {tex(edge.condition)}")
    rows.extend(rf"  &\text{{reset: }} {tex.name(s)} := {tex(e)}" for s, e in edge.reset.items())
    return [
        rf"\subsubsection*{{{title}}}",
        r"\begin{align*}",
        " \\\\\n".join(rows),
        r"\end{align*}",
        "",
    ]


def _latex_number(value: float) -> str:
    r"""A number in LaTeX, ``1e-06`` as ``1 \cdot 10^{-6}``."""
    mantissa, e, exponent = f"{value:g}".partition("e")
    return rf"{mantissa} \cdot 10^{{{int(exponent)}}}" if e else mantissa


def _latex_header(automaton: Automaton, tex: _Latex) -> list[str]:
    title = _tex_text(automaton.name)
    states = ", ".join(f"${tex.name(s)}$" for s in automaton.states) or "none"
    params = ", ".join(
        f"${tex.name(p)} = {_latex_number(v)}$" for p, v in automaton.parameters.items()
    )
    initial = ", ".join(
        f"${tex.name(s)} = {_latex_number(v)}$" for s, v in automaton.initial_state.items()
    )
    lines = [
        "% exported by hybridrill; needs amsmath",
        r"\documentclass{article}",
        r"\usepackage{amsmath}",
        r"\allowdisplaybreaks",
        r"\begin{document}",
        rf"\section*{{Hybrid automaton \texttt{{{title}}}}}",
        "",
        f"States: {states}.",
        "",
    ]
    if params:
        lines += [f"Parameters: {params}.", ""]
    mode = _tex_text(_mode_title(automaton, automaton.initial_mode))
    lines += [
        rf"Initial mode \texttt{{{mode}}}" + (f"; initial state {initial}." if initial else "."),
        "",
    ]
    return lines


def to_latex(automaton: Automaton) -> str:
    """The automaton as a LaTeX document (``article`` with ``amsmath``).

    A header with the states, parameters and initial condition; a section per mode, with an
    ``align*`` of its flows (``\\dot{x} &= ...``, by :func:`sympy.latex`) and its invariant;
    a section per edge, with an ``align*`` of its guard (``g = 0``, crossed in its direction),
    condition and reset (``x := ...``). A composed name ``bit.omega`` is written
    ``\\omega^{\\mathrm{bit}}``; a composition shows the modes reachable from its initial
    mode (:func:`reachable`).

    Returns
    -------
    str
        LaTeX source (``pdflatex``).
    """
    tex = _Latex(automaton)
    modes, edges = reachable(automaton)
    lines = _latex_header(automaton, tex)
    for key in modes:
        lines += _latex_mode(automaton, key, tex)
    lines += [r"\subsection*{Edges}", ""] if edges else []
    for edge in edges:
        lines += _latex_edge(automaton, edge, tex)
    return "\n".join([*lines, r"\end{document}"]) + "\n"

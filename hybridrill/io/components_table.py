"""Reading the component form of a model file into a :class:`~hybridrill.graph.PortGraph`.

::

    [components.bit]
    type = "bit"              # a type of hybridrill.components.TYPES, or "automaton"
    law = "stribeck"          # options of the type
    Jb = 0.0318               # parameters: numbers, or expressions of [parameters]
    Rb = "10*scale"
    initial = { omega = 16.0 }  # optional: values of its states (the others keep theirs)
    initial_mode = "slip"       # optional: the mode it starts in

    [[connections]]
    from = "pipe.torque"
    to = "bit.string"

A custom automaton is a component of ``type = "automaton"`` with the keys of the raw form plus
``parameters`` (numbers, or expressions of the model's parameters), ``inputs``
(``name = "kind"`` or ``name = { kind = "...", default = 0.0 }``) and ``outputs``
(``name = { kind = "...", value = "expression" }``; ``value`` may be left to the modes).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping

import sympy as sp

from ..components import TYPES
from ..errors import ModelError, ModelFileError, did_you_mean
from ..graph import PortGraph
from ..ports import Port, Subsystem
from ..symbolic.expressions import parse_expression
from .automaton_table import read_automaton, required_table
from .schema import Table

__all__ = ["read_graph"]


def read_graph(
    top: Table,
    parameters: Mapping[str, float],
    name: str,
    extend: Callable[[PortGraph], None] | None = None,
) -> PortGraph:
    """Read ``[components.*]`` and ``[[connections]]`` of the file ``top``; ``extend`` adds
    what else the file builds (a ``[string]``) before the graph is checked."""
    try:
        graph = PortGraph(parameters, name=name)
    except ModelError as exc:
        raise ModelFileError(exc.message, exc.path, top.file) from None
    components = required_table(top, "components")
    if not components.data:
        raise components.error("a model of components needs at least one [components.NAME]")
    for cname in list(components.keys()):
        table = required_table(components, cname)  # one of its keys
        subsystem, values, initial = _read_component(table, parameters)
        try:
            graph.add(cname, subsystem, **values)
            if initial is not None:
                graph.set_initial(cname, *initial)
        except ModelError as exc:
            path = ("components", *exc.path) if exc.path else table.path
            raise _located(exc, table, path) from None
    for table in top.take_tables("connections"):
        source = table.take_str("from", required=True)
        target = table.take_str("to", required=True)
        table.finish()
        try:
            graph.connect(source, target)
        except ModelError as exc:
            raise _located(exc, table, table.path) from None
    if extend is not None:
        extend(graph)
    try:
        graph.check()
    except ModelError as exc:
        raise _located(exc, top, ("connections",)) from None
    return graph


def _located(exc: ModelError, table: Table, path) -> ModelFileError:
    return ModelFileError(exc.message, tuple(path), table.file)


def _read_component(table: Table, parameters: Mapping[str, float]):
    kind = table.take_str("type", required=True)
    if kind == "automaton":
        return _read_custom(table, parameters)
    if kind not in TYPES:
        types = [*TYPES, "automaton"]
        raise table.error(
            f"unknown component type {kind!r}{did_you_mean(kind, types)}; expected one of: "
            f"{', '.join(types)}",
            "type",
        )
    factory = TYPES[kind]
    options = {}
    for option in inspect.signature(factory).parameters.values():
        default = option.default
        value = (
            table.take_bool(option.name)
            if isinstance(default, bool)
            else table.take_str(option.name)
        )
        if value is not None:
            options[option.name] = value
    try:
        subsystem = factory(**options)
    except ModelError as exc:
        raise table.error(exc.message) from None
    initial = table.take_table("initial")
    mode = table.take_str("initial_mode")
    values = {}
    known = subsystem.automaton.parameters
    for key, value in table.take_items():
        if key in ("type", "initial", "initial_mode", *options):
            continue
        if key not in known:
            hint = did_you_mean(key, [*known, *options_of(factory)])
            raise table.error(
                f"{kind} has no parameter or option {key!r}{hint}; its parameters: "
                f"{', '.join(known) or 'none'}"
                + (
                    f"; its options: {', '.join(options_of(factory))}"
                    if options_of(factory)
                    else ""
                ),
                key,
            )
        values[key] = _value(table, key, value)
    # where it starts, as written: the port graph checks the names and the numbers
    start = None if initial is None else dict(initial.take_items())
    return subsystem, values, (start or {}, mode) if start is not None or mode else None


def options_of(factory) -> list[str]:
    """The options of a component type: its factory's keyword arguments."""
    return list(inspect.signature(factory).parameters)


def _value(table: Table, key: str, value: object):
    if isinstance(value, str):
        return value
    return table.number(value, key)


def _read_custom(table: Table, parameters: Mapping[str, float]):
    name = table.path[-1]
    local = table.take_table("parameters")
    defaults, values = {}, {}
    if local is not None:
        for key, value in local.take_items():
            if isinstance(value, str):
                defaults[key] = 0.0  # replaced by the expression when the graph is built
                values[key] = parse_expression(
                    value,
                    {n: sp.Symbol(n) for n in parameters},
                    path=(*local.path, key),
                    file=table.file,
                )
            else:
                defaults[key] = local.number(value, key)
    ports = []
    inputs_table = table.take_table("inputs")
    if inputs_table is not None:
        for key, spec in inputs_table.take_items():
            kind, default = spec, None
            if isinstance(spec, dict):
                port_table = Table(spec, (*inputs_table.path, key), table.file)
                kind = port_table.take_str("kind", required=True)
                default = port_table.take_number("default")
                port_table.finish()
            elif not isinstance(spec, str):
                raise inputs_table.error("expected a kind, or { kind = ..., default = ... }", key)
            ports.append(_port(inputs_table, key, kind, "input", default))
    outputs_table = table.take_table("outputs")
    outputs: dict[str, str | None] = {}
    if outputs_table is not None:
        for key, spec in outputs_table.take_items():
            if not isinstance(spec, dict):
                raise outputs_table.error("expected { kind = ..., value = ... }", key)
            port_table = Table(spec, (*outputs_table.path, key), table.file)
            kind = port_table.take_str("kind", required=True)
            outputs[key] = port_table.take_str("value")  # parsed safely by the automaton
            port_table.finish()
            ports.append(_port(outputs_table, key, kind, "output", None))
    inputs = [p.name for p in ports if p.direction == "input"]
    automaton = read_automaton(
        table,
        defaults,
        name,
        inputs=inputs,
        outputs=outputs,
        parameters_path=(*table.path, "parameters"),
    )
    try:
        subsystem = Subsystem(automaton, ports, type_name="automaton")
    except ModelError as exc:
        raise table.error(exc.message) from None
    return subsystem, values, None


def _port(table: Table, name: str, kind: str, direction: str, default) -> Port:
    try:
        return Port(name, kind, direction, default)
    except ModelError as exc:
        raise table.error(exc.message, name) from None

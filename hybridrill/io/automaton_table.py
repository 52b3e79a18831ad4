"""Reading an automaton from model-file tables: the raw form, and custom components.

The same keys serve ``[automaton]`` (a whole model) and ``[components.NAME]`` with
``type = "automaton"`` (a subsystem, which also declares ``inputs`` and ``outputs``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import cast

import sympy as sp

from ..automaton import Edge, HybridAutomaton, Mode, check_parameters, check_states
from ..errors import ModelError, ModelFileError
from ..symbolic import t as TIME
from ..symbolic.expressions import is_valid_identifier, parse_condition, parse_expression
from .schema import Table

__all__ = ["read_automaton", "expressions"]


def required_table(parent: Table, key: str) -> Table:
    """The sub-table ``key`` of ``parent``, which must be there (else a located error)."""
    # with required=True a missing key raises, so take_table returns a table
    return cast(Table, parent.take_table(key, required=True))


def expressions(table: Table, symbols: Mapping[str, sp.Symbol]) -> dict[str, sp.Expr]:
    """Every key of ``table`` as an expression (a string, or a number)."""
    out = {}
    for key, value in table.take_items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = repr(table.number(value, key))
        out[key] = parse_expression(value, symbols, path=(*table.path, key), file=table.file)
    return out


def _located(
    exc: ModelError, section: Table, parameters_path: Sequence[str] = ("parameters",)
) -> ModelError:
    if exc.file is not None:  # already located (a parse error)
        return exc
    if exc.path[:1] == ("parameters",):  # a parameter value (a constraint it violates)
        return ModelFileError(exc.message, (*parameters_path, *exc.path[1:]), section.file)
    return ModelFileError(exc.message, (*section.path, *exc.path), section.file)


def read_automaton(
    section: Table,
    parameters: Mapping[str, float],
    name: str,
    *,
    inputs: Sequence[str] = (),
    outputs: Mapping[str, sp.Expr | None] | None = None,
    parameters_path: Sequence[str] = ("parameters",),
) -> HybridAutomaton:
    """Read the automaton keys of ``section`` (``states``, ``initial_mode``,
    ``initial_state``, ``modes``, ``edges``) and finish the table.

    Parameters
    ----------
    section : Table
    parameters : mapping
        The parameters the expressions may use, with their defaults.
    name : str
    inputs, outputs : optional
        For a subsystem: its input names, and its outputs with their default values (``None``
        for an output that every mode gives). Without ``outputs``, the section's own
        ``outputs`` table is read (``name = "expression"``).
    parameters_path : sequence of str
        Where ``parameters`` were declared, for errors.
    """
    try:
        return _read(section, parameters, name, inputs, outputs, parameters_path)
    except ModelError as exc:
        raise _located(exc, section, parameters_path) from None


def _read(section, parameters, name, inputs, outputs, parameters_path) -> HybridAutomaton:
    states = section.take_str_list("states", required=True)
    try:
        check_states(states, open_=bool(inputs or outputs))
    except ModelError as exc:
        raise _located(exc, section) from None
    try:
        check_parameters(parameters, states)
    except ModelError as exc:
        raise ModelFileError(exc.message, (*parameters_path, *exc.path[1:]), section.file) from None
    symbols = {"t": TIME, **{n: sp.Symbol(n) for n in (*states, *parameters, *inputs)}}
    if outputs is None:  # the raw form: [automaton] outputs = { name = "expression" }
        table = section.take_table("outputs")
        outputs = expressions(table, symbols) if table is not None else {}
    initial_mode = section.take_str("initial_mode")
    init = section.take_table("initial_state")
    initial_state = None
    if init is not None:
        initial_state = {k: init.number(v, k) for k, v in init.take_items()}
    modes_table = section.take_table("modes", required=True)
    modes = [_read_mode(modes_table, mode, symbols) for mode in list(modes_table.keys())]
    edges = [_read_edge(table, symbols) for table in section.take_tables("edges")]
    constraints = [
        parse_condition(
            text,
            {n: symbols[n] for n in parameters},
            path=(*section.path, f"constraints[{i}]"),
            file=section.file,
        )
        for i, text in enumerate(section.take_str_list("constraints") or [])
    ]
    section.finish()
    return HybridAutomaton(
        states,
        modes,
        edges,
        parameters=parameters,
        initial_mode=initial_mode,
        initial_state=initial_state,
        name=name,
        inputs=inputs,
        outputs=outputs,
        constraints=constraints,
    )


def _read_mode(modes_table: Table, name: str, symbols) -> Mode:
    if not is_valid_identifier(name):
        raise modes_table.error(f"invalid mode name {name!r}; expected an identifier")
    table = required_table(modes_table, name)  # one of its keys
    flow_table = required_table(table, "flow")
    flow = expressions(flow_table, symbols)
    invariant = table.take_str("invariant")
    if invariant is not None:
        invariant = parse_condition(
            invariant, symbols, path=(*table.path, "invariant"), file=table.file
        )
    outputs_table = table.take_table("outputs")
    outputs = expressions(outputs_table, symbols) if outputs_table is not None else {}
    table.finish()
    return Mode(name, flow, invariant, outputs)


def _read_edge(table: Table, symbols) -> Edge:
    guard = parse_expression(
        table.take_str("guard", required=True),
        symbols,
        path=(*table.path, "guard"),
        file=table.file,
    )
    reset_table = table.take_table("reset")
    condition = table.take_str("condition")
    if condition is not None:
        condition = parse_condition(
            condition, symbols, path=(*table.path, "condition"), file=table.file
        )
    edge = Edge(
        source=table.take_str("source", required=True),
        target=table.take_str("target", required=True),
        guard=guard,
        direction=table.take_str("direction", required=True),
        reset=expressions(reset_table, symbols) if reset_table is not None else {},
        priority=table.take_int("priority", default=0),
        name=table.take_str("name"),
        condition=condition,
    )
    table.finish()
    return edge

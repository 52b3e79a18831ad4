"""Model files (TOML): reading them into a :class:`~hybridrill.model.Model`.

The raw-automaton form::

    [model]
    name = "spring-driven-bit"

    [parameters]
    k = 0.073

    [automaton]
    states = ["phi_r", "phi_b", "w_b"]
    initial_mode = "stick"
    initial_state = { phi_r = 0.0, phi_b = 0.0, w_b = 0.0 }

    [automaton.modes.stick]
    flow = { phi_r = "Omega", phi_b = "0", w_b = "0" }
    invariant = "w_b == 0"          # optional

    [[automaton.edges]]
    source = "stick"
    target = "slip"
    guard = "k*(phi_r - phi_b) - Ts"
    direction = "rising"            # rising | falling | either
    reset = { w_b = "0" }           # optional
    priority = 0                    # optional
    name = "breakaway"              # optional

    [simulation]
    t_end = 60.0
    rtol = 1e-10

Every expression is parsed by :mod:`hybridrill.io.expressions` against the symbols the file
declares (``t``, the states, the parameters). Every error is a
:class:`~hybridrill.errors.ModelFileError` naming the file, the key and what was expected; so is
every unknown key (a misspelt key is never ignored). See ``docs/model-files.md``.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from dataclasses import fields

import sympy as sp

from ..automaton import Edge, HybridAutomaton, Mode, check_parameters, check_states
from ..errors import ModelError, ModelFileError
from ..model import Model
from ..simulate import SimulationOptions
from ..symbolic import t as TIME
from .expressions import is_valid_name, parse_condition, parse_expression
from .schema import Table

__all__ = ["load_model", "loads_model"]

_KINDS = {"float": "number", "int": "int", "str": "str", "bool": "bool"}
_SETTINGS = {f.name: _KINDS[f.type] for f in fields(SimulationOptions)}
"""The ``[simulation]`` keys besides ``t_start`` and ``t_end``, with their TOML types."""


def load_model(path: str | os.PathLike) -> Model:
    """Read a model file.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    Model

    Raises
    ------
    ModelFileError
        If the file cannot be read, is not valid TOML, or does not follow the schema.
    ExpressionError
        If an expression does not parse or uses an unknown symbol.

    Both are :class:`~hybridrill.errors.ModelError`; the message names the file and the key.
    """
    name = os.fspath(path)
    try:
        with open(name, "rb") as handle:
            raw = handle.read()
    except OSError as exc:
        raise ModelFileError(f"cannot read the model file: {exc.strerror}", (), name) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ModelFileError("the model file is not UTF-8 text", (), name) from None
    return loads_model(text, file=name)


def loads_model(text: str, *, file: str = "<string>") -> Model:
    """Read a model from TOML text; see :func:`load_model`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"invalid TOML: {exc}", (), file) from None
    except (RecursionError, MemoryError):
        raise ModelFileError("invalid TOML: nested too deeply", (), file) from None
    return _read_model(Table(data, (), file))


def _read_model(top: Table) -> Model:
    meta = top.take_table("model")
    name = "model"
    if meta is not None:
        name = meta.take_str("name", default=name)
        meta.take_str("description")
        meta.finish()
    parameters = _read_parameters(top.take_table("parameters"))
    section = top.take_table("automaton", required=True)
    automaton = _read_automaton(section, parameters, name)
    t_start, t_end, settings = _read_simulation(top.take_table("simulation"))
    top.finish()
    return Model(name, automaton, t_end, t_start, settings, top.file)


def _read_parameters(table: Table | None) -> dict[str, float]:
    if table is None:
        return {}
    return {key: table.number(value, key) for key, value in table.take_items()}


def _symbols(states, parameters) -> dict[str, sp.Symbol]:
    return {"t": TIME, **{n: sp.Symbol(n) for n in (*states, *parameters)}}


def _expressions(table: Table, symbols: Mapping[str, sp.Symbol]) -> dict[str, sp.Expr]:
    """Every key of ``table`` as an expression string (or a number)."""
    out = {}
    for key, value in table.take_items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = repr(table.number(value, key))
        out[key] = parse_expression(value, symbols, path=(*table.path, key), file=table.file)
    return out


def _read_automaton(section: Table, parameters: Mapping[str, float], name: str):
    try:
        return _build_automaton(section, parameters, name)
    except ModelError as exc:
        if exc.file is not None:  # already located (a parse error)
            raise
        # a structural error found by the automaton's own validation
        raise ModelFileError(exc.message, ("automaton", *exc.path), section.file) from None


def _build_automaton(section: Table, parameters: Mapping[str, float], name: str):
    states = section.take_str_list("states", required=True)
    try:
        check_states(states)
    except ModelError as exc:
        raise ModelFileError(exc.message, ("automaton", *exc.path), section.file) from None
    try:
        check_parameters(parameters, states)  # [parameters] is a top-level table
    except ModelError as exc:
        raise ModelFileError(exc.message, exc.path, section.file) from None
    symbols = _symbols(states, parameters)
    initial_mode = section.take_str("initial_mode")
    init = section.take_table("initial_state")
    initial_state = None
    if init is not None:
        initial_state = {k: init.number(v, k) for k, v in init.take_items()}
    modes_table = section.take_table("modes", required=True)
    modes = []
    for mode_name in modes_table.keys():
        if not is_valid_name(mode_name):
            raise modes_table.error(f"invalid mode name {mode_name!r}; expected an identifier")
        mode_table = modes_table.take_table(mode_name)
        flow_table = mode_table.take_table("flow", required=True)
        flow = _expressions(flow_table, symbols)
        invariant = mode_table.take_str("invariant")
        if invariant is not None:
            invariant = parse_condition(
                invariant, symbols, path=(*mode_table.path, "invariant"), file=section.file
            )
        mode_table.finish()
        modes.append(Mode(mode_name, flow, invariant))
    edges = []
    for edge_table in section.take_tables("edges"):
        guard_text = edge_table.take_str("guard", required=True)
        guard = parse_expression(
            guard_text, symbols, path=(*edge_table.path, "guard"), file=section.file
        )
        reset_table = edge_table.take_table("reset")
        reset = _expressions(reset_table, symbols) if reset_table is not None else {}
        edges.append(
            Edge(
                source=edge_table.take_str("source", required=True),
                target=edge_table.take_str("target", required=True),
                guard=guard,
                direction=edge_table.take_str("direction", required=True),
                reset=reset,
                priority=edge_table.take_int("priority", default=0),
                name=edge_table.take_str("name"),
            )
        )
        edge_table.finish()
    section.finish()
    return HybridAutomaton(
        states,
        modes,
        edges,
        parameters=parameters,
        initial_mode=initial_mode,
        initial_state=initial_state,
        name=name,
    )


def _read_simulation(table: Table | None):
    if table is None:
        return 0.0, None, {}
    t_start = table.take_number("t_start", default=0.0)
    t_end = table.take_number("t_end")
    settings = {}
    for key, kind in _SETTINGS.items():
        value = getattr(table, f"take_{kind}")(key)
        if value is not None:
            settings[key] = value
    table.finish()
    try:
        SimulationOptions(**settings)
    except ModelError as exc:
        raise ModelFileError(exc.message, ("simulation", *exc.path), table.file) from None
    return t_start, t_end, settings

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
    invariant = "abs(w_b) <= 1e-9"  # optional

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

Every expression is parsed by :mod:`hybridrill.symbolic.expressions` against the symbols the file
declares (``t``, the states, the parameters). Every error is a
:class:`~hybridrill.errors.ModelFileError` naming the file, the key and what was expected; so is
every unknown key (a misspelt key is never ignored). See ``docs/model-files.md``.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from dataclasses import fields
from typing import cast

from ..errors import ModelError, ModelFileError, closest, did_you_mean
from ..model import Analysis, Model
from ..options import UNBOUNDED, SimulationOptions
from ..reading import MAX_MODEL_BYTES, read_limited
from .automaton_table import read_automaton, required_table
from .components_table import read_graph
from .schema import Table, describe_value
from .string_table import LAST_CELL, read_string

__all__ = ["load_model", "loads_model"]

_KINDS = {"float": "number", "int": "int", "str": "str", "bool": "bool"}
# options.py postpones its annotations, so each field's type is its annotation's text
_SETTINGS = {f.name: _KINDS[cast(str, f.type)] for f in fields(SimulationOptions) if f.init}
"""The ``[simulation]`` keys besides ``t_start`` and ``t_end``, with their TOML types."""


def load_model(
    path: str | os.PathLike,
    *,
    parameters: Mapping[str, float] | None = None,
    cfg: str | os.PathLike | None = None,
    point: str = "centre",
) -> Model:
    """Read a model file: TOML, or SpaceEx XML (``.xml``) with its configuration ``cfg``.

    Parameters
    ----------
    path : str or path-like
    parameters : mapping, optional
        Values of the file's ``[parameters]`` to build the model with, in place of the file's.
        Needed for a *structural* parameter (:attr:`Model.structural`: the number of cells of
        a ``[string]``, a section's length), which shapes the model rather than entering its
        equations; any parameter may be given.
    cfg : str or path-like, optional
        The SpaceEx configuration (``.cfg``) of a SpaceEx model
        (:func:`~hybridrill.io.spaceex_model.load_spaceex`); refused with a TOML file.
    point : str, optional
        The point of a SpaceEx model's initial set to start from (``centre``, ``corner:K``,
        ``random:SEED``).

    Returns
    -------
    Model

    Raises
    ------
    ModelFileError
        If the file cannot be read, is not a regular file, is larger than
        :data:`~hybridrill.reading.MAX_MODEL_BYTES` (16 MiB), is not valid TOML, or does not
        follow the schema.
    ExpressionError
        If an expression does not parse or uses an unknown symbol.

    Both are :class:`~hybridrill.errors.ModelError`; the message names the file and the key.
    """
    name = os.fspath(path)
    if name.lower().endswith(".xml"):
        from .spaceex_model import load_spaceex

        if parameters:
            raise ModelFileError(
                "a SpaceEx model has no structural parameters: give the values to "
                "simulate(parameters=...) (--set)",
                (),
                name,
            )
        return load_spaceex(name, cfg, point=point)
    if cfg is not None or point != "centre":
        option = "--cfg" if cfg is not None else "--initial"
        raise ModelFileError(
            f"{option} goes with a SpaceEx model (.xml), not a TOML file", (), name
        )
    raw = read_limited(name, MAX_MODEL_BYTES, "the model file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ModelFileError("the model file is not UTF-8 text", (), name) from None
    return loads_model(text, file=name, parameters=parameters)


def loads_model(
    text: str, *, file: str = "<string>", parameters: Mapping[str, float] | None = None
) -> Model:
    """Read a model from TOML text; see :func:`load_model`. A UTF-8 byte-order mark at the
    start (Windows editors write one) is skipped."""
    try:
        data = tomllib.loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"invalid TOML: {exc}", (), file) from None
    except (RecursionError, MemoryError):
        raise ModelFileError("invalid TOML: nested too deeply", (), file) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise ModelFileError(f"invalid TOML: {exc}", (), file) from None
    return _read_model(Table(data, (), file), parameters or {})


def _read_model(top: Table, overrides: Mapping[str, float]) -> Model:
    meta = top.take_table("model")
    name = "model"
    if meta is not None:
        name = meta.take_str("name", default=name)
        meta.take_str("description")
        meta.finish()
    parameters = _overridden(_read_parameters(top.take_table("parameters")), overrides)
    t_start, t_end, settings = _read_simulation(top.take_table("simulation"))
    forms = [form for form in ("automaton", "components") if form in top]
    if len(forms) != 1:
        hint = "".join(
            f"; is [{key}] meant to be [{form}]?"
            for key in top.keys()
            if not forms and (form := closest(key, ("automaton", "components"))) is not None
        )
        raise top.error(
            "a model file has either an [automaton] table (the raw form) or [components.*] "
            f"tables (the component form); this one has {' and '.join(forms) or 'neither'}" + hint
        )
    graph, layout, structural, step = None, None, frozenset[str](), 0.0
    if "string" in top and forms != ["components"]:
        raise top.error("a [string] hangs from components: it needs [components.*] tables")
    if forms == ["automaton"]:
        automaton = read_automaton(required_table(top, "automaton"), parameters, name)
    else:
        hang = None
        if "string" in top:

            def hang(graph):
                nonlocal layout, structural, step
                layout, structural, step = read_string(top, graph, parameters)

        graph = read_graph(top, parameters, name, extend=hang)
        try:
            automaton = graph.compose()
        except ModelError as exc:  # a component's constraint on its parameters
            raise ModelFileError(exc.message, ("components", *exc.path), top.file) from None
    _check_settings(settings, step, top.file)
    outputs = _read_outputs(top.take_table("outputs"), automaton, graph, layout)
    analysis = _read_analysis(top, automaton, graph, outputs)
    units = _read_units(top.take_table("units"), automaton, outputs)
    top.finish()
    return Model(
        name,
        automaton,
        t_end,
        t_start,
        settings,
        top.file,
        graph,
        outputs,
        layout,
        structural,
        analysis,
        units,
    )


def _overridden(parameters: dict[str, float], overrides: Mapping[str, float]) -> dict:
    for key, value in overrides.items():
        if key not in parameters:
            known = ", ".join(parameters) or "none"
            raise ModelError(
                f"unknown parameter {key!r}{did_you_mean(key, parameters)}; the model's "
                f"parameters: {known}"
            )
        parameters[key] = float(value)
    return parameters


def _read_parameters(table: Table | None) -> dict[str, float]:
    if table is None:
        return {}
    return {key: table.number(value, key) for key, value in table.take_items()}


def _read_outputs(table: Table | None, automaton, graph, layout) -> dict[str, str]:
    """``[outputs]``: aliases of states or outputs (``omega_b = "bit.omega"``)."""
    if table is None:
        return {}
    known = (*automaton.states, *automaton.output_names)
    aliases = {}
    for alias, target in table.take_items():
        if not isinstance(target, str):
            raise table.error(f'expected a reference such as "bit.omega", got {target!r}', alias)
        if layout is not None and target.startswith(f"{LAST_CELL}."):
            target = layout.last + target[len(LAST_CELL) :]
        if target not in known:
            hint = "component.state or component.output" if graph else "a state or an output"
            raise table.error(f"{target!r} is not {hint}; known: {', '.join(known)}", alias)
        aliases[alias] = target
    return aliases


MAX_UNIT_LENGTH = 40
"""The longest unit string a ``[units]`` entry may have."""


def _read_units(table: Table | None, automaton, outputs: Mapping[str, str]) -> dict[str, str]:
    """``[units]``: ``NAME = "unit"`` for ``t``, states, outputs, aliases and parameters."""
    if table is None:
        return {}
    known = list(dict.fromkeys(("t", *automaton.states, *automaton.output_names, *outputs))) + list(
        automaton.parameters
    )
    units = {}
    for name, unit in table.take_items():
        if name not in known:
            listed = ", ".join(known) if len(known) <= 30 else ", ".join(known[:30]) + ", ..."
            raise table.error(
                f"unknown name {name!r}{did_you_mean(name, known)}; expected t, a state, an "
                f"output, an alias or a parameter: {listed}",
                name,
            )
        if not isinstance(unit, str) or not unit.strip() or len(unit) > MAX_UNIT_LENGTH:
            raise table.error(
                f'expected a unit, a string of 1 to {MAX_UNIT_LENGTH} characters ("rad/s", '
                f'"degC"), got {describe_value(unit)}',
                name,
            )
        if not unit.isprintable():
            raise table.error(f"the unit {unit!r} has a character that cannot be printed", name)
        units[name] = unit.strip()
    return units


def _read_analysis(top: Table, automaton, graph, outputs: Mapping[str, str]) -> Analysis:
    """``[analysis]``: the stuck modes (``stick_modes``) and the ``speed`` of the metrics."""
    table = top.take_table("analysis")
    if table is None:
        return Analysis()
    if "string" in top:
        raise top.error(
            "a model with a [string] is measured by its cells; [analysis] does not apply to it",
            "analysis",
        )
    names = table.take_str_list("stick_modes")
    speed = table.take_str("speed")
    table.finish()
    component, modes = None, None
    if names is not None:
        pairs = [_stick_mode(table, name, automaton, graph) for name in names]
        components = list(dict.fromkeys(c for c, _ in pairs))
        if len(components) > 1:
            raise table.error(
                f"expected the stuck modes of one component, got modes of {', '.join(components)}",
                "stick_modes",
            )
        component = components[0] if components else None
        modes = tuple(dict.fromkeys(m for _, m in pairs))
    if speed is not None:
        known = list(dict.fromkeys((*outputs, *automaton.states, *automaton.output_names)))
        if speed not in known:
            raise table.error(
                f"unknown signal {speed!r}{did_you_mean(speed, known)}; expected a state, an "
                f"output or an alias: {', '.join(known)}",
                "speed",
            )
    return Analysis(component, modes, speed)


def _stick_mode(table: Table, name: str, automaton, graph) -> tuple[str, str]:
    """``(component, mode)`` of one entry of ``stick_modes``: a mode of the raw automaton
    (component ``main``), or ``component.mode`` in the component form."""
    if graph is None:
        component, mode, modes = "main", name, list(automaton.modes)
    else:
        component, dot, mode = name.rpartition(".")
        if not dot:
            raise table.error(
                f"expected a component's mode, component.mode (such as 'bit.stick'), got {name!r}",
                "stick_modes",
            )
        if component not in graph.components:
            known = list(graph.components)
            raise table.error(
                f"unknown component {component!r}{did_you_mean(component, known)} in {name!r}; "
                f"the components: {', '.join(known)}",
                "stick_modes",
            )
        modes = list(graph.components[component].automaton.modes)
    if mode not in modes:
        where = "the automaton" if graph is None else f"component {component!r}"
        raise table.error(
            f"unknown mode {mode!r}{did_you_mean(mode, modes)}; the modes of {where}: "
            f"{', '.join(modes)}",
            "stick_modes",
        )
    return component, mode


def _read_simulation(table: Table | None):
    if table is None:
        return 0.0, None, {}
    t_start = table.take_number("t_start", default=0.0)
    t_end = table.take_number("t_end")
    if t_end is not None and not t_end > t_start:
        raise table.error(f"t_end ({t_end:g}) must be later than t_start ({t_start:g})", "t_end")
    settings = {}
    for key, kind in _SETTINGS.items():
        if key in UNBOUNDED:  # inf (no limit) may be written
            value = table.take_number(key, allow_infinity=True)
        else:
            value = getattr(table, f"take_{kind}")(key)
        if value is not None:
            settings[key] = value
    table.finish()
    return t_start, t_end, settings


def _check_settings(settings: dict, step: float, file: str) -> None:
    """Check the ``[simulation]`` settings; the time step ``dt`` defaults to ``step`` (a
    string's stable step; 0: none)."""
    if step > 0 and "dt" not in settings:
        settings["dt"] = step
    try:
        SimulationOptions(**settings)
    except ModelError as exc:
        raise ModelFileError(exc.message, ("simulation", *exc.path), file) from None

"""Reading a model file's ``[string]`` table: a field-scale string of cells on the wall.

::

    [string]
    cells = "cells"           # a whole number, or an expression of [parameters]
    top = "top"               # the component it hangs from (outputs angle, speed; input load)
    bottom = "bit"            # optional: a component under it (input string), else a free end
    kt = "kt"                 # damping constant (1/s); mu, f_rat, w_c likewise
    mu = "mu"
    f_rat = "f_rat"
    w_c = "w_c"

    [string.well]             # inclination (deg) against measured depth (m) ...
    md = [0, 1500, 2100]
    inclination = [0, 0, 60]
    # survey = "well.csv"     # ... or a survey file (columns md, inclination), beside the model

    [[string.sections]]       # from the top down
    name = "pipe"
    length = "MD - 230"       # numbers, or expressions of [parameters]
    od = 0.146529
    id = 0.123024
    G = 61e9
    rho = 7850

The geometry and the number of cells are evaluated once, from the parameters' values, when the
model is read: the parameters they use are the model's *structural* parameters, and a new value
of one rebuilds the model (``load_model(path, parameters=...)``, or ``--set`` on the command
line). The other keys stay expressions, as in any component. ``[outputs]`` may name the lowest
cell ``last_cell`` (``w_bit = "last_cell.omega"``), whatever the number of cells.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping

import sympy as sp

from ..components.field import StringLayout, add_string, stable_step
from ..components.well import Section, StringGeometry, WellProfile
from ..errors import ModelError
from ..graph import PortGraph
from ..symbolic.expressions import parse_expression
from .schema import Table

__all__ = ["read_string", "LAST_CELL", "MAX_CELLS"]

LAST_CELL = "last_cell"
"""The name ``[outputs]`` may give the lowest cell of a ``[string]``."""

MAX_CELLS = 100_000
"""The most cells a ``[string]`` may have (a model's size is bounded before it is built)."""

_FRICTION = ("kt", "mu", "f_rat", "w_c")
_SECTION_NUMBERS = ("length", "od", "id", "G", "rho")


class _Values:
    """Numbers of the ``[string]`` table: literals or expressions of the parameters, evaluated
    now; remembers which parameters they used (the structural parameters)."""

    def __init__(self, parameters: Mapping[str, float]):
        self.parameters = parameters
        self.symbols = {name: sp.Symbol(name) for name in parameters}
        self.used: set[str] = set()

    def number(self, table: Table, key: str, *, structural: bool = True) -> float:
        """The value at ``key`` (required); ``structural``: the parameters it uses shape the
        model."""
        value = table.take_value(key, required=True)
        if not isinstance(value, str):
            return table.number(value, key)
        expr = self.expression(table, key, value)
        names = sorted(s.name for s in expr.free_symbols)
        if structural:
            self.used.update(names)
        try:  # (dummify: a parameter named like a function does not shadow it)
            function = sp.lambdify(
                [self.symbols[n] for n in names], expr, modules="math", dummify=True
            )
            result = float(function(*(self.parameters[n] for n in names)))
        except (ArithmeticError, ValueError, TypeError):
            result = math.nan
        if not math.isfinite(result):
            raise table.error(f"{value!r} has no finite value with the parameters given", key)
        return result

    def expression(self, table: Table, key: str, value: str) -> sp.Expr:
        return parse_expression(value, self.symbols, path=(*table.path, key), file=table.file)


def read_string(
    top: Table, graph: PortGraph, parameters: Mapping[str, float]
) -> tuple[StringLayout, frozenset[str], float]:
    """Read ``[string]`` of the file ``top`` and add the string to ``graph``, whose other
    components are in it already; return its layout, the structural parameters and the
    default step of the time-stepping solver (:func:`~hybridrill.components.field.stable_step`
    with the file's ``mu`` and ``w_c``)."""
    table = top.take_table("string", required=True)
    assert table is not None
    values = _Values(parameters)
    cells = values.number(table, "cells")
    if cells != int(cells) or not 1 <= cells <= MAX_CELLS:
        raise table.error(f"expected a whole number of cells from 1 to {MAX_CELLS}", "cells")
    geometry = StringGeometry(_sections(table, values), _well(table, values))
    top_name = table.take_str("top", required=True)
    bottom = table.take_str("bottom")
    for key, name in (("top", top_name), ("bottom", bottom)):
        if name is not None and name not in graph.components:
            known = ", ".join(graph.components)
            raise table.error(f"no component {name!r} among [components.*]: {known}", key)
    friction: dict[str, str | float] = {}
    now: dict[str, float] = {}
    for key in _FRICTION:  # expressions of the parameters, as in any component
        value = table.data.get(key)
        now[key] = values.number(table, key, structural=False)
        friction[key] = value if isinstance(value, str) else now[key]
    table.finish()
    try:
        layout = add_string(graph, geometry, int(cells), top=top_name, bottom=bottom, **friction)
    except ModelError as exc:
        raise table.error(f"cannot hang the string: {exc.message}") from None
    step = stable_step(geometry, int(cells), mu=now["mu"], w_c=now["w_c"])
    return layout, frozenset(values.used), step


def _sections(table: Table, values: _Values) -> list[Section]:
    sections = []
    for section in table.take_tables("sections", required=True):
        name = section.take_str("name", required=True)
        numbers = {key: values.number(section, key) for key in _SECTION_NUMBERS}
        extra = {key: values.number(section, key) for key in ("J", "A") if key in section}
        section.finish()
        try:
            sections.append(Section(name, **numbers, **extra))
        except ModelError as exc:
            raise section.error(exc.message) from None
    if not sections:
        raise table.error("a string needs at least one [[string.sections]]", "sections")
    return sections


def _well(table: Table, values: _Values) -> WellProfile:
    well = table.take_table("well", required=True)
    assert well is not None
    survey = well.take_str("survey")
    if survey is not None:
        if "md" in well or "inclination" in well:
            raise well.error("give either survey or md and inclination, not both")
        well.finish()
        path = os.path.join(os.path.dirname(table.file), survey)
        try:
            return WellProfile.from_csv(path)
        except ModelError as exc:
            raise well.error(exc.message, "survey") from None
    stations = {}
    for key in ("md", "inclination"):
        raw = well.take_value(key, required=True)
        if not isinstance(raw, list) or not raw:
            raise well.error("expected an array of numbers (or a survey file)", key)
        stations[key] = [well.number(v, key) for v in raw]
    well.finish()
    try:
        return WellProfile(stations["md"], stations["inclination"])
    except ModelError as exc:
        raise well.error(exc.message) from None

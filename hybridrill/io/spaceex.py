"""Reading SpaceEx model files (``sspaceex`` XML): components, and the language of their text.

A SpaceEx file holds **base components** (variables, constants and labels declared as
``<param>``; ``<location>`` with ``<invariant>`` and ``<flow>``; ``<transition>`` with
``<label>``, ``<guard>`` and ``<assignment>``) and **network components** (``<param>`` and
``<bind component=... as=...>`` with ``<map key=...>`` entries that rename the bound
component's variables and labels, or give its constants a value). This module reads one into
:class:`Document`, every expression parsed into sympy by the project's whitelist parser
(:func:`~hybridrill.symbolic.expressions.parse_expression`, never :func:`eval`), the text of
each element in the names of its own component. :mod:`hybridrill.io.spaceex_network`
instantiates the network and builds the automaton.

The language, as real files use it:

* a condition (guard, invariant) is a conjunction of comparisons joined by ``&`` or ``&&``;
  a comparison may be chained (``0 <= t <= Tmax``); ``true`` and ``false``; ``<``, ``<=``,
  ``==``, ``>=``, ``>``;
* a flow is a conjunction of ``x' == e``, or ``false`` (time cannot pass in the location);
  ``x' <= e`` (a differential inclusion) is refused, naming the location and the constraint;
* an assignment is a conjunction of ``x' == e``, ``x := e`` or ``x = e``; variables it does not
  name keep their values;
* ``^`` is a power; the functions are those of the parser (``sin``, ``exp``, ...).

Every error is a :class:`~hybridrill.errors.ModelFileError` naming the file, the element
(``component 'ball' location 'always' invariant``) and what was expected.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TypeAlias

import sympy as sp

from ..errors import ModelError, ModelFileError
from ..symbolic.expressions import parse_expression

__all__ = [
    "Param",
    "Location",
    "Transition",
    "BaseComponent",
    "Bind",
    "NetworkComponent",
    "Document",
    "read_document",
    "conjuncts",
]

Relation: TypeAlias = sp.Basic
"""A comparison (``sp.Le``, ``sp.Lt``, ``sp.Ge``, ``sp.Gt``, ``sp.Eq``) or ``sp.false``."""


@dataclass(frozen=True)
class Param:
    """A ``<param>``: a variable (``kind="real"``, ``const=False``), a constant
    (``kind="real"``, ``const=True``) or a label (``kind="label"``)."""

    name: str
    kind: str
    const: bool
    local: bool


@dataclass(frozen=True)
class Location:
    """A location: its flow ``{variable: derivative}`` and its invariant, a conjunction;
    ``urgent`` if its flow is ``false`` (time cannot pass there)."""

    name: str
    flow: Mapping[str, sp.Expr]
    invariant: tuple[Relation, ...]
    urgent: bool = False


@dataclass(frozen=True)
class Transition:
    """A transition between two location names, with its label (``None``: local), guard (a
    conjunction) and reset ``{variable: value}``."""

    source: str
    target: str
    label: str | None
    guard: tuple[Relation, ...]
    reset: Mapping[str, sp.Expr]


@dataclass(frozen=True)
class BaseComponent:
    """A base component: its params, locations (by name, in file order) and transitions."""

    id: str
    params: Mapping[str, Param]
    locations: Mapping[str, Location]
    transitions: tuple[Transition, ...]


@dataclass(frozen=True)
class Bind:
    """A ``<bind>``: the component bound, the instance name and ``{key: text}``."""

    component: str
    name: str
    maps: Mapping[str, str]


@dataclass(frozen=True)
class NetworkComponent:
    """A network component: its params and binds."""

    id: str
    params: Mapping[str, Param]
    binds: tuple[Bind, ...]


@dataclass(frozen=True)
class Document:
    """A SpaceEx file: its components by id, and the file's name for messages."""

    components: Mapping[str, BaseComponent | NetworkComponent]
    source: str


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(element: ET.Element, tag: str) -> list[ET.Element]:
    return [child for child in element if _local(child.tag) == tag]


def _text(element: ET.Element, tag: str) -> str | None:
    found = _children(element, tag)
    return None if not found else (found[0].text or "")


class _Language:
    """The text of one component's elements, parsed against its params."""

    def __init__(self, source: str, where: str, names: Sequence[str]):
        self.source, self.where = source, where
        self.symbols = {n: sp.Symbol(n) for n in names}

    def fail(self, element: str, message: str) -> ModelFileError:
        return ModelFileError(f"{self.where} {element}: {message}", (), self.source)

    def expression(self, text: str, element: str) -> sp.Expr:
        try:
            return parse_expression(text.replace("^", "**"), self.symbols)
        except ModelError as exc:
            raise self.fail(element, f"{text.strip()!r}: {exc.message}") from None

    def condition(self, text: str | None, element: str) -> tuple[Relation, ...]:
        relations: list[Relation] = []
        for part in conjuncts(text):
            if part.lower() in ("true", "false"):
                if part.lower() == "false":
                    relations.append(sp.false)
                continue
            pieces = _RELATION.split(part)
            if len(pieces) < 3 or len(pieces) % 2 == 0 or ":=" in pieces or "=" in pieces:
                raise self.fail(
                    element,
                    f"{part!r} is not a comparison (expected a <= b, chains such as "
                    "0 <= x <= 1, true or false; or and not are not read)",
                )
            sides = [self.expression(p, element) for p in pieces[0::2]]
            for left, op, right in zip(sides, pieces[1::2], sides[1:]):
                relations.append(_BUILD[op](left, right, evaluate=False))
        return tuple(relations)

    def equations(self, text: str | None, element: str, flow: bool) -> dict[str, sp.Expr]:
        """``{variable: value}`` of a flow (``x' == e``) or an assignment (also ``x := e``,
        ``x = e``)."""
        values: dict[str, sp.Expr] = {}
        for part in conjuncts(text):
            match = _FLOW.match(part) if flow else _ASSIGNMENT.match(part)
            if match is None:
                what = "x' == expression" if flow else "x' == e, x := e or x = e"
                inclusion = " (a differential inclusion, which cannot be simulated)" if flow else ""
                raise self.fail(element, f"{part!r}: expected {what}{inclusion}")
            name = match.group(1)
            if name not in self.symbols:
                raise self.fail(element, f"{part!r}: {name!r} is not a param of the component")
            if name in values:
                raise self.fail(element, f"{name!r} is given twice")
            values[name] = self.expression(match.group(2), element)
        return values


_RELATION = re.compile(r"(<=|>=|==|:=|<|>|=)")
_BUILD = {"<": sp.Lt, "<=": sp.Le, ">": sp.Gt, ">=": sp.Ge, "==": sp.Eq}
_FLOW = re.compile(r"([A-Za-z_][A-Za-z0-9_.]*)\s*'\s*==(?![=])(.*)\Z", re.S)
_ASSIGNMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_.]*)\s*(?:'\s*==|:=|=)(?![=<>])(.*)\Z", re.S)
_SPLIT = re.compile(r"&&?")


def conjuncts(text: str | None) -> list[str]:
    """The parts of a conjunction, split at ``&`` and ``&&`` outside parentheses; empty parts
    (no text) are dropped.

    >>> conjuncts("x <= 1 && (y > 0) & true")
    ['x <= 1', '(y > 0)', 'true']
    """
    if text is None:
        return []
    parts, depth, start = [], 0, 0
    i = 0
    while i < len(text):
        c = text[i]
        depth += (c == "(") - (c == ")")
        if c == "&" and depth == 0:
            parts.append(text[start:i])
            i += 2 if text[i + 1 : i + 2] == "&" else 1
            start = i
            continue
        i += 1
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _params(element: ET.Element, language_where: str, source: str) -> dict[str, Param]:
    params = {}
    for item in _children(element, "param"):
        name = item.get("name")
        kind = item.get("type", "real")
        if not name or kind not in ("real", "label", "int"):
            raise ModelFileError(
                f"{language_where} param {name!r}: expected a name and type real or label",
                (),
                source,
            )
        params[name] = Param(
            name,
            "label" if kind == "label" else "real",
            item.get("dynamics") == "const",
            item.get("local", "false") == "true",
        )
    return params


def _base(element: ET.Element, ident: str, source: str) -> BaseComponent:
    where = f"component {ident!r}"
    params = _params(element, where, source)
    reals = [p.name for p in params.values() if p.kind == "real"]
    language = _Language(source, where, reals)
    locations, names = {}, {}
    for item in _children(element, "location"):
        name = item.get("name") or f"loc{item.get('id')}"
        at = f"location {name!r}"
        text = _text(item, "flow")
        urgent = text is not None and text.strip().lower() == "false"
        flow = {} if urgent else language.equations(text, f"{at} flow", flow=True)
        for variable in flow:
            if params[variable].const:
                raise language.fail(f"{at} flow", f"{variable!r} is a constant")
        invariant = language.condition(_text(item, "invariant"), f"{at} invariant")
        locations[name] = Location(name, flow, invariant, urgent)
        names[item.get("id")] = name
    if not locations:
        raise ModelFileError(f"{where}: a base component needs a location", (), source)
    transitions = []
    for item in _children(element, "transition"):
        ends = [names.get(item.get(end)) for end in ("source", "target")]
        if ends[0] is None or ends[1] is None:
            raise ModelFileError(
                f"{where} transition {item.get('source')}->{item.get('target')}: a location "
                "id that does not exist",
                (),
                source,
            )
        label = (_text(item, "label") or "").strip() or None
        at = f"transition {ends[0]}->{ends[1]}" + (f" ({label})" if label else "")
        if label is not None and (label not in params or params[label].kind != "label"):
            raise language.fail(at, f"label {label!r} is not declared as a label param")
        guard = language.condition(_text(item, "guard"), f"{at} guard")
        reset = language.equations(_text(item, "assignment"), f"{at} assignment", flow=False)
        transitions.append(Transition(ends[0], ends[1], label, guard, reset))
    return BaseComponent(ident, params, locations, tuple(transitions))


def _network(element: ET.Element, ident: str, source: str) -> NetworkComponent:
    where = f"component {ident!r}"
    binds = []
    for item in _children(element, "bind"):
        component, name = item.get("component"), item.get("as")
        if not component:
            raise ModelFileError(f"{where} bind: expected a component attribute", (), source)
        maps = {}
        for entry in _children(item, "map"):
            key = entry.get("key")
            if not key:
                raise ModelFileError(f"{where} bind {name!r}: a map without a key", (), source)
            maps[key] = (entry.text or "").strip()
        binds.append(Bind(component, name or component, maps))
    return NetworkComponent(ident, _params(element, where, source), tuple(binds))


def read_document(text: str, source: str = "<string>") -> Document:
    """Read the text of a SpaceEx file.

    Parameters
    ----------
    text : str
        The XML.
    source : str, optional
        The file's name, for messages.

    Returns
    -------
    Document

    Raises
    ------
    ModelFileError
        If the XML is not well formed, has a document type declaration (refused: entities
        could expand without bound), is not an ``sspaceex`` document, or an element does not
        read; the message names the file and the element.
    """
    if "<!DOCTYPE" in text or "<!ENTITY" in text:
        raise ModelFileError(
            "a SpaceEx file with a document type declaration is refused", (), source
        )
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelFileError(f"not well-formed XML: {exc}", (), source) from None
    if _local(root.tag) != "sspaceex":
        raise ModelFileError(
            f"expected an <sspaceex> document, got <{_local(root.tag)}>", (), source
        )
    components: dict[str, BaseComponent | NetworkComponent] = {}
    for element in _children(root, "component"):
        ident = element.get("id")
        if not ident or ident in components:
            raise ModelFileError(f"component {ident!r}: expected a unique id attribute", (), source)
        is_network = bool(_children(element, "bind"))
        components[ident] = (
            _network(element, ident, source) if is_network else _base(element, ident, source)
        )
    if not components:
        raise ModelFileError("the SpaceEx file has no component", (), source)
    return Document(components, source)

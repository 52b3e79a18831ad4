"""Source of the compiled model functions of one automaton.

For a table of modes (their index is the ``m`` of the kernels), :func:`kernel_source` writes a
Python module that numba compiles:

* per mode ``k``: ``flow_k(t, x, p, s, out)`` (the frozen flow), ``event_values_k`` (the raw
  event functions: the guards of the mode's edges, then its discontinuity surfaces) and
  ``event_rates_k`` (their time derivatives along the flow, for the hidden-crossing check),
  each from the same sympy expressions as the scipy backend's kernels, with :func:`sympy.cse`
  (:func:`hybridrill.codegen.statements`);
* for the event loop (:mod:`hybridrill.compiled.loop`), per mode: ``sizes_k`` (the scales of
  the zero tolerances: of the guards, then of the surfaces), ``conditions_k`` (1 or 0 per
  edge), ``invariant_k`` (1 or 0, relaxed by the tolerance ``s[0]``) and ``jumps_k`` (the
  size of each surface's jump for the parameters, -1 where it depends on the state); and
  ``resets_e`` for each edge ``e`` with a reset, numbered by :func:`reset_numbers`;
* the dispatchers ``flow(m, ...)``, ``event_values(m, ...)``, ... (``resets(e, ...)``),
  compiled as C callbacks of the signature
  :data:`~hybridrill.compiled.integrator.MODEL_FUNCTION`: the kernels call them by their
  addresses, so that they are compiled once for every model.

The source is built only from validated sympy trees by sympy's printer, never from user text.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from ..codegen import Argument, statements
from ..compile import CompiledMode
from ..symbolic import t as TIME

__all__ = ["CALLBACKS", "kernel_source", "raw_functions", "reset_numbers"]

CALLBACKS = (
    "flow",
    "event_values",
    "event_rates",
    "sizes",
    "conditions",
    "invariant",
    "jumps",
    "resets",
)
"""The model functions of a kernel module, in the order of the kernels' address tuple."""

_JIT = 'numba.njit(cache=True, error_model="numpy")'
_CALLBACK = 'numba.cfunc(MODEL_FUNCTION, cache=True, error_model="numpy")'


def raw_functions(cm: CompiledMode) -> list:
    """The raw event functions of a mode, in kernel order: its guards, then its surfaces."""
    return [*cm.frozen_guards, *(surface.expr for surface in cm.surfaces)]


def reset_numbers(modes: Sequence[CompiledMode]) -> list[tuple[int, int]]:
    """``(mode, guard)`` of each edge with a reset: edge ``e`` of the kernels is entry ``e``."""
    return [(k, j) for k, cm in enumerate(modes) for j, reset in enumerate(cm.reset_exprs) if reset]


def _function(
    name: str, arguments: Sequence[Argument], exprs: Sequence, boolean: bool = False
) -> list[str]:
    """``def name(t, x, p, s, out)`` writing ``exprs`` into ``out`` (``boolean``: as 1.0 or
    0.0)."""
    lines = [f"@{_JIT}", f"def {name}(t, x, p, s, out):"]
    if not exprs:
        return [*lines, "    return", "", ""]
    body, values = statements(arguments, exprs)
    lines += [f"    {line}" for line in body]
    if boolean:
        values = [f"1.0 if {value} else 0.0" for value in values]
    lines += [f"    out[{i}] = {value}" for i, value in enumerate(values)]
    return [*lines, "", ""]


def _dispatcher(name: str, count: int) -> list[str]:
    lines = [f"@{_CALLBACK}", f"def {name}(m, t, x, p, s, out):"]
    for k in range(count):
        keyword = "if" if k == 0 else "elif"
        lines += [f"    {keyword} m == {k}:", f"        {name}_{k}(t, x, p, s, out)"]
    if not count:
        lines.append("    return")
    return [*lines, "", ""]


def _arguments(cm: CompiledMode, states, parameters) -> list[Argument]:
    return [
        Argument("t", TIME),
        Argument("x", states),
        Argument("p", parameters),
        Argument("s", cm.branches),
    ]


def _mode_functions(k: int, cm: CompiledMode, arguments: list[Argument]) -> list[str]:
    """The model functions of mode ``k``."""
    raw = raw_functions(cm)
    lines = _function(f"flow_{k}", arguments, cm.frozen_flow)
    lines += _function(f"event_values_{k}", arguments, raw)
    lines += _function(f"event_rates_{k}", arguments, [cm.rate(h) for h in raw])
    lines += _function(f"sizes_{k}", arguments, cm.size_exprs)
    conditions = [sp.true if g.edge.condition is None else g.edge.condition for g in cm.guards]
    lines += _function(f"conditions_{k}", arguments, conditions, boolean=True)
    if cm.relaxed_invariant is None:
        lines += _function(f"invariant_{k}", arguments, [])
    else:
        relaxed, tol = cm.relaxed_invariant
        with_tol = [*arguments[:3], Argument("s", [tol])]  # the tolerance comes as s[0]
        lines += _function(f"invariant_{k}", with_tol, [relaxed], boolean=True)
    jumps = cm.jump_exprs
    if jumps is None:
        jumps = [sp.Integer(-1)] * len(cm.surfaces)
    lines += _function(f"jumps_{k}", arguments, jumps)
    return lines


def kernel_source(modes: Sequence[CompiledMode], states, parameters) -> str:
    """The module of the model functions of ``modes`` (mode ``k`` is ``modes[k]``).

    Parameters
    ----------
    modes : sequence of CompiledMode
        Modes without sliding variants.
    states, parameters : sequence of sympy.Symbol
        The automaton's state and parameter symbols, in vector order.

    Returns
    -------
    str
        The source; its C callbacks (:data:`CALLBACKS`) are the model functions, and
        ``N_RAW`` the most raw event functions of a mode (at least 1).
    """
    lines = [
        '"""hybridrill model functions (generated; do not edit)."""',
        "import math",
        "",
        "import numba",
        "",
        "from hybridrill.compiled.integrator import MODEL_FUNCTION",
        "",
        f"N_RAW = {max([len(raw_functions(cm)) for cm in modes] + [1])}",
        "",
        "",
    ]
    for k, cm in enumerate(modes):
        lines += _mode_functions(k, cm, _arguments(cm, states, parameters))
    edges = reset_numbers(modes)
    for e, (k, j) in enumerate(edges):
        arguments = _arguments(modes[k], states, parameters)
        lines += _function(f"resets_{e}", arguments, modes[k].reset_exprs[j])
    for name in CALLBACKS:
        lines += _dispatcher(name, len(edges) if name == "resets" else len(modes))
    return "\n".join(lines) + "\n"

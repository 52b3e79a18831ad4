"""Source of the compiled model functions of one automaton.

For a table of modes (their index is the ``m`` of the kernels), :func:`kernel_source` writes a
Python module that numba compiles: eight C callbacks of the signature
:data:`~hybridrill.compiled.integrator.MODEL_FUNCTION`, ``f(m, t, x, p, s, out)``, each with
one branch per mode (``resets``: per edge with a reset, numbered by :func:`reset_numbers`):

* ``flow`` (the frozen flow), ``event_values`` (the raw event functions: the guards of the
  mode's edges, then its discontinuity surfaces) and ``event_rates`` (their time derivatives
  along the flow), for the integrator;
* ``sizes`` (the scales of the zero tolerances: of the guards, then of the surfaces),
  ``conditions`` (1 or 0 per edge), ``invariant`` (1 or 0, relaxed by the tolerance
  ``s[0]``), ``jumps`` (the size of each surface's jump for the parameters, -1 where it
  depends on the state) and ``resets``, for the event loop (:mod:`hybridrill.compiled.loop`).

Each branch is written from the same sympy expressions as the scipy backend's kernels, with
:func:`sympy.cse` (:func:`hybridrill.codegen.statements`, its names prefixed per branch). The
kernels call the callbacks by their addresses, so that they are compiled once for every model;
one function per callback, rather than one per mode and a dispatcher, halves numba's compile
time (3.0 s instead of 5.7 s for the paper's model).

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

_CALLBACK = 'numba.cfunc(MODEL_FUNCTION, cache=True, error_model="numpy")'


def raw_functions(cm: CompiledMode) -> list:
    """The raw event functions of a mode, in kernel order: its guards, then its surfaces."""
    return [*cm.frozen_guards, *(surface.expr for surface in cm.surfaces)]


def reset_numbers(modes: Sequence[CompiledMode]) -> list[tuple[int, int]]:
    """``(mode, guard)`` of each edge with a reset: edge ``e`` of the kernels is entry ``e``."""
    return [(k, j) for k, cm in enumerate(modes) for j, reset in enumerate(cm.reset_exprs) if reset]


def _branch(
    arguments: Sequence[Argument], exprs: Sequence, prefix: str, boolean: bool = False
) -> list[str]:
    """The lines (unindented) that write ``exprs`` into ``out`` (``boolean``: as 1.0 or 0.0),
    their local names starting with ``prefix``."""
    if not exprs:
        return ["return"]
    body, values = statements(arguments, exprs, prefix)
    if boolean:
        values = [f"1.0 if {value} else 0.0" for value in values]
    return [*body, *(f"out[{i}] = {value}" for i, value in enumerate(values)), "return"]


def _callback(name: str, branches: Sequence[list[str]]) -> list[str]:
    """``name(m, t, x, p, s, out)``: branch ``m`` of ``branches``, as a C callback."""
    lines = [f"@{_CALLBACK}", f"def {name}(m, t, x, p, s, out):"]
    for k, branch in enumerate(branches):
        lines.append(f"    {'if' if k == 0 else 'elif'} m == {k}:")
        lines += [f"        {line}" for line in branch]
    return [*lines, "    return", "", ""]


def _arguments(cm: CompiledMode, states, parameters) -> list[Argument]:
    return [
        Argument("t", TIME),
        Argument("x", states),
        Argument("p", parameters),
        Argument("s", cm.branches),
    ]


def _mode_functions(k: int, cm: CompiledMode, arguments: list[Argument]) -> dict[str, list[str]]:
    """The branches of mode ``k`` in each model function but ``resets``."""
    raw = raw_functions(cm)
    prefix = f"_m{k}"
    conditions = [sp.true if g.edge.condition is None else g.edge.condition for g in cm.guards]
    if cm.relaxed_invariant is None:
        invariant = ["return"]
    else:
        relaxed, tol = cm.relaxed_invariant
        with_tol = [*arguments[:3], Argument("s", [tol])]  # the tolerance comes as s[0]
        invariant = _branch(with_tol, [relaxed], prefix, boolean=True)
    jumps = cm.jump_exprs
    if jumps is None:
        jumps = [sp.Integer(-1)] * len(cm.surfaces)
    return {
        "flow": _branch(arguments, cm.frozen_flow, prefix),
        "event_values": _branch(arguments, raw, prefix),
        "event_rates": _branch(arguments, [cm.rate(h) for h in raw], prefix),
        "sizes": _branch(arguments, cm.size_exprs, prefix),
        "conditions": _branch(arguments, conditions, prefix, boolean=True),
        "invariant": invariant,
        "jumps": _branch(arguments, jumps, prefix),
    }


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
    branches: dict[str, list[list[str]]] = {name: [] for name in CALLBACKS}
    for k, cm in enumerate(modes):
        for name, branch in _mode_functions(k, cm, _arguments(cm, states, parameters)).items():
            branches[name].append(branch)
    for e, (k, j) in enumerate(reset_numbers(modes)):
        arguments = _arguments(modes[k], states, parameters)
        branches["resets"].append(_branch(arguments, modes[k].reset_exprs[j], f"_e{e}"))
    for name in CALLBACKS:
        lines += _callback(name, branches[name])
    return "\n".join(lines) + "\n"

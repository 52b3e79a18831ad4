"""Source of the compiled model functions of one automaton.

For a table of modes (their index is the ``m`` of the kernels), :func:`kernel_source` writes a
Python module that numba compiles:

* per mode ``k``: ``flow_k(t, x, p, s, out)`` (the frozen flow), ``event_values_k`` (the raw
  event functions: the guards of the mode's edges, then its discontinuity surfaces) and
  ``event_rates_k`` (their time derivatives along the flow, for the hidden-crossing check),
  each from the same sympy expressions as the scipy backend's kernels, with :func:`sympy.cse`
  (:func:`hybridrill.codegen.statements`);
* the dispatchers ``flow(m, ...)``, ``event_values(m, ...)``, ``event_rates(m, ...)``, compiled
  as C callbacks of the signature
  :data:`~hybridrill.compiled.integrator.MODEL_FUNCTION`: the integrator calls them by their
  addresses, so that it is compiled once for every model.

The source is built only from validated sympy trees by sympy's printer, never from user text.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..codegen import Argument, statements
from ..compile import CompiledMode
from ..symbolic import t as TIME

__all__ = ["kernel_source", "raw_functions"]

_JIT = 'numba.njit(cache=True, error_model="numpy")'
_CALLBACK = 'numba.cfunc(MODEL_FUNCTION, cache=True, error_model="numpy")'


def raw_functions(cm: CompiledMode) -> list:
    """The raw event functions of a mode, in kernel order: its guards, then its surfaces."""
    return [*cm.frozen_guards, *(surface.expr for surface in cm.surfaces)]


def _function(name: str, arguments: Sequence[Argument], exprs: Sequence) -> list[str]:
    """``def name(t, x, p, s, out)`` writing ``exprs`` into ``out``."""
    lines = [f"def {name}(t, x, p, s, out):"]
    if not exprs:
        return [*lines, "    return", ""]
    body, values = statements(arguments, exprs)
    lines += [f"    {line}" for line in body]
    lines += [f"    out[{i}] = {value}" for i, value in enumerate(values)]
    return [*lines, "", ""]


def _dispatcher(name: str, count: int) -> list[str]:
    lines = [f"def {name}(m, t, x, p, s, out):"]
    for k in range(count):
        keyword = "if" if k == 0 else "elif"
        lines += [f"    {keyword} m == {k}:", f"        {name}_{k}(t, x, p, s, out)"]
    return [*lines, "", ""]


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
        The source; its C callbacks ``flow``, ``event_values`` and ``event_rates`` are the
        model functions, and ``N_RAW`` the most raw event functions of a mode (at least 1).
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
        arguments = [
            Argument("t", TIME),
            Argument("x", states),
            Argument("p", parameters),
            Argument("s", cm.branches),
        ]
        raw = raw_functions(cm)
        lines += [f"@{_JIT}", *_function(f"flow_{k}", arguments, cm.frozen_flow)]
        lines += [f"@{_JIT}", *_function(f"event_values_{k}", arguments, raw)]
        rates = [cm.rate(h) for h in raw]
        lines += [f"@{_JIT}", *_function(f"event_rates_{k}", arguments, rates)]
    for name in ("flow", "event_values", "event_rates"):
        lines += [f"@{_CALLBACK}", *_dispatcher(name, len(modes))]
    return "\n".join(lines) + "\n"

"""The source of a definition's kernel: one C function, a branch per quantity and per mode.

:func:`kernel_source` writes a Python module for a :class:`~hybridrill.kernels.definition.
Definition`: the functions of the kernel ABI (:mod:`hybridrill.kernels.abi`), each branch
printed with :func:`sympy.cse` by :func:`hybridrill.symbolic.codegen.statements`, and
the definition's tables (modes, edges, surfaces) as constants, so that a kernel loaded from the
cache needs no symbolic work at all. The source is built only from validated sympy trees by
sympy's printer, never from user text.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import sympy as sp

from ..automaton import DIRECTIONS
from ..symbolic import t as TIME
from ..symbolic.codegen import Argument, statements
from . import abi
from .definition import Definition, ModeExpressions

__all__ = ["kernel_source"]

_DECORATOR = 'numba.cfunc(KERNEL_SIGNATURE, cache=True, error_model="numpy")'


def _branch(arguments: Sequence[Argument], exprs: Sequence, prefix: str, boolean=False):
    """Lines (unindented) that write ``exprs`` into ``out``; names start with ``prefix``."""
    if not exprs:
        return ["return"]
    body, values = statements(arguments, exprs, prefix)
    if boolean:
        values = [f"1.0 if {value} else 0.0" for value in values]
    return [*body, *(f"out[{i}] = {value}" for i, value in enumerate(values)), "return"]


def _arguments(d: Definition, mode: ModeExpressions) -> list[Argument]:
    return [
        Argument("t", TIME),
        Argument("x", d.x),
        Argument("xd", d.xd),
        Argument("xdd", d.xdd),
        Argument("u", d.u),
        Argument("ud", d.ud),
        Argument("udd", d.udd),
        Argument("p", d.p),
        Argument("s", mode.branches),
    ]


def _quantities(d: Definition, k: int, mode: ModeExpressions) -> dict[int, list[str]]:
    """The branch of mode ``k`` for each quantity but the resets and the invariant."""
    arguments = _arguments(d, mode)
    prefix = f"_m{k}"

    def branch(exprs, boolean=False):
        return _branch(arguments, exprs, prefix, boolean)

    def each(exprs):  # one output at a time: output j into out[0]
        lines: list[str] = []
        for j, expr in enumerate(exprs):
            lines.append(f"{'if' if not lines else 'elif'} j == {j}:")
            lines += [f"    {line}" for line in branch([expr])]
        return lines or ["return"]

    return {
        abi.OUTPUTS: each(mode.outputs),
        abi.FLOW: branch(mode.flow),
        abi.OUTPUT_RATES: each(mode.output_rates),
        abi.FLOW_RATES: branch(mode.flow_rates),
        abi.OUTPUT_RATES2: each(mode.output_rates2),
        abi.EVENTS: branch(mode.raw),
        abi.EVENT_RATES: branch(mode.raw_rates),
        abi.EVENT_RATES2: branch(mode.raw_rates2),
        abi.SIZES: branch(mode.sizes),
        abi.CONDITIONS: branch(mode.conditions, boolean=True),
        abi.JUMPS: branch(mode.jumps),
        abi.EXACT_OUTPUTS: each(mode.exact_outputs),
    }


def _invariant(d: Definition, k: int, mode: ModeExpressions) -> list[str]:
    if mode.invariant is None:
        return ["out[0] = 1.0", "return"]
    arguments = [*_arguments(d, mode), Argument("tol", d.tol)]
    return ["tol = out[0]", *_branch(arguments, [mode.invariant], f"_i{k}", boolean=True)]


def _resets(d: Definition, k: int, mode: ModeExpressions) -> list[str]:
    lines: list[str] = []
    arguments = _arguments(d, mode)
    for j, reset in enumerate(mode.resets):
        if reset is None:
            continue
        lines.append(f"{'if' if not lines else 'elif'} j == {j}:")
        lines += [f"    {line}" for line in _branch(arguments, list(reset), f"_r{k}_{j}")]
    return lines or ["return"]


def _indent(lines: list[str], depth: int) -> list[str]:
    return [" " * (4 * depth) + line for line in lines]


def kernel_source(d: Definition) -> str:
    """The module of the kernel of ``d`` (see the module docstring).

    Returns
    -------
    str
        The source: the C function ``kernel`` (a branch per quantity, and in it per mode), and
        the constants ``QUANTITIES``, ``KEY``, ``STATES``,
        ``PARAMETERS``, ``INPUTS``, ``OUTPUTS``, ``MODES`` (per mode: its number of edges and
        of surfaces, whether it has an invariant), ``EDGES`` (per mode, per edge: target mode,
        direction, priority, whether it has a reset, a condition and a guard, its
        synchronisation label (an index in ``SYNC``, -1 for none), its index among the
        automaton's edges), ``SURFACES`` (per mode, per surface: origin, dynamic, affine,
        coupled, local), ``SYNC`` and ``COPIES`` (per output, the state it is in every mode, as
        its index, or -1).
    """
    a = d.automaton
    names: list[Hashable] = list(a.modes)
    sync = sorted({e.sync for e in a.edges if e.sync is not None})
    edge_index = {id(e): i for i, e in enumerate(a.edges)}
    modes, edges, surfaces = [], [], []
    for mode in d.modes:
        modes.append((len(mode.edges), len(mode.surfaces), mode.invariant is not None))
        edges.append(
            tuple(
                (
                    names.index(e.target),
                    DIRECTIONS[e.direction],
                    e.priority,
                    int(bool(e.reset)),
                    int(e.condition is not None),
                    int(e.guard is not None),
                    -1 if e.sync is None else sync.index(e.sync),
                    edge_index[id(e)],
                )
                for e in mode.edges
            )
        )
        surfaces.append(
            tuple((s.origin, s.dynamic, s.affine, s.coupled, s.local) for s in mode.surface_info)
        )
    copies = tuple(_copy(d, o) for o in range(len(a.output_names)))
    lines = [
        f'"""hybridrill kernel of the definition {d.key} (generated; do not edit)."""',
        "import math",
        "",
        "import numba",
        "",
        "from hybridrill.kernels.abi import KERNEL_SIGNATURE",
        "",
        f"KEY = {d.key!r}",
        f"STATES = {tuple(a.states)!r}",
        f"PARAMETERS = {tuple(a.parameters)!r}",
        f"INPUTS = {tuple(a.inputs)!r}",
        f"OUTPUTS = {tuple(a.output_names)!r}",
        f"MODE_NAMES = {tuple(names)!r}",
        f"MODES = {tuple(modes)!r}",
        f"EDGES = {tuple(edges)!r}",
        f"SURFACES = {tuple(surfaces)!r}",
        f"SYNC = {tuple(sync)!r}",
        f"COPIES = {copies!r}",
        "",
        "",
    ]
    per_quantity: dict[int, list[tuple[int, list[str]]]] = {}
    for k, mode in enumerate(d.modes):
        quantities = _quantities(d, k, mode)
        quantities[abi.INVARIANT] = _invariant(d, k, mode)
        quantities[abi.RESET] = _resets(d, k, mode)
        for what, body in quantities.items():
            per_quantity.setdefault(what, []).append((k, body))
    lines += [
        "",
        "",
        f"@{_DECORATOR}",
        "def kernel(what, m, j, t, x, xd, xdd, u, ud, udd, p, s, out):",
    ]
    for q, what in enumerate(sorted(per_quantity)):
        lines.append(f"    {'if' if q == 0 else 'elif'} what == {what}:")
        for i, (k, body) in enumerate(per_quantity[what]):
            lines.append(f"        {'if' if i == 0 else 'elif'} m == {k}:")
            lines += _indent(body, 3)
        lines.append("        return")
    lines.append("    return")
    lines += ["", f"QUANTITIES = {tuple(sorted(per_quantity))!r}", ""]
    return "\n".join(lines)


def _copy(d: Definition, o: int) -> int:
    """The state that output ``o`` of ``d`` is in every mode (frozen and as written), as its
    index, or -1: the evaluator then copies it instead of calling the kernel."""
    first = d.modes[0].outputs[o] if d.modes else None
    if not (isinstance(first, sp.Symbol) and first in d.x):
        return -1
    if any(m.outputs[o] != first or m.exact_outputs[o] != first for m in d.modes):
        return -1
    return d.x.index(first)

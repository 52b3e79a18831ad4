"""The symbolic preparation of one component definition for its kernel.

A *definition* is the automaton of a component type (the automaton of a
:class:`~hybridrill.ports.Subsystem`, or a raw automaton, which is a component of its own).
Every instance of it in a composition runs the same kernel (:mod:`hybridrill.kernels.source`)
on its own slices of the state, input, parameter and branch vectors. For each mode,
:class:`Definition` derives from the expressions as the user wrote them:

* the **frozen** flow, outputs and guards, with every discontinuity (``sign``, ``Abs``,
  ``Min``, ...) replaced by a branch symbol, and the discontinuity **surfaces**
  (:func:`hybridrill.guards.surfaces.freeze`);
* their total time derivatives along the flow, first and second order, written in symbols for
  the derivatives of the state (``xd``, ``xdd``) and of the inputs (``ud``, ``udd``): the
  event loop evaluates them component by component, in the order of the port graph, so that
  the chain rule runs through the graph at run time and no product of modes is ever formed;
* the scales of the zero tolerances, the conditions, the relaxed invariant, the resets, and
  the size of each surface's jump where it depends on the parameters only;
* for each surface: whether it varies during a run, whether the mode's expressions are affine
  in its branch (so that the state may slide along it), and the branches it is multiplied by.

The work is done once per distinct definition: :func:`content_key` names a definition by its
content, and the kernel cache (:mod:`hybridrill.kernels.cache`) keeps what was made from it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from ..automaton import Edge, HybridAutomaton
from ..errors import ExpressionError
from ..guards.surfaces import Surface, freeze
from ..symbolic import magnitude, relax
from ..symbolic import t as TIME
from ..symbolic.budget import affine_in, expand_within, rate_size

__all__ = [
    "MAX_RATE_SIZE",
    "Definition",
    "ModeExpressions",
    "SurfaceInfo",
    "content_key",
    "too_deep",
]

MAX_RATE_SIZE = 50_000
"""The largest time derivative (first or second) of one expression, in nodes of its tree as
:func:`~hybridrill.symbolic.budget.rate_size` estimates them before differentiating: some 400
times the largest of the library's components (131, the second derivative of the bit's
guards); beyond it sympy would take minutes and gigabytes, so such an expression is refused at
its key (a product of 12 sines of the states passes in a second, one of 60 would take hours)."""


def content_key(automaton: HybridAutomaton) -> str:
    """A name for ``automaton`` as a definition: the hash of everything its kernel depends on
    (states, parameters, inputs and outputs by name and position, every mode's flow, outputs
    and invariant, every edge), not of its defaults. Two automata with the same key run the
    same kernel."""
    lines = [
        "states " + " ".join(automaton.states),
        "parameters " + " ".join(automaton.parameters),
        "inputs " + " ".join(automaton.inputs),
        "outputs " + " ".join(automaton.output_names),
    ]
    for mode in automaton.modes.values():
        lines.append(f"mode {mode.name}")
        lines += [f"  d {s} {sp.srepr(mode.flow[s])}" for s in automaton.states]
        lines += [f"  y {o} {sp.srepr(mode.outputs[o])}" for o in automaton.output_names]
        lines.append(f"  invariant {sp.srepr(mode.invariant)}")
    for edge in automaton.edges:
        lines.append(
            f"edge {edge.label} {edge.source} {edge.target} {sp.srepr(edge.guard)} "
            f"{edge.direction} {edge.priority} {sp.srepr(edge.condition)} {edge.sync}"
        )
        lines += [
            f"  reset {s} {sp.srepr(edge.reset[s])}" for s in automaton.states if s in edge.reset
        ]
    return hashlib.sha256("\n".join(lines).encode()).hexdigest()[:24]


@dataclass(frozen=True)
class SurfaceInfo:
    """What the event loop needs to know of one discontinuity surface of a mode.

    Attributes
    ----------
    origin : str
        The discontinuous term it comes from, for diagnoses (``"sign(omega)"``).
    dynamic : bool
        Whether it depends on time, the state or the inputs (else it is constant in a run and
        needs no event).
    affine : bool
        Whether the mode's flow and outputs are affine in its branch (then a state that the
        flow pushes onto it from both sides slides along it).
    coupled : int
        Bit ``k`` set: some expression multiplies this branch by the branch of surface ``k``.
    local : bool
        Whether it depends on the component's own state and time only, not on its inputs
        (then its rate needs only the component's own flow).
    """

    origin: str
    dynamic: bool
    affine: bool
    coupled: int
    local: bool


COUPLED_BITS = 63
"""The surfaces of a mode a coupling mask (:attr:`SurfaceInfo.coupled`, a signed 64-bit integer)
can name: a surface multiplied by the branch of a later one is taken as not affine (it does not
slide; the state stops with a diagnosis if it would)."""


class ModeExpressions:
    """The expressions of one mode of a definition, as its kernel evaluates them.

    Attributes
    ----------
    name : str
    edges : tuple of Edge
        The edges leaving the mode, in declaration order (index ``j`` of the kernel).
    surfaces : list of Surface
    branches : tuple of sympy.Dummy
        One branch symbol per surface: the entries of the instance's branch vector ``s``.
    flow, outputs, raw : list of sympy.Expr
        Frozen: the flow, the outputs, and the raw event functions (the guards of ``edges``,
        then the surfaces; an edge without a guard has the constant 0 there).
    flow_rates, output_rates, output_rates2, raw_rates, raw_rates2 : list of sympy.Expr
        Total time derivatives (see the module docstring).
    exact_outputs : list of sympy.Expr
        The outputs as written (not frozen), for signals sampled after a run.
    sizes : list of sympy.Expr
        The scales of the zero tolerances: of each guard as written, then of each surface.
    conditions : list of sympy.Basic
        The edges' conditions (``true`` without one).
    invariant : sympy.Basic or None
        The invariant relaxed by the tolerance symbol :attr:`Definition.tol`.
    resets : list of tuple of sympy.Expr or None
        The whole new local state of each edge, ``None`` for an edge without a reset.
    jumps : list of sympy.Expr
        Per surface, the size of its jump where it depends on the parameters only, else -1.
    surface_info : list of SurfaceInfo
    """

    def __init__(self, definition: Definition, name: str):
        a = definition.automaton
        mode = a.modes[name]
        self.name = name
        self._parameters = set(definition.p)
        self.edges: tuple[Edge, ...] = a.edges_from(name)
        flow = [mode.flow[s] for s in a.states]
        outputs = [mode.outputs[o] for o in a.output_names]
        guards = [sp.Integer(0) if e.guard is None else e.guard for e in self.edges]
        frozen, self.surfaces = freeze([*flow, *outputs, *guards])
        n_x, n_y = len(flow), len(outputs)
        self.flow = frozen[:n_x]
        self.outputs = frozen[n_x : n_x + n_y]
        guards_frozen = frozen[n_x + n_y :]
        self.branches = tuple(s.branch for s in self.surfaces)
        self.raw = [*guards_frozen, *(s.expr for s in self.surfaces)]
        d = definition
        where = _keys(a, name, self.edges, self.surfaces)
        self.flow_rates = d.rates(self.flow, where["flow"])
        self.output_rates = d.rates(self.outputs, where["outputs"])
        self.output_rates2 = d.rates(self.output_rates, where["outputs"], second=True)
        self.raw_rates = d.rates(self.raw, where["raw"])
        self.raw_rates2 = d.rates(self.raw_rates, where["raw"], second=True)
        self.exact_outputs = outputs
        self.sizes = [
            *(sp.Integer(0) if e.guard is None else magnitude(e.guard) for e in self.edges),
            *(magnitude(s.expr) for s in self.surfaces),
        ]
        self.conditions = [sp.true if e.condition is None else e.condition for e in self.edges]
        self.invariant = None if mode.invariant is None else relax(mode.invariant, d.tol)
        self.invariant_text = "" if mode.invariant is None else sp.sstr(mode.invariant)
        self.resets = [
            tuple(e.reset.get(s, a.symbols[s]) for s in a.states) if e.reset else None
            for e in self.edges
        ]
        self.jumps = self._jumps([*self.flow, *self.outputs, *guards_frozen])
        self.surface_info = self._surface_info(d)

    def _jumps(self, exprs: Sequence[sp.Expr]) -> list[sp.Expr]:
        """Per surface, the size of its jump: the sum over the flow, the outputs, the guards and
        the other surfaces ``e`` of ``|de/ds_i|`` where ``e`` is affine in the branch, else of
        ``|e(s_i = +1) - e(s_i = -1)|`` and ``|e(s_i = 0) - e(s_i = -1)|``; -1 where that
        depends on time, the state, the inputs or other branches (never inert)."""
        sizes = []
        for i, branch in enumerate(self.branches):
            others = [s.expr for k, s in enumerate(self.surfaces) if k != i]
            terms = []
            for e in [*exprs, *others]:
                if not e.has(branch):
                    continue
                if affine_in(e, branch):
                    terms.append(sp.diff(e, branch))  # (the jump is twice the slope)
                    continue
                low = e.subs(branch, -1)
                terms += [expand_within(e.subs(branch, k) - low) for k in (1, 0)]
            if any(term.free_symbols - self._parameters for term in terms):
                sizes.append(sp.Integer(-1))
            else:
                sizes.append(sp.Add(*(sp.Abs(term) for term in terms)))
        return sizes

    def _surface_info(self, d: Definition) -> list[SurfaceInfo]:
        varying = {TIME, *d.x, *d.u}
        smooth = [*self.flow, *self.outputs]
        info = []
        for i, (surface, branch) in enumerate(zip(self.surfaces, self.branches)):
            affine = True
            coupled = 0
            for e in smooth:
                if not e.has(branch):
                    continue
                if not affine_in(e, branch):
                    affine = False
                    continue
                slope = sp.diff(e, branch)
                for k, other in enumerate(self.branches):
                    if k != i and slope.has(other):
                        if k >= COUPLED_BITS:  # not in the mask: then it does not slide
                            affine = False
                        else:
                            coupled |= 1 << k
            dynamic = bool(surface.expr.free_symbols & varying)
            local = not surface.expr.free_symbols & set(d.u)
            info.append(SurfaceInfo(surface.origin, dynamic, affine, coupled, local))
        return info


def _keys(
    a: HybridAutomaton, mode: str, edges: Sequence[Edge], surfaces: Sequence[Surface]
) -> dict[str, list[tuple[tuple[str, ...], str]]]:
    """Where each expression of a mode is in the automaton, for messages: per list (``flow``,
    ``outputs``, ``raw``: the guards of ``edges``, then the surfaces), a key and what it is."""
    index = {id(e): i for i, e in enumerate(a.edges)}
    return {
        "flow": [(("modes", mode, "flow", s), "") for s in a.states],
        "outputs": [(("modes", mode, "outputs", o), "") for o in a.output_names],
        "raw": [
            *(((f"edges[{index[id(e)]}]", "guard"), "") for e in edges),
            *((("modes", mode), f"the surface of {_short(s.origin)}: ") for s in surfaces),
        ],
    }


def _short(text: str, most: int = 60) -> str:
    """``text`` cut to ``most`` characters for a message."""
    return text if len(text) <= most else text[: most - 3] + "..."


def _depth(expr: sp.Basic | None) -> int:
    """The depth of a sympy tree (without recursion: the tree may be deeper than the stack)."""
    deepest, stack = 0, [(expr, 1)] if expr is not None else []
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        stack.extend((arg, depth + 1) for arg in node.args)
    return deepest


def _expressions(automaton: HybridAutomaton):
    """Every expression of ``automaton`` with its key (``modes.slip.flow.w_b``,
    ``edges[1].guard``), as parts of a path."""
    for mode in automaton.modes.values():
        for kind, values in (("flow", mode.flow), ("outputs", mode.outputs)):
            for name, expr in values.items():
                yield ("modes", mode.name, kind, name), expr
        yield ("modes", mode.name, "invariant"), mode.invariant
    for i, edge in enumerate(automaton.edges):
        yield (f"edges[{i}]", "guard"), edge.guard
        yield (f"edges[{i}]", "condition"), edge.condition
        for name, expr in (edge.reset or {}).items():
            yield (f"edges[{i}]", "reset", name), expr


def too_deep(automaton: HybridAutomaton) -> ExpressionError:
    """The error for a definition whose symbolic preparation ran out of stack
    (:class:`RecursionError`): it names the most deeply nested expression of ``automaton``.

    Parameters
    ----------
    automaton : HybridAutomaton
        The definition whose preparation (derivatives, surfaces, code) failed.

    Returns
    -------
    ExpressionError
        At the key of that expression within the automaton (``modes.on.flow.T``,
        ``edges[0].guard``); the model file adds its name and ``automaton.``.
    """
    path, expr = max(_expressions(automaton), key=lambda item: _depth(item[1]))
    return ExpressionError(
        f"nested too deeply ({_depth(expr)} levels of sympy terms) for the symbolic work of a "
        f"run (derivatives, surfaces, code): Python's stack ran out; write it with fewer "
        f"nested calls",
        path,
    )


class Definition:
    """The symbolic preparation of a definition (see the module docstring).

    Parameters
    ----------
    automaton : HybridAutomaton
        The definition: a validated automaton, open (with inputs and outputs) or not.

    Attributes
    ----------
    automaton : HybridAutomaton
    key : str
        :func:`content_key` of the automaton.
    x, xd, xdd : tuple of sympy.Symbol
        The states and the symbols of their first and second time derivatives.
    u, ud, udd : tuple of sympy.Symbol
        The inputs and the symbols of their derivatives.
    p : tuple of sympy.Symbol
        The parameters.
    tol : sympy.Symbol
        The tolerance of the relaxed invariants.
    modes : list of ModeExpressions
        In declaration order (index ``m`` of the kernel).
    """

    def __init__(self, automaton: HybridAutomaton):
        self.automaton = automaton
        self.key = content_key(automaton)
        a = automaton
        self.x = tuple(a.symbols[s] for s in a.states)
        self.u = tuple(a.symbols[i] for i in a.inputs)
        self.p = tuple(a.symbols[p] for p in a.parameters)
        self.xd = tuple(sp.Dummy(f"d_{s}") for s in a.states)
        self.xdd = tuple(sp.Dummy(f"dd_{s}") for s in a.states)
        self.ud = tuple(sp.Dummy(f"d_{i}") for i in a.inputs)
        self.udd = tuple(sp.Dummy(f"dd_{i}") for i in a.inputs)
        self.tol = sp.Dummy("tol")
        self._next = {
            **dict(zip(self.x, self.xd)),
            **dict(zip(self.xd, self.xdd)),
            **dict(zip(self.u, self.ud)),
            **dict(zip(self.ud, self.udd)),
        }
        self.modes: list[ModeExpressions] = []
        self.modes = [ModeExpressions(self, name) for name in a.modes]

    def rates(
        self,
        exprs: Sequence[sp.Expr],
        where: Sequence[tuple[tuple[str, ...], str]],
        second: bool = False,
    ) -> list[sp.Expr]:
        """:meth:`rate` of each of ``exprs`` within the budget of the symbolic work.

        Parameters
        ----------
        exprs : sequence of sympy.Expr
        where : sequence of (path, str)
            For each, its key in the automaton and a phrase naming it there (a surface).
        second : bool
            See :meth:`rate`.

        Raises
        ------
        ExpressionError
            At an expression's key, if its derivative would be larger than
            :data:`MAX_RATE_SIZE` nodes (:func:`~hybridrill.symbolic.budget.rate_size`).
        """
        varying = {TIME, *self.x, *self.u, *((*self.xd, *self.ud) if second else ())}
        out = []
        for expr, (path, what) in zip(exprs, where):
            cap = 10 * MAX_RATE_SIZE
            size = rate_size(expr, varying, cap=cap)
            if size > MAX_RATE_SIZE:
                order = "second" if second else "first"
                some = "over" if size >= cap else "some"
                raise ExpressionError(
                    f"{what}its {order} time derivative would have {some} {size:,} nodes, more "
                    f"than the symbolic work's bound of {MAX_RATE_SIZE:,} "
                    "(hybridrill.kernels.definition.MAX_RATE_SIZE; a product of k factors has "
                    "derivatives of k^2 and k^3 terms); write it with fewer factors",
                    path,
                )
            out.append(self.rate(expr, second))
        return out

    def rate(self, expr: sp.Expr, second: bool = False) -> sp.Expr:
        """The total time derivative of ``expr`` with its branches constant: ``dexpr/dt`` plus
        the derivative by each state times its rate symbol and by each input times its rate
        symbol; with ``second``, also by each rate symbol times the second-order symbol (to
        differentiate a first derivative once more)."""
        total = sp.diff(expr, TIME)
        for symbol in expr.free_symbols:
            following = self._next.get(symbol)
            if following is None:
                continue
            if not second and (symbol in self.xd or symbol in self.ud):
                continue
            total += sp.diff(expr, symbol) * following
        return total

    @property
    def surfaces(self) -> list[list[Surface]]:
        """The surfaces of each mode."""
        return [m.surfaces for m in self.modes]

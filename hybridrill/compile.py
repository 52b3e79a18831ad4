"""Compilation: from a symbolic automaton to numeric callables, per mode, built once.

For each mode the compiler generates, with :func:`sympy.cse` and scalar :mod:`math` code
(:mod:`hybridrill.codegen`):

* one function for the whole (frozen) flow, ``flow(t, x, p, s) -> list``;
* one function per guard of the mode's edges and per discontinuity surface of its flow,
  ``g(t, x, p, s) -> float``, used as :func:`scipy.integrate.solve_ivp` events;
* one function per reset, ``reset(t, x, p) -> list`` (the whole new state);
* the magnitudes of the guards and surfaces (the sum of the absolute values of their terms, the
  scale of their zero tolerance), the invariant, and the outputs;
* lazily, the Lie derivatives ``dg/dt`` (and ``d2g/dt2``) along the flow of each guard and
  surface: the rate of a guard is used to find crossings hidden inside a step and the side a
  function on its surface moves to.

Here ``x`` is the state vector, ``p`` the parameter vector and ``s`` the branch vector of the
mode's discontinuity surfaces (see :mod:`hybridrill.guards.surfaces`). Modes are compiled on
first use, so a run compiles only the modes it reaches, and the compiled automaton is cached per
automaton object: :func:`compile_automaton` called twice returns the same object.
"""

from __future__ import annotations

import time
import types
import weakref
from collections.abc import Callable, Hashable
from dataclasses import dataclass

import sympy as sp

from .automaton import Automaton, Edge
from .codegen import Argument, generate
from .guards.surfaces import Surface, freeze
from .symbolic import t as TIME

__all__ = [
    "NotSlidable",
    "CompiledAutomaton",
    "CompiledMode",
    "CompiledGuard",
    "compile_automaton",
    "magnitude",
    "bind",
]

Numeric = Callable[..., object]


def bind(function: Numeric, *trailing: object) -> Numeric:
    """``function`` with its last arguments fixed to ``trailing``, at no cost per call.

    ``bind(flow, p, s)`` is a new function ``(t, x) -> flow(t, x, p, s)`` made by giving the
    generated function's trailing parameters default values, so that scipy calls the generated
    code directly, without a wrapper.
    """
    bound = types.FunctionType(
        function.__code__,
        function.__globals__,
        function.__name__,
        tuple(trailing),
        function.__closure__,
    )
    return bound


def magnitude(expr: sp.Expr) -> sp.Expr:
    """The scale of ``expr`` for zero tests: the sum of the absolute values of its terms."""
    terms = expr.args if isinstance(expr, sp.Add) else (expr,)
    return sp.Add(*(sp.Abs(term) for term in terms))


@dataclass(frozen=True)
class CompiledGuard:
    """A guard of a compiled mode.

    Attributes
    ----------
    edge : Edge
        The edge it belongs to.
    index : int
        Its position among the mode's edges (declaration order breaks priority ties).
    value : callable
        ``value(t, x, p, s)``: the guard function, with the mode's branches frozen.
    direction : int
        ``+1`` rising, ``-1`` falling, ``0`` either.
    reset : callable or None
        ``reset(t, x, p)``: the state after the reset; ``None`` when the reset is empty.
    condition : callable or None
        ``condition(t, x, p) -> bool``: the edge's condition; ``None`` when it has none.
    """

    edge: Edge
    index: int
    value: Numeric
    direction: int
    reset: Numeric | None
    condition: Numeric | None

    def enabled(self, t: float, x, p) -> bool:
        """Whether the edge's condition holds (always, without one)."""
        return self.condition is None or bool(self.condition(t, x, p))

    @property
    def priority(self) -> int:
        return self.edge.priority

    @property
    def target(self) -> Hashable:
        return self.edge.target


class CompiledMode:
    """The numeric form of one mode of an automaton (see the module docstring).

    Attributes
    ----------
    key : hashable
        The mode's key in its automaton.
    flow : callable
        ``flow(t, x, p, s) -> list``: the time derivative of the state.
    guards : list of CompiledGuard
        One per edge leaving the mode, in declaration order.
    outputs : callable
        ``outputs(t, x, p) -> list``: the automaton's outputs in this mode (see also
        :attr:`outputs_array`).
    surfaces : list of Surface
        The discontinuity surfaces of the flow and guards, inner first.
    surface_values : list of callable
        ``s_i(t, x, p, s)`` for each surface.
    dynamic : list of bool
        Whether each surface depends on time or the state (a surface of parameters only is
        constant during a run and needs no event).
    size_exprs, reset_exprs, jump_exprs, relaxed_invariant
        The expressions behind :attr:`guard_sizes` and :attr:`surface_magnitudes` (in that
        order), the guards' resets (``None`` for an empty one), :meth:`inert` (or ``None``)
        and the invariant (with its tolerance symbol, or ``None``): for the compiled backend's
        kernels (:mod:`hybridrill.compiled.source`).
    """

    def __init__(
        self,
        automaton: Automaton,
        key: Hashable,
        clock: CompiledAutomaton | None = None,
        sliding: frozenset[int] = frozenset(),
    ):
        self.key = key
        self._clock = clock
        mode = automaton.mode(key)
        edges = automaton.edges_from(key)
        self._x = automaton.state_symbols
        self._p = automaton.parameter_symbols
        flow = [mode.flow[s] for s in automaton.states]
        frozen, self.surfaces = freeze([*flow, *(e.guard for e in edges)])
        self._flow_frozen = frozen[: len(flow)]
        self._guards_frozen = frozen[len(flow) :]
        self._s = tuple(surface.branch for surface in self.surfaces)
        self.sliding = frozenset(sliding)
        self.slide_values: dict[int, Numeric] = {}
        if self.sliding:
            self._slide()
        self.flow: Numeric = self._kernel(self._flow_frozen, "flow")
        self.surface_values: list[Numeric] = [
            self._kernel(s.expr, f"surface{i}") for i, s in enumerate(self.surfaces)
        ]
        varying = {TIME, *self._x}
        self.dynamic: list[bool] = [
            bool(s.expr.free_symbols & varying) and i not in self.sliding
            for i, s in enumerate(self.surfaces)
        ]
        self.jump_exprs = self._jump_exprs()
        self._jumps = None
        if self.jump_exprs is not None:
            self._jumps = generate([Argument("p", self._p)], self.jump_exprs, "jumps")
        self.reset_exprs: list[tuple[sp.Expr, ...] | None] = []
        self._inert: dict[tuple, frozenset[int]] = {}
        self.guards: list[CompiledGuard] = [
            CompiledGuard(
                edge,
                i,
                self._kernel(g, f"guard{i}"),
                edge.sign,
                self._reset(automaton, edge),
                self._condition(edge, i),
            )
            for i, (edge, g) in enumerate(zip(edges, self._guards_frozen))
        ]
        self._outputs = [mode.outputs[o] for o in automaton.output_names]
        self.outputs: Numeric = self._kernel(self._outputs, "outputs", branches=False)
        self._outputs_array: Numeric | None = None
        # the scale of each guard's zero tolerance (of the guard as written), then the surfaces'
        self.size_exprs = (
            *(magnitude(e.guard) for e in edges),
            *(magnitude(s.expr) for s in self.surfaces),
        )
        self.guard_sizes: Numeric = self._kernel(
            self.size_exprs[: len(edges)], "guard_sizes", branches=False
        )
        self.surface_magnitudes: Numeric = self._kernel(
            self.size_exprs[len(edges) :], "surface_magnitudes"
        )
        self.invariant: Numeric | None = None
        self.relaxed_invariant: tuple[sp.Basic, sp.Symbol] | None = None
        self.invariant_text = ""
        if mode.invariant is not None:
            tol = sp.Symbol("tol")
            arguments = [*self._arguments(branches=False), Argument("tol", tol)]
            self.relaxed_invariant = (_relax(mode.invariant, tol), tol)
            self.invariant = generate(arguments, self.relaxed_invariant[0], "invariant")
            self.invariant_text = sp.sstr(mode.invariant)
        self._lie: dict[tuple[str, int, int], Numeric] = {}

    def _slide(self) -> None:
        """Replace the branches of the sliding surfaces by their equivalent values.

        On a surface ``s = 0`` that the flow pushes the state onto from both sides, the state
        slides along it (Filippov): the branch ``σ`` takes the value that keeps ``ds/dt = 0``.
        For flows affine in the branches (a Coulomb friction ``Tc*sign(w)``, say) that value is
        the solution of a linear system; it stays in ``(-1, 1)`` while the sliding lasts.

        Raises
        ------
        NotSlidable
            If the rates of the surfaces are not affine in their branches.
        """
        order = sorted(self.sliding)
        branches = [self._s[i] for i in order]
        rates = [sp.expand(self.rate(self.surfaces[i].expr)) for i in order]
        try:
            A, b = sp.linear_eq_to_matrix(rates, branches)
        except (sp.polys.polyerrors.PolynomialError, ValueError):
            raise NotSlidable from None
        if A.has(*branches) or b.has(*branches) or A.det() == 0:
            raise NotSlidable
        equivalent = dict(zip(branches, A.LUsolve(b)))
        self._flow_frozen = [e.xreplace(equivalent) for e in self._flow_frozen]
        self._guards_frozen = [e.xreplace(equivalent) for e in self._guards_frozen]
        self.surfaces = [
            s if i in self.sliding else Surface(s.expr.xreplace(equivalent), s.branch, s.origin)
            for i, s in enumerate(self.surfaces)
        ]
        for i, sigma in zip(order, branches):
            self.slide_values[i] = self._kernel(equivalent[sigma], f"slide{i}")

    def _jump_exprs(self) -> list[sp.Expr] | None:
        """For each surface whose jump does not depend on time, the states or other branches,
        the size of that jump (compiled as ``jumps(p) -> list``): the sum, over the flow, the
        guards and the other surfaces ``e``, of ``|de/ds_i|`` where ``e`` is affine in the
        branch, else of ``|e(s_i = +1) - e(s_i = -1)|`` and ``|e(s_i = 0) - e(s_i = -1)|``;
        ``-1`` for the others (never inert)."""
        exprs = [*self._flow_frozen, *self._guards_frozen]
        varying = {TIME, *self._x, *self._s}
        sizes = []
        for i, branch in enumerate(self._s):
            others = [s.expr for k, s in enumerate(self.surfaces) if k != i]
            terms = []
            for e in [*exprs, *others]:
                if not e.has(branch):
                    continue
                slope = sp.diff(e, branch)
                if e.is_polynomial(branch) and not slope.has(branch):  # affine in the branch
                    terms.append(slope)  # (the jump is twice the slope)
                    continue
                low = e.subs(branch, -1)
                terms += [sp.expand(e.subs(branch, 1) - low), sp.expand(e.subs(branch, 0) - low)]
            if any(term.free_symbols & varying for term in terms):
                sizes.append(sp.Integer(-1))
            else:
                sizes.append(sp.Add(*(sp.Abs(term) for term in terms)))
        if not sizes or all(size == -1 for size in sizes):
            return None
        return sizes

    def inert(self, p: tuple) -> frozenset[int]:
        """The surfaces that are no discontinuity for parameter values ``p``: the flow, the
        guards and the other surfaces take the same value on both sides (``Tc*sign(omega)``
        with ``Tc = 0``). Crossing one is no event. Cached per ``p``."""
        found = self._inert.get(p)
        if found is None:
            found = frozenset()
            if self._jumps is not None:
                found = frozenset(i for i, size in enumerate(self._jumps(p)) if size == 0)
            self._inert[p] = found
        return found

    def rate(self, h: sp.Expr) -> sp.Expr:
        """``dh/dt`` along the frozen flow."""
        return sp.diff(h, TIME) + sum(sp.diff(h, x) * f for x, f in zip(self._x, self._flow_frozen))

    @property
    def frozen_flow(self) -> tuple[sp.Expr, ...]:
        """The flow with the branches frozen (in state order), as the kernels evaluate it."""
        return tuple(self._flow_frozen)

    @property
    def frozen_guards(self) -> tuple[sp.Expr, ...]:
        """The guards with the branches frozen, one per edge, in declaration order."""
        return tuple(self._guards_frozen)

    @property
    def branches(self) -> tuple[sp.Symbol, ...]:
        """The branch symbols, one per surface: the entries of the branch vector ``s``."""
        return self._s

    @property
    def outputs_array(self) -> Numeric:
        """``outputs_array(t, X, p) -> list``: the outputs at many times at once (``t`` an
        array, ``X`` of shape ``(n_states, len(t))``); an entry may be a scalar (a constant
        output). Built on first use with :func:`sympy.lambdify` and NumPy."""
        if self._outputs_array is None:
            self._outputs_array = sp.lambdify(
                (TIME, list(self._x), list(self._p)), self._outputs, modules="numpy", cse=True
            )
        return self._outputs_array

    def _arguments(self, branches: bool = True) -> list[Argument]:
        """``(t, x, p, s)``, or ``(t, x, p)`` without the branch vector."""
        arguments = [
            Argument("t", TIME),
            Argument("x", self._x, array=True),
            Argument("p", self._p),
        ]
        return [*arguments, Argument("s", self._s)] if branches else arguments

    def _kernel(self, exprs, name: str, branches: bool = True) -> Numeric:
        return generate(self._arguments(branches), exprs, name)

    def _condition(self, edge: Edge, index: int) -> Numeric | None:
        if edge.condition is None:
            return None
        return self._kernel(edge.condition, f"condition{index}", branches=False)

    def _reset(self, automaton: Automaton, edge: Edge) -> Numeric | None:
        if not edge.reset:
            self.reset_exprs.append(None)
            return None
        new = tuple(edge.reset.get(s, automaton.symbols[s]) for s in automaton.states)
        self.reset_exprs.append(new)
        return self._kernel(new, "reset", branches=False)

    def lie_derivative(self, kind: str, index: int, order: int = 1) -> Numeric:
        """``d^order h/dt^order`` along the frozen flow, for guard (``kind="guard"``) or
        surface ``index``.

        Compiled on first request and cached.
        """
        key = (kind, index, order)
        if key not in self._lie:
            start = time.perf_counter()
            h = self._guards_frozen[index] if kind == "guard" else self.surfaces[index].expr
            for _ in range(order):
                h = self.rate(h)
            self._lie[key] = self._kernel(h, f"lie{order}_{kind}{index}")
            if self._clock is not None:
                self._clock.compile_seconds += time.perf_counter() - start
        return self._lie[key]


def _relax(cond: sp.Basic, tol: sp.Symbol) -> sp.Basic:
    """Turn every relation ``a < b`` of a condition into ``a - b < tol*(1 + |a| + |b|)``.

    Negations are pushed down to the relations first (``not a < b`` is ``a >= b``), so that
    the tolerance always relaxes the condition.
    """
    if isinstance(cond, sp.Not):
        return _relax(_negate(cond.args[0]), tol)
    if isinstance(cond, sp.core.relational.Relational):
        lhs, rhs = cond.lhs, cond.rhs
        slack = tol * (1 + magnitude(lhs) + magnitude(rhs))
        if isinstance(cond, (sp.StrictLessThan, sp.LessThan)):
            return sp.Le(lhs - rhs, slack)
        if isinstance(cond, (sp.StrictGreaterThan, sp.GreaterThan)):
            return sp.Ge(lhs - rhs, -slack)
        if isinstance(cond, sp.Ne):
            return sp.true  # within the tolerance of any point, some point differs
        return sp.Le(sp.Abs(lhs - rhs), slack)
    if isinstance(cond, (sp.And, sp.Or)):
        return cond.func(*(_relax(a, tol) for a in cond.args))
    return cond


def _negate(cond: sp.Basic) -> sp.Basic:
    """``not cond`` with the negation pushed down to the relations (De Morgan)."""
    if isinstance(cond, sp.Not):
        return cond.args[0]
    if isinstance(cond, sp.core.relational.Relational):
        return cond.negated
    if isinstance(cond, sp.And):
        return sp.Or(*(_negate(a) for a in cond.args))
    if isinstance(cond, sp.Or):
        return sp.And(*(_negate(a) for a in cond.args))
    return sp.Not(cond)


class NotSlidable(Exception):
    """The flow cannot slide along its surfaces (its rates are not affine in the branches)."""


class CompiledAutomaton:
    """The compiled form of an automaton: its modes, compiled on first use.

    Use :func:`compile_automaton` to get one; it is cached per automaton.

    Attributes
    ----------
    automaton : Automaton
    compile_seconds : float
        Total wall time spent compiling modes so far.
    """

    def __init__(self, automaton: Automaton):
        self.automaton = automaton
        self.compile_seconds = 0.0
        self._modes: dict[Hashable, CompiledMode] = {}

    def mode(self, key: Hashable, sliding: frozenset[int] = frozenset()) -> CompiledMode:
        """The compiled mode ``key`` (compiled now if this is its first use); with
        ``sliding``, its variant sliding along those surfaces (see :meth:`CompiledMode._slide`).

        Raises
        ------
        NotSlidable
            For a sliding variant of a flow that is not affine in the branches.
        """
        compiled = self._modes.get((key, sliding))
        if compiled is None:
            start = time.perf_counter()
            try:
                compiled = CompiledMode(self.automaton, key, self, sliding)
            finally:
                self.compile_seconds += time.perf_counter() - start
            self._modes[(key, sliding)] = compiled
        return compiled

    @property
    def compiled_modes(self) -> tuple[Hashable, ...]:
        """The keys of the modes compiled so far."""
        return tuple(dict.fromkeys(key for key, _ in self._modes))


_CACHE: weakref.WeakKeyDictionary[Automaton, CompiledAutomaton] = weakref.WeakKeyDictionary()


def compile_automaton(automaton: Automaton) -> CompiledAutomaton:
    """Return the compiled form of ``automaton``, building it on the first call.

    Parameters
    ----------
    automaton : Automaton

    Returns
    -------
    CompiledAutomaton
        The same object for every call with the same automaton.
    """
    compiled = _CACHE.get(automaton)
    if compiled is None:
        compiled = _CACHE[automaton] = CompiledAutomaton(automaton)
    return compiled

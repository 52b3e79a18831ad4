"""Evaluating an automaton from its sympy expressions, independently of the compiler, and the
bit's friction at single states."""

from __future__ import annotations

import weakref
from collections.abc import Callable, Hashable, Mapping, Sequence

import sympy as sp
from sympy.core.relational import Relational

from ..automaton import Automaton, HybridAutomaton
from ..modes.friction import SlipLaw
from ..symbolic import negate
from .models import bit_automaton, slip_law, static_torque


# -- evaluating an automaton from its expressions ----------------------------------------------
def _magnitude(expr: sp.Expr) -> sp.Expr:
    terms = expr.args if isinstance(expr, sp.Add) else (expr,)
    return sp.Add(*(sp.Abs(term) for term in terms))


class ModeEvaluator:
    """Numeric values of an automaton's modes and edges, from its sympy expressions.

    Independent of hybridrill's compiler (expressions are turned into functions with
    :func:`sympy.lambdify` and :mod:`math`; only the pushing down of negations is the
    compiler's), so that tests can check the compiled, simulated model against the model as
    written.

    Parameters
    ----------
    automaton : Automaton
        A :class:`~hybridrill.HybridAutomaton` (possibly open: its inputs are then values too)
        or a flat automaton of a port graph.

    Notes
    -----
    ``values`` arguments map names (``t``, states, parameters, inputs) to numbers; a missing
    ``t`` is 0, a missing parameter takes its default, a missing state its initial value.
    Conditions are evaluated exactly with ``tol=0``; with ``tol > 0`` every relation ``a < b``
    is relaxed to ``a - b <= tol*(1 + m(a) + m(b))`` (``m`` the sum of the absolute values of
    the top-level terms), after pushing negations down, as the simulator does.
    """

    def __init__(self, automaton: Automaton):
        self.automaton = automaton
        self.names = ("t", *automaton.states, *automaton.parameters, *automaton.inputs)
        self._symbols = [automaton.symbols[n] for n in self.names]
        self._functions: dict[sp.Basic, Callable] = {}
        self._conditions: dict[sp.Basic, Callable] = {}
        self._defaults = {"t": 0.0, **automaton.initial_state, **automaton.parameters}

    # -- arguments -----------------------------------------------------------------------------
    def arguments(self, values: Mapping[str, float]) -> tuple[float, ...]:
        """The argument vector of the generated functions, from ``values``."""
        merged = {**self._defaults, **values}
        try:
            return tuple(float(merged[n]) for n in self.names)
        except KeyError as missing:
            raise KeyError(f"no value for {missing}; needed: {', '.join(self.names)}") from None

    def state_values(self, t: float, x: Sequence[float], parameters: Mapping[str, float]) -> dict:
        """``values`` for time ``t``, state vector ``x`` and ``parameters``."""
        return {"t": t, **dict(zip(self.automaton.states, map(float, x))), **parameters}

    def function(self, expr: sp.Basic) -> Callable[..., float]:
        """``expr`` as a function of the argument vector (cached)."""
        expr = sp.sympify(expr)
        if expr not in self._functions:
            self._functions[expr] = sp.lambdify(self._symbols, expr, modules="math")
        return self._functions[expr]

    def value(self, expr: sp.Basic, values: Mapping[str, float]) -> float:
        """The value of ``expr`` at ``values``."""
        return float(self.function(expr)(*self.arguments(values)))

    def holds(self, condition: sp.Basic | None, values: Mapping[str, float], tol: float = 0.0):
        """Whether ``condition`` holds at ``values`` (exactly, or relaxed by ``tol``);
        ``None`` holds everywhere."""
        if condition is None:
            return True
        if condition not in self._conditions:
            self._conditions[condition] = self._compile(condition)
        return bool(self._conditions[condition](self.arguments(values), tol))

    def _compile(self, cond: sp.Basic) -> Callable[[tuple, float], bool]:
        if cond is sp.true:
            return lambda args, tol: True
        if cond is sp.false:
            return lambda args, tol: False
        if isinstance(cond, sp.Not):
            return self._compile(negate(cond.args[0]))
        if isinstance(cond, (sp.And, sp.Or)):
            parts = [self._compile(a) for a in cond.args]
            combine = all if isinstance(cond, sp.And) else any
            return lambda args, tol: combine(part(args, tol) for part in parts)
        if isinstance(cond, Relational):
            lhs, rhs = self.function(cond.lhs), self.function(cond.rhs)
            size = self.function(_magnitude(cond.lhs) + _magnitude(cond.rhs))
            exact = {
                sp.StrictLessThan: lambda a, b: a < b,
                sp.LessThan: lambda a, b: a <= b,
                sp.StrictGreaterThan: lambda a, b: a > b,
                sp.GreaterThan: lambda a, b: a >= b,
            }
            below = isinstance(cond, (sp.StrictLessThan, sp.LessThan))
            compare = exact.get(type(cond))
            if compare is None:
                raise ValueError(f"relation {cond} is not supported")

            def relation(args, tol):
                a, b = float(lhs(*args)), float(rhs(*args))
                if tol == 0.0:
                    return compare(a, b)
                slack = tol * (1.0 + float(size(*args)))
                return a - b <= slack if below else a - b >= -slack

            return relation
        raise ValueError(f"cannot evaluate the condition {cond}")

    # -- modes and edges -----------------------------------------------------------------------
    def flow(self, mode: Hashable, values: Mapping[str, float]) -> dict[str, float]:
        """The flow of ``mode`` at ``values``, ``{state: derivative}``."""
        m = self.automaton.mode(mode)
        return {s: self.value(e, values) for s, e in m.flow.items()}

    def outputs(self, mode: Hashable, values: Mapping[str, float]) -> dict[str, float]:
        """The outputs of ``mode`` at ``values``."""
        m = self.automaton.mode(mode)
        return {o: self.value(e, values) for o, e in m.outputs.items()}

    def invariant(self, mode: Hashable, values: Mapping[str, float], tol: float = 0.0) -> bool:
        """Whether the invariant of ``mode`` holds at ``values``."""
        return self.holds(self.automaton.mode(mode).invariant, values, tol)

    def edge(self, mode: Hashable, label: str):
        """The edge labelled ``label`` that leaves ``mode``."""
        for edge in self.automaton.edges_from(mode):
            if edge.label == label:
                return edge
        known = ", ".join(e.label for e in self.automaton.edges_from(mode))
        raise KeyError(f"mode {mode!r} has no edge {label!r}; its edges: {known}")

    def reset(self, edge, values: Mapping[str, float]) -> dict[str, float]:
        """``values`` with the states named in ``edge.reset`` replaced (evaluated at the values
        before the reset)."""
        new = {s: self.value(e, values) for s, e in edge.reset.items()}
        return {**values, **new}


_EVALUATORS: weakref.WeakKeyDictionary[Automaton, ModeEvaluator] = weakref.WeakKeyDictionary()


def evaluator(automaton: Automaton) -> ModeEvaluator:
    """The :class:`ModeEvaluator` of ``automaton`` (one per automaton, cached)."""
    found = _EVALUATORS.get(automaton)
    if found is None:
        found = _EVALUATORS[automaton] = ModeEvaluator(automaton)
    return found


# -- the bit's friction at single states -------------------------------------------------------
def karnopp_mode(speed: float, applied: float, static: float, band: float) -> str:
    """The Karnopp mode of eq. (3) (the table of :mod:`hybridrill.modes.friction`), written
    out independently of the automaton: ``slip`` if ``|speed| >= band``, else ``stick`` if
    ``|applied| <= static``, else ``transition``.

    Examples
    --------
    >>> karnopp_mode(0.0, 5.0, 8.0, 1e-6), karnopp_mode(0.0, -9.0, 8.0, 1e-6)
    ('stick', 'transition')
    >>> from hybridrill.testing import FrictionModel, check_karnopp
    >>> model = FrictionModel("stribeck")
    >>> values = {"Jb": 0.0318, "cb": 0.03, "Dv": 1e-6, "Rb": 10.0, "mu_sb": 0.8,
    ...           "mu_cb": 0.5, "gamma_b": 0.9, "phi": 0.0, "omega": 0.0, "string": 9.0,
    ...           "absorber": 0.0, "wob": 1.0}
    >>> model.mode(values), model.friction("transition", values)
    ('transition', 8.0)
    >>> check_karnopp(model, values)  # raises AssertionError if a property fails
    """
    if abs(speed) >= band:
        return "slip"
    return "stick" if abs(applied) <= static else "transition"


class FrictionModel:
    """A bit with Karnopp friction, evaluated at single states (for friction-law tests).

    Parameters
    ----------
    law : str or SlipLaw
        The slip law; the automaton is :func:`bit_automaton` ``(law)``.
    automaton : HybridAutomaton, optional
        A bit automaton of the same structure (modes ``stick``, ``transition``, ``slip``;
        state ``omega``; inputs ``string``, ``absorber``, ``wob``; output ``T_f``) to use
        instead.

    Notes
    -----
    ``values`` arguments are :func:`bit_states` merged with :func:`bit_parameters`.
    """

    def __init__(self, law: str | SlipLaw = "stribeck", automaton: HybridAutomaton | None = None):
        self.law = slip_law(law)
        self.automaton = automaton if automaton is not None else bit_automaton(law)
        self.evaluator = ModeEvaluator(self.automaton)

    def applied(self, values: Mapping[str, float]) -> float:
        """``Te = string + absorber - cb*omega``."""
        return values["string"] + values["absorber"] - values["cb"] * values["omega"]

    def static(self, values: Mapping[str, float]) -> float:
        """The static torque ``Ts`` of the law at ``values["wob"]``."""
        return static_torque(self.law, values, values["wob"])

    def friction(self, mode: str, values: Mapping[str, float]) -> float:
        """The friction torque ``T_f`` of ``mode`` at ``values``."""
        return self.evaluator.value(self.automaton.mode(mode).outputs["T_f"], values)

    def acceleration(self, mode: str, values: Mapping[str, float]) -> float:
        """``omega'`` in ``mode`` at ``values``."""
        return self.evaluator.value(self.automaton.mode(mode).flow["omega"], values)

    def modes_holding(self, values: Mapping[str, float], tol: float = 0.0) -> list[str]:
        """The modes whose invariant holds at ``values``."""
        return [m for m in self.automaton.modes if self.evaluator.invariant(m, values, tol)]

    def expected_mode(self, values: Mapping[str, float]) -> str:
        """:func:`karnopp_mode` at ``values``."""
        return karnopp_mode(
            values["omega"], self.applied(values), self.static(values), values["Dv"]
        )

    def mode(self, values: Mapping[str, float]) -> str:
        """The one mode whose invariant holds at ``values`` (see
        :func:`check_mode_selection`)."""
        from .checks import check_mode_selection  # checks import this module

        check_mode_selection(self, values)
        return self.modes_holding(values)[0]

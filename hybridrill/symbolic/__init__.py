"""The symbolic vocabulary shared by automata, the compiler and the parsers.

* :data:`t`, the time symbol;
* :data:`SUPPORTED_FUNCTIONS`, the sympy functions a flow, guard, reset or invariant may use;
* :func:`to_expr` / :func:`to_condition`, which turn user input (a number, a sympy object, or a
  string parsed safely) into sympy;
* :func:`check_expression`, which checks that an expression uses only known symbols and
  supported functions, naming the offender.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.logic.boolalg import Boolean, BooleanAtom

from ..errors import ModelError
from .expressions import parse_condition, parse_expression

__all__ = [
    "t",
    "SUPPORTED_FUNCTIONS",
    "to_expr",
    "to_condition",
    "check_expression",
    "canonical_symbols",
    "condition_text",
    "magnitude",
    "relax",
    "negate",
]

t = sp.Symbol("t")
"""The time symbol used in flows, guards and resets."""

SUPPORTED_FUNCTIONS: tuple[type, ...] = (
    sp.sin,
    sp.cos,
    sp.tan,
    sp.asin,
    sp.acos,
    sp.atan,
    sp.atan2,
    sp.sinh,
    sp.cosh,
    sp.tanh,
    sp.exp,
    sp.log,
    sp.Abs,
    sp.sign,
    sp.Heaviside,
    sp.Min,
    sp.Max,
    sp.Piecewise,
)
"""The sympy functions that hybridrill compiles; the discontinuous ones (``Abs``, ``sign``,
``Heaviside``, ``Min``, ``Max``, ``Piecewise``) become zero-crossing surfaces."""


def to_expr(value: object, path: Sequence[str] = ()) -> sp.Expr:
    """Turn a number, a sympy expression or an expression string into a sympy expression.

    Strings are parsed by :func:`hybridrill.symbolic.expressions.parse_expression` (never by
    :func:`eval` or :func:`sympy.sympify`).

    Raises
    ------
    ModelError
        If ``value`` is of another type, not finite, or a string that does not parse.
    """
    if isinstance(value, str):
        return parse_expression(value, path=path)
    if isinstance(value, bool):
        raise ModelError(f"expected an expression or a number, got {value!r}", path)
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise ModelError(f"expected a finite number, got {value!r}", path)
        return sp.Integer(value) if isinstance(value, int) else sp.Float(value)
    if isinstance(value, sp.Expr):
        return value
    if isinstance(value, sp.Basic) and isinstance(value, Boolean):
        raise ModelError("expected an expression, got a condition", path)
    raise ModelError(f"expected an expression, got {type(value).__name__}", path)


def to_condition(value: object, path: Sequence[str] = ()) -> sp.Basic:
    """Turn a sympy boolean or a condition string into a sympy boolean (see :func:`to_expr`)."""
    if isinstance(value, str):
        return parse_condition(value, path=path)
    if isinstance(value, (bool, BooleanAtom)):
        return sp.true if value else sp.false
    if isinstance(value, Boolean):
        return value
    raise ModelError(f"expected a condition, got {type(value).__name__}", path)


def canonical_symbols(expr: sp.Basic, symbols: Mapping[str, sp.Symbol]) -> sp.Basic:
    """Replace every symbol whose name is in ``symbols`` by the canonical symbol of that name.

    Users may build expressions with symbols that carry assumptions (``Symbol("x", real=True)``);
    hybridrill identifies symbols by name.
    """
    replace = {
        s: symbols[s.name]
        for s in expr.free_symbols
        if isinstance(s, sp.Symbol) and s.name in symbols and s is not symbols[s.name]
    }
    return expr.xreplace(replace) if replace else expr


def check_expression(
    expr: sp.Basic,
    known: Iterable[str],
    path: Sequence[str],
    *,
    condition: bool = False,
) -> None:
    """Check that ``expr`` uses only ``known`` symbols and supported functions.

    Parameters
    ----------
    expr : sympy.Basic
        The expression (or condition, with ``condition=True``).
    known : iterable of str
        The names it may use.
    path : sequence of str
        Where it is, for the error message.

    Raises
    ------
    ModelError
        Naming the unknown symbol or the unsupported function.
    """
    known = set(known)
    if condition:
        if not isinstance(expr, Boolean):
            raise ModelError("expected a condition (e.g. 'x < 1')", path)
    elif not isinstance(expr, sp.Expr):
        raise ModelError("expected an expression, got a condition", path)
    unknown = sorted(s.name for s in expr.free_symbols if s.name not in known)
    if unknown:
        names = ", ".join(repr(u) for u in unknown)
        allowed = ", ".join(sorted(known))
        raise ModelError(f"unknown symbol(s) {names}; known symbols: {allowed}", path)
    for node in sp.preorder_traversal(expr):
        if isinstance(node, AppliedUndef):
            raise ModelError(f"undefined function {node.func.__name__!r}", path)
        if isinstance(node, sp.Function) and not isinstance(node, SUPPORTED_FUNCTIONS):
            raise ModelError(f"function {node.func.__name__!r} is not supported", path)
        if isinstance(node, (sp.Derivative, sp.Integral)):
            raise ModelError(f"{type(node).__name__} is not supported in a model", path)
    if expr.has(sp.zoo, sp.oo, -sp.oo, sp.nan, sp.I):
        raise ModelError("the expression is not finite and real", path)


def condition_text(condition: sp.Basic) -> str:
    """A condition as text for messages: ``0 < mu_cb and mu_cb < mu_sb``."""
    if isinstance(condition, sp.And):
        return " and ".join(condition_text(a) for a in condition.args)
    if isinstance(condition, sp.Or):
        return " or ".join(f"({condition_text(a)})" for a in condition.args)
    return sp.sstr(condition)


def magnitude(expr: sp.Expr) -> sp.Expr:
    """The scale of ``expr`` for zero tests: the sum of the absolute values of its terms."""
    terms = expr.args if isinstance(expr, sp.Add) else (expr,)
    return sp.Add(*(sp.Abs(term) for term in terms))


def relax(cond: sp.Basic, tol: sp.Symbol) -> sp.Basic:
    """Turn every relation ``a < b`` of a condition into ``a - b <= tol*(1 + |a| + |b|)``.

    Negations are pushed down to the relations first (``not a < b`` is ``a >= b``), so that
    the tolerance always relaxes the condition.
    """
    if isinstance(cond, sp.Not):
        return relax(negate(cond.args[0]), tol)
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
        return cond.func(*(relax(a, tol) for a in cond.args))
    return cond


def negate(cond: sp.Basic) -> sp.Basic:
    """``not cond`` with the negation pushed down to the relations (De Morgan)."""
    if isinstance(cond, sp.Not):
        return cond.args[0]
    if isinstance(cond, sp.core.relational.Relational):
        return cond.negated
    if isinstance(cond, sp.And):
        return sp.Or(*(negate(a) for a in cond.args))
    if isinstance(cond, sp.Or):
        return sp.And(*(negate(a) for a in cond.args))
    return sp.Not(cond)

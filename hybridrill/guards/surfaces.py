"""Discontinuity discovery: every kink or jump in a flow becomes a surface of its own.

An integrator must never step silently across a discontinuity of its right-hand side. So before
a mode is compiled, :func:`freeze` finds every discontinuous function in the mode's flow and
guards (``sign``, ``Abs``, ``Heaviside``, ``Min``/``Max`` and the relations inside
``Piecewise``) and replaces it by a smooth expression of a **branch symbol** ``σ``:

=======================  ================================  =====================
original                 surface ``s`` (kink at ``s = 0``)  frozen form
=======================  ================================  =====================
``sign(a)``              ``a``                              ``σ``
``Abs(a)``               ``a``                              ``σ*a``
``Heaviside(a)``         ``a``                              ``(1 + σ)/2``
``Max(a, b)``            ``a - b``                          ``(1+σ)/2*a + (1-σ)/2*b``
``Min(a, b)``            ``a - b``                          ``(1-σ)/2*a + (1+σ)/2*b``
``a < b`` (in Piecewise)  ``a - b``                          ``σ < 0``
=======================  ================================  =====================

During an integration segment every ``σ`` is a constant (``+1`` or ``-1``: the side of its
surface the state is on), so the right-hand side is smooth; each surface is a terminal event of
the segment, and at a crossing the simulator flips that ``σ`` and restarts. On the surface itself
(``σ = 0``) every frozen form takes the value the original function takes there.

Surfaces are listed inner first, so a surface may itself contain the branch symbols of surfaces
before it (``sign(x - Abs(y))``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
from sympy.core.relational import Relational

from ..errors import ModelError

__all__ = ["Surface", "freeze"]


@dataclass(frozen=True, eq=False)
class Surface:
    """A discontinuity surface ``expr = 0`` of a mode's right-hand side.

    Attributes
    ----------
    expr : sympy.Expr
        The surface function ``s``; it may contain the branch symbols of earlier surfaces.
    branch : sympy.Dummy
        The branch symbol ``σ`` standing for ``sign(s)`` in the frozen expressions.
    origin : str
        The discontinuous term the surface comes from, for diagnoses (``"sign(w_b)"``).
    """

    expr: sp.Expr
    branch: sp.Dummy
    origin: str


class _Freezer:
    def __init__(self) -> None:
        self.surfaces: list[Surface] = []
        self._by_expr: dict[sp.Expr, sp.Expr] = {}

    def branch(self, s: sp.Expr, origin: sp.Basic) -> sp.Expr:
        """The branch symbol of surface ``s`` (reused for ``s`` and ``-s``)."""
        if s in self._by_expr:
            return self._by_expr[s]
        if -s in self._by_expr:
            return -self._by_expr[-s]
        sigma = sp.Dummy(f"sigma{len(self.surfaces)}")
        self.surfaces.append(Surface(s, sigma, sp.sstr(origin)))
        self._by_expr[s] = sigma
        return sigma

    def rewrite(self, expr: sp.Basic) -> sp.Basic:
        if expr.is_Atom:
            return expr
        if isinstance(expr, sp.Piecewise):
            pieces = [(self.rewrite(e), self.condition(c)) for e, c in expr.args]
            return sp.Piecewise(*pieces)
        args = [self.rewrite(a) for a in expr.args]
        if isinstance(expr, sp.sign):
            return self.branch(args[0], expr)
        if isinstance(expr, sp.Abs):
            return self.branch(args[0], expr) * args[0]
        if isinstance(expr, sp.Heaviside):
            return (1 + self.branch(args[0], expr)) / 2
        if isinstance(expr, (sp.Max, sp.Min)):
            return self.extremum(expr, args)
        return expr.func(*args)

    def extremum(self, expr: sp.Basic, args: Sequence[sp.Expr]) -> sp.Expr:
        larger = isinstance(expr, sp.Max)
        value = args[0]
        for other in args[1:]:
            sigma = self.branch(value - other, expr)
            first, second = (1 + sigma) / 2, (1 - sigma) / 2
            value = first * value + second * other if larger else second * value + first * other
        return value

    def condition(self, cond: sp.Basic) -> sp.Basic:
        if isinstance(cond, Relational):
            if isinstance(cond, (sp.Eq, sp.Ne)):
                raise ModelError(
                    f"the condition {cond} of a Piecewise: equality conditions are not "
                    "supported in a flow (they hold on a set of measure zero)"
                )
            lhs, rhs = self.rewrite(cond.lhs), self.rewrite(cond.rhs)
            return cond.func(self.branch(lhs - rhs, cond), 0)
        if isinstance(cond, (sp.And, sp.Or, sp.Not)):
            return cond.func(*(self.condition(a) for a in cond.args))
        return cond


def freeze(exprs: Sequence[sp.Expr]) -> tuple[list[sp.Expr], list[Surface]]:
    """Replace every discontinuity in ``exprs`` by a branch symbol.

    Parameters
    ----------
    exprs : sequence of sympy.Expr
        The expressions of one mode (its flow, then its guards); surfaces shared between them
        get one branch symbol.

    Returns
    -------
    frozen : list of sympy.Expr
        The expressions with every discontinuous function replaced by its frozen form.
    surfaces : list of Surface
        The discontinuity surfaces, inner first.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> frozen, surfaces = freeze([-sp.sign(x) + sp.Abs(x)])
    >>> [s.origin for s in surfaces]
    ['sign(x)']
    """
    freezer = _Freezer()
    frozen = [freezer.rewrite(sp.sympify(e)) for e in exprs]
    return frozen, freezer.surfaces

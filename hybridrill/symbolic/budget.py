"""Symbolic work in bounded time and memory, after parsing.

The parser bounds the size of what a model file writes (:mod:`hybridrill.symbolic.expressions`);
what sympy does with it afterwards may still be far larger: ``(sign(x) + x + y + z + t)**150``
is a few characters, and its expansion a multinomial of some 10^7 terms. The tests below answer
from the structure of an expression, and expand only what is cheap to expand:

* :func:`expanded_terms`, an upper bound on the number of terms of an expression expanded, from
  its tree (capped, so that it never grows large itself);
* :func:`affine_in`, whether an expression is affine in a symbol: by a bound on its degree, then
  by differentiation, and only then, within :data:`EXPAND_BUDGET`, exactly;
* :func:`expand_within`, ``sympy.expand`` where the expansion stays within the budget, else the
  expression as it is (a caller must then accept the unexpanded form: a test on it is
  conservative);
* :func:`rate_size`, an estimate of the size of a time derivative before it is taken
  (:data:`hybridrill.kernels.definition.MAX_RATE_SIZE` bounds it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Set
from typing import Any

import sympy as sp

__all__ = [
    "EXPAND_BUDGET",
    "expanded_terms",
    "degree_bound",
    "affine_in",
    "expand_within",
    "rate_size",
]

EXPAND_BUDGET = 500
"""The most terms an expansion may have (:func:`expanded_terms`) for :func:`expand_within` and
:func:`affine_in` to expand; an expansion of 500 terms takes sympy some 0.3 s."""

_CAP = 10**12


def _bottom_up(expr: sp.Basic, opens: Callable[[sp.Basic], bool], value: Callable) -> Any:
    """``value(node, values)`` of ``expr``, computed children first without recursion (the
    tree may be deeper than Python's stack), each distinct subtree once: ``values`` are those
    of the node's arguments where ``opens(node)``, else ``None``."""
    memo: dict[sp.Basic, Any] = {}
    stack: list[tuple[sp.Basic, bool]] = [(expr, False)]
    while stack:
        node, ready = stack.pop()
        if node in memo:
            continue
        if not ready and opens(node):
            stack.append((node, True))
            stack.extend((arg, False) for arg in node.args)
            continue
        memo[node] = value(node, [memo[a] for a in node.args] if ready else None)
    return memo[expr]


def expanded_terms(expr: sp.Basic, cap: int = _CAP) -> int:
    """An upper bound on the number of terms of ``expr`` expanded (``sympy.expand``), capped at
    ``cap``; computed from the tree, never by expanding.

    A sum has at most the sum of its terms' counts, a product the product of its factors'
    counts, a power of ``n`` terms to a positive integer ``k`` the multinomial ``C(n + k - 1,
    k)``; anything else (a function, a symbol, a number, a power to any other exponent) counts
    as one term.

    Parameters
    ----------
    expr : sympy.Basic
    cap : int
        The largest value returned.

    Returns
    -------
    int
    """

    def count(node: sp.Basic, terms: list[int] | None) -> int:
        if terms is None:
            return 1
        if node.is_Add:
            return min(cap, sum(terms))
        if node.is_Mul:
            product = 1
            for n in terms:
                product = min(cap, product * n)
            return product
        if node.exp.is_Integer and node.exp > 0:  # a power
            return _multinomial(terms[0], int(node.exp), cap)
        return 1

    return _bottom_up(expr, lambda node: node.is_Add or node.is_Mul or node.is_Pow, count)


def _multinomial(n: int, k: int, cap: int) -> int:
    """``C(n + k - 1, k)``, the terms of a sum of ``n`` terms to the power ``k``, capped."""
    if n <= 1:
        return 1
    if n >= cap or k >= cap:
        return cap
    small = min(k, n - 1)
    value = 1
    for i in range(1, small + 1):  # C(n + k - 1, small), exactly, stopping at the cap
        value = value * (n + k - small + i - 1) // i
        if value >= cap:
            return cap
    return value


def degree_bound(expr: sp.Basic, symbol: sp.Symbol) -> float:
    """An upper bound on the degree of ``expr`` as a polynomial in ``symbol``, from its tree:
    ``inf`` where ``symbol`` is inside anything but sums, products and powers to non-negative
    integers (then ``expr`` is not known to be a polynomial in it)."""

    def opens(node: sp.Basic) -> bool:
        power = node.is_Pow and node.exp.is_Integer and node.exp >= 0
        return (node.is_Add or node.is_Mul or power) and node.has(symbol)

    def degree(node: sp.Basic, degrees: list[float] | None) -> float:
        if degrees is None:
            return 1 if node == symbol else math.inf if node.has(symbol) else 0
        if node.is_Add:
            return max(degrees)
        if node.is_Mul:
            return sum(degrees)
        return degrees[0] * int(node.exp)

    return _bottom_up(expr, opens, degree)


def affine_in(expr: sp.Expr, symbol: sp.Symbol, budget: int = EXPAND_BUDGET) -> bool:
    """Whether ``expr`` is affine in ``symbol`` (a polynomial of degree at most 1 in it), in
    bounded time.

    It is when :func:`degree_bound` is at most 1, or when its derivative by ``symbol`` no
    longer contains ``symbol``; it is not when ``symbol`` is inside anything but sums, products
    and integer powers. Otherwise (a power or product whose degree may cancel) it is decided
    exactly where the expansion of its second derivative has at most ``budget`` terms, and is
    taken as not affine beyond that: a conservative answer (a state does not slide along the
    surface of that branch).

    Parameters
    ----------
    expr : sympy.Expr
    symbol : sympy.Symbol
    budget : int
        The most terms of an exact test's expansion (:func:`expanded_terms`).

    Returns
    -------
    bool
    """
    bound = degree_bound(expr, symbol)
    if bound <= 1:
        return True
    if math.isinf(bound):
        return False
    if not sp.diff(expr, symbol).has(symbol):
        return True
    second = sp.diff(expr, symbol, 2)
    if expanded_terms(second, cap=budget + 1) > budget:
        return False
    return sp.expand(second) == 0


def expand_within(expr: sp.Expr, budget: int = EXPAND_BUDGET) -> sp.Expr:
    """``sympy.expand(expr)`` where that has at most ``budget`` terms (:func:`expanded_terms`),
    else ``expr`` unchanged."""
    if expanded_terms(expr, cap=budget + 1) > budget:
        return expr
    return sp.expand(expr)


def rate_size(expr: sp.Basic, varying: Set[sp.Basic], cap: int = _CAP) -> int:
    """An estimate of the size (nodes of the tree, shared subtrees counted each time) of the
    total derivative of ``expr`` by the ``varying`` symbols, from its tree, never by
    differentiating: the product rule makes a product of ``k`` factors ``k`` terms of ``k``
    factors each, so that the derivatives of a long product grow as its square, then cube.

    Parameters
    ----------
    expr : sympy.Basic
    varying : set of sympy.Symbol
        The symbols it is differentiated by (time, the states, the inputs, their rates).
    cap : int
        The largest value returned.

    Returns
    -------
    int
        Some upper bound of the size of ``sum(diff(expr, v) for v in varying)``; 0 where
        ``expr`` has none of them.
    """

    # per node: its size, the summed sizes of its derivatives by each varying symbol, and
    # (a bound on) how many varying symbols it has
    def sizes(node: sp.Basic, parts: list[tuple[int, int, int]] | None) -> tuple[int, int, int]:
        if parts is None:
            hit = int(node in varying)
            return (1, hit, hit)
        size = min(cap, 1 + sum(p[0] for p in parts))
        symbols = min(len(varying), sum(p[2] for p in parts))
        rates = sum(p[1] for p in parts)
        if node.is_Add:  # one sum per symbol
            rate = symbols + rates
        elif node.is_Mul:  # per symbol, each term: one factor's derivative times the others
            rate = rates + sum(k * (1 + size - s) for s, _, k in parts)
        else:  # a power or a function: per symbol, its derivative's size times each argument's
            rate = rates + sum(k * (size + 2) for _, _, k in parts)
        return (size, min(cap, rate), symbols)

    return _bottom_up(expr, lambda node: bool(node.args), sizes)[1]

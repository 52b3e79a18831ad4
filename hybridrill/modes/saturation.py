"""Saturation as a mode family: ``linear``, ``high``, ``low``.

The saturated value of a signal ``v`` between ``lower`` and ``upper`` is ``v`` in ``linear``,
``upper`` in ``high`` and ``lower`` in ``low``. The guards are the surfaces ``v = upper`` and
``v = lower``, so the integrator never steps across a saturation corner.
"""

from __future__ import annotations

import sympy as sp

from ..automaton import Edge
from .family import ModeFamily

__all__ = ["saturation"]


def saturation(signal: sp.Expr, lower: sp.Expr, upper: sp.Expr) -> ModeFamily:
    """The modes of ``min(max(signal, lower), upper)``.

    Parameters
    ----------
    signal, lower, upper : sympy.Expr
        The signal and its limits (``lower < upper``).

    Returns
    -------
    ModeFamily
        Modes ``linear``, ``high``, ``low``; initial mode ``linear``.

    Examples
    --------
    >>> import sympy as sp
    >>> u, m = sp.symbols("u m")
    >>> family = saturation(u, -m, m)
    >>> family.values["high"], [e.label for e in family.edges]
    (m, ['linear->high', 'high->linear', 'linear->low', 'low->linear'])
    """
    return ModeFamily(
        values={"linear": signal, "high": upper, "low": lower},
        invariants={
            "linear": sp.And(signal <= upper, signal >= lower),
            "high": signal >= upper,
            "low": signal <= lower,
        },
        edges=(
            Edge("linear", "high", signal - upper, "rising"),
            Edge("high", "linear", signal - upper, "falling"),
            Edge("linear", "low", signal - lower, "falling"),
            Edge("low", "linear", signal - lower, "rising"),
        ),
        initial="linear",
    )

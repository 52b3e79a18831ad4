"""Weight-on-bit sources: constant, harmonic (eq. 9), and speed feedback (eq. 10)."""

from __future__ import annotations

import functools

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..ports import Subsystem, inputs, outputs
from ..symbolic import t

__all__ = ["constant_wob", "harmonic_wob", "wob_feedback"]


def _source(
    type_name: str, parameters: dict, value: sp.Expr, ports, description: str, constraints=()
):
    automaton = HybridAutomaton(
        [],
        [Mode("run", {})],
        parameters=parameters,
        inputs=[p.name for p in ports if p.direction == "input"],
        outputs={"force": value},
        name=type_name,
        constraints=constraints,
    )
    return Subsystem(
        automaton,
        [*ports, *outputs(force="force")],
        type_name=type_name,
        description=description,
    )


@functools.cache
def constant_wob() -> Subsystem:
    """A constant weight on bit ``Wob0`` (default 1 N). Output ``force``."""
    return _source(
        "constant_wob",
        {"Wob0": 1.0},
        sp.Symbol("Wob0"),
        [],
        "constant weight on bit Wob0",
        ["Wob0 > 0"],
    )


@functools.cache
def harmonic_wob() -> Subsystem:
    """Eq. (9): ``Wob0*(1 + alpha*cos(2*pi*t/ta))`` (defaults of Fig. 4: ``Wob0 = 10``,
    ``alpha = 0.1``, ``ta = 30``). Output ``force``."""
    Wob0, alpha, ta = sp.symbols("Wob0 alpha ta")
    return _source(
        "harmonic_wob",
        {"Wob0": 10.0, "alpha": 0.1, "ta": 30.0},
        Wob0 * (1 + alpha * sp.cos(2 * sp.pi * t / ta)),
        [],
        "harmonic weight on bit Wob0*(1 + alpha*cos(2*pi*t/ta))",
        ["Wob0 > 0", "0 <= alpha < 1", "ta > 0"],
    )


@functools.cache
def wob_feedback() -> Subsystem:
    """Eq. (10): ``Kw*|speed| + base``, the weight on bit falling as the bit slows down.

    Inputs ``speed`` (the bit's) and ``base`` (force: a constant or harmonic source); output
    ``force``. Default ``Kw = 0``.
    """
    Kw, speed, base = sp.symbols("Kw speed base")
    return _source(
        "wob_feedback",
        {"Kw": 0.0},
        Kw * sp.Abs(speed) + base,
        inputs(speed="speed", base="force"),
        "weight-on-bit feedback Kw*|speed| + base",
        ["Kw >= 0"],
    )

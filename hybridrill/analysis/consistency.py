"""A run checked against what its model says, for warnings: a mode entered on an edge's guard
that the flow crosses at once, without the edge being taken.

By the event semantics (docs/semantics.md, "Leaving the mode") a guard on its surface at entry
that moves at once to its firing side is not taken unless the move would leave the mode's
invariant: a mode without an invariant then goes on past its own exit. In a raw stick-slip
automaton whose static torque is below the kinetic one the bit enters ``slip`` at rest and
decelerates at once: the guard ``w_b`` of ``slip -> stick`` falls from zero, the edge is not
taken, and friction drives the bit backwards while the run completes. :func:`unfired_guards`
finds such entries, for the command line to warn of them.
"""

from __future__ import annotations

import math

import sympy as sp

from ..automaton import HybridAutomaton
from ..result import Result
from ..symbolic import magnitude
from ..symbolic import t as TIME
from ..symbolic.codegen import Argument, generate

__all__ = ["MAX_VISITS", "unfired_guards"]

MAX_VISITS = 10_000
"""The most visits of a run :func:`unfired_guards` looks at (the first ones)."""


def unfired_guards(result: Result, guard_tol: float) -> list[str]:
    """The entries of ``result``'s modes (without an invariant) on the guard of one of their
    edges, the flow taking it at once to its firing side, the edge not taken: one sentence per
    edge, for its first such entry. Only for a raw automaton (a single component without
    inputs); empty for another.

    Parameters
    ----------
    result : Result
        A run, completed or not.
    guard_tol : float
        The run's ``guard_tol`` (what "on its surface" means).

    Returns
    -------
    list of str
    """
    a = result.automaton
    if not isinstance(a, HybridAutomaton) or a.inputs:
        return []
    checks = _checks(a, result.parameters, guard_tol)
    found: dict[str, str] = {}
    for k, visit in enumerate(result.trace):
        if k >= MAX_VISITS:
            break
        if not visit.duration > 0:
            continue
        for label, test in checks.get(str(visit.mode), []):
            if label not in found:
                said = test(visit.t_start, visit.x_start)
                if said:
                    found[label] = f"at t = {visit.t_start:.12g} mode {visit.mode!r} {said}"
    return list(found.values())


def _checks(a: HybridAutomaton, parameters, guard_tol: float) -> dict[str, list]:
    """Per mode without an invariant, per edge with a firing side: the test of an entry."""
    x = [a.symbols[s] for s in a.states]
    p = [a.symbols[n] for n in a.parameters]
    values = [float(parameters.get(n, a.parameters[n])) for n in a.parameters]
    arguments = [Argument("t", TIME), Argument("x", x, array=True), Argument("p", p)]
    checks: dict[str, list] = {}
    for name, mode in a.modes.items():
        if mode.invariant is not None:
            continue
        for edge in a.edges_from(name):
            if edge.guard is None or edge.direction not in ("rising", "falling"):
                continue
            g = edge.guard
            try:  # (a warning only: a guard whose rate cannot be printed is not looked at)
                rate = sp.diff(g, TIME)
                rate += sum(sp.diff(g, s) * mode.flow[n] for s, n in zip(x, a.states))
                numbers = generate(arguments, [g, rate, magnitude(g)], "guard_at_entry")
            except Exception:  # noqa: BLE001 - sympy's printers raise several kinds
                continue
            checks.setdefault(name, []).append(
                (edge.label, _test(edge, sp.sstr(g), numbers, values, guard_tol))
            )
    return checks


def _test(edge, text: str, numbers, values: list[float], guard_tol: float):
    """The test of an entry at ``(t, x)`` for ``edge``: a sentence, or ``""``."""
    sign = 1.0 if edge.direction == "rising" else -1.0

    def test(t: float, x) -> str:
        try:
            value, rate, size = numbers(t, x, values)
        except (ArithmeticError, ValueError, TypeError):  # not finite there: nothing to say
            return ""
        on = abs(value) <= guard_tol * (1.0 + abs(size))  # (as guards.events.tolerance)
        if not (on and sign * rate > 0 and math.isfinite(rate)):
            return ""
        return (
            f"began on the guard of edge {edge.label!r} ({text} = {value:.3g}, "
            f"{edge.direction}) and the flow took it at once to the firing side (at "
            f"{rate:.3g} per second), but the edge was not taken: the state went on past the "
            "mode's exit. If the mode ends there, give it an invariant (the edge is then taken "
            "at entry); if not, the flow points the wrong way there (a kinetic friction above "
            "the static one?)"
        )

    return test

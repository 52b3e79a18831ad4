"""Checks of a friction law at one state and of a simulated run, each raising
:class:`AssertionError` with a diagnosis."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import cast

import numpy as np

from ..automaton import Edge, HybridAutomaton
from ..compose import Composition
from ..result import Result
from ..trace import Visit
from .evaluate import FrictionModel, ModeEvaluator, _magnitude, evaluator

RESET_TOL = 1e-6
"""Default relative tolerance of :func:`check_reset_targets` and
:func:`check_edges_land_in_target`: the reset ``omega := 0`` changes the applied torque
``Te = string + absorber - cb*omega`` by ``cb*Dv``, which the strategies keep below ``1e-6``."""


# -- checks of a friction law at one state -----------------------------------------------------
def _state(values: Mapping[str, float]) -> str:
    shown = ("omega", "string", "absorber", "wob")
    return ", ".join(f"{k}={values[k]!r}" for k in shown if k in values)


def check_mode_selection(model: FrictionModel, values: Mapping[str, float]) -> None:
    """Mode selection is total and exclusive: exactly one mode's invariant holds (exactly, no
    tolerance), and it is the mode of eq. (3) (:func:`karnopp_mode`).

    ``Te`` is a sum, which the automaton and :meth:`FrictionModel.applied` may round
    differently: within rounding of ``|Te| = Ts`` (``1e-12`` of the torques involved) inside
    the band, either ``stick`` or ``transition`` is accepted (exactly one of them still)."""
    holding = model.modes_holding(values)
    assert len(holding) == 1, f"modes holding at {_state(values)}: {holding} (expected one)"
    expected = model.expected_mode(values)
    Te, Ts = model.applied(values), model.static(values)
    size = abs(values["string"]) + abs(values["absorber"]) + abs(values["cb"] * values["omega"])
    if expected != "slip" and abs(abs(Te) - Ts) <= 1e-12 * (size + Ts):
        expected = holding[0] if holding[0] in ("stick", "transition") else expected
    assert holding[0] == expected, (
        f"at {_state(values)} the automaton selects {holding[0]!r}, eq. (3) gives {expected!r} "
        f"(Te = {model.applied(values)!r}, Ts = {model.static(values)!r})"
    )


def check_stick(model: FrictionModel, values: Mapping[str, float]) -> None:
    """In ``stick``: ``|Tf| <= Ts`` and the bit's acceleration is exactly zero."""
    if "stick" not in model.modes_holding(values):
        return
    Tf, Ts = model.friction("stick", values), model.static(values)
    assert abs(Tf) <= Ts, f"stick at {_state(values)}: |Tf| = {abs(Tf)!r} > Ts = {Ts!r}"
    a = model.acceleration("stick", values)
    assert a == 0.0, f"stick at {_state(values)}: omega' = {a!r}, not exactly 0"


def check_transition(model: FrictionModel, values: Mapping[str, float]) -> None:
    """In ``transition``: ``|Tf| = Ts`` with the sign of ``Te``."""
    if "transition" not in model.modes_holding(values):
        return
    Tf, Ts, Te = model.friction("transition", values), model.static(values), model.applied(values)
    assert math.isclose(abs(Tf), Ts, rel_tol=1e-12, abs_tol=0.0), (
        f"transition at {_state(values)}: |Tf| = {abs(Tf)!r}, Ts = {Ts!r}"
    )
    assert math.copysign(1.0, Tf) == math.copysign(1.0, Te), (
        f"transition at {_state(values)}: Tf = {Tf!r} and Te = {Te!r} differ in sign"
    )


def check_slip_dissipates(model: FrictionModel, values: Mapping[str, float]) -> None:
    """In ``slip``: ``Tf*omega > 0`` (friction takes energy out), for a positive weight."""
    if "slip" not in model.modes_holding(values):
        return
    Tf = model.friction("slip", values)
    assert Tf * values["omega"] > 0, (
        f"slip at {_state(values)}: Tf*omega = {Tf * values['omega']!r} is not positive"
    )


def check_stick_transition_continuity(model: FrictionModel, values: Mapping[str, float]) -> None:
    """``Tf`` is continuous across ``|Te| = Ts`` (stick/transition), for every law: at the
    state with the same weight, at rest, and ``Te = ±Ts`` exactly, both modes give ``±Ts``."""
    Ts = model.static(values)
    for sign in (1.0, -1.0):
        edge = {**values, "omega": 0.0, "absorber": 0.0, "string": sign * Ts}
        stick, transition = model.friction("stick", edge), model.friction("transition", edge)
        assert math.isclose(stick, transition, rel_tol=1e-12, abs_tol=0.0), (
            f"at Te = {sign * Ts!r}: Tf is {stick!r} in stick and {transition!r} in transition"
        )


def check_guard_directions(
    model: FrictionModel | ModeEvaluator, values: Mapping[str, float], tol: float = 1e-9
) -> None:
    """Every edge leaves its source mode: where the source's invariant holds, the guard is on
    the side opposite to its direction (``g <= 0`` for ``rising``, ``g >= 0`` for
    ``falling``), so the edge fires when the state leaves the mode. An ``either`` edge has no
    side and fails the check (no Karnopp or saturation edge is two-sided)."""
    ev = model.evaluator if isinstance(model, FrictionModel) else model
    a = ev.automaton
    modes = getattr(a, "modes", None) or [a.initial_mode]
    for mode in modes:
        if not ev.invariant(mode, values):
            continue
        for edge in a.edges_from(mode):
            g = ev.value(edge.guard, values)
            slack = tol * (1 + abs(ev.value(_magnitude(edge.guard), values)))
            assert edge.direction in ("rising", "falling"), (
                f"edge {edge.label!r} has direction {edge.direction!r}: it does not say which "
                "way the state leaves the mode"
            )
            inside = g <= slack if edge.direction == "rising" else g >= -slack
            assert inside, (
                f"edge {edge.label!r} ({edge.direction}): its guard is {g!r} at {_state(values)}, "
                f"inside mode {mode!r}: already past its surface"
            )


def check_edges_land_in_target(
    model: FrictionModel | ModeEvaluator, values: Mapping[str, float], tol: float = RESET_TOL
) -> None:
    """At a state on a guard surface, the edge that fires (condition true; highest priority,
    then first declared) lands, after its reset, in a state that satisfies its target's
    invariant (relaxed by ``tol``, see :data:`RESET_TOL`)."""
    ev = model.evaluator if isinstance(model, FrictionModel) else model
    a = ev.automaton
    if not isinstance(a, HybridAutomaton):
        raise TypeError(f"expected a HybridAutomaton (its modes listed), not a {type(a).__name__}")
    for mode in a.modes:
        if not ev.invariant(mode, values, 1e-9):
            continue
        firing = []
        for i, edge in enumerate(a.edges_from(mode)):
            g = ev.value(edge.guard, values)
            if abs(g) > 1e-9 * (1 + abs(ev.value(_magnitude(edge.guard), values))):
                continue
            if ev.holds(edge.condition, values):
                firing.append((edge.priority, -i, edge))
        if not firing:
            continue
        edge = max(firing, key=lambda f: f[:2])[2]
        after = ev.reset(edge, values)
        assert ev.invariant(edge.target, after, tol), (
            f"edge {edge.label!r} from {_state(values)} lands at {_state(after)}, outside the "
            f"invariant of {edge.target!r}: {a.mode(edge.target).invariant}"
        )


def check_karnopp(model: FrictionModel, values: Mapping[str, float]) -> None:
    """All the law-independent checks of a Karnopp bit at one state."""
    for check in (
        check_mode_selection,
        check_stick,
        check_transition,
        check_slip_dissipates,
        check_stick_transition_continuity,
        check_guard_directions,
        check_edges_land_in_target,
    ):
        check(model, values)


# -- checks of a simulated run -----------------------------------------------------------------
def _edge_taken(ev: ModeEvaluator, visit: Visit) -> Edge:
    """The edge that ended ``visit``, which is not the last of its trace."""
    # every visit of a trace but the last ends with an edge (ModeTrace builds them so)
    return ev.edge(visit.mode, cast(str, visit.edge))


def check_declared_edges(result: Result) -> None:
    """Every transition of the trace is along an edge the automaton declares from the mode it
    leaves, and enters that edge's target; in a port graph it changes exactly the mode of the
    edge's component, along an edge that component declares."""
    a = result.automaton
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        assert before.edge is not None, f"segment {before} ends without an edge"
        edges = {e.label: e for e in a.edges_from(before.mode)}
        assert before.edge in edges, (
            f"edge {before.edge!r} taken from {before.label} at t = {before.t_end!r}: not one "
            f"of the edges it declares ({', '.join(edges)})"
        )
        assert edges[before.edge].target == after.mode, (
            f"edge {before.edge!r} should enter {edges[before.edge].target!r}, the trace "
            f"continues in {after.mode!r}"
        )
        assert before.t_end == after.t_start, f"segments do not touch at {before.t_end!r}"
        if isinstance(a, Composition):
            component, local = before.edge.split(".", 1)
            changed = [c for c in a.components if before.label[c] != after.label[c]]
            assert changed in ([component], []), (
                f"edge {before.edge!r} changed the modes of {changed}"
            )
            sub = a.graph.components[component].automaton
            declared = {e.label: e for e in sub.edges_from(before.label[component])}
            assert local in declared and declared[local].target == after.label[component], (
                f"{component} went {before.label[component]} -> {after.label[component]} by "
                f"{local!r}, which it does not declare"
            )
    assert trace[-1].edge is None, "the last segment ends with an edge"


def check_continuity(result: Result, rel: float = 1e-12) -> None:
    """The state is continuous across every event except where a reset says otherwise: at each
    edge, the states the reset does not name keep their values bit for bit, and those it names
    take the reset's value (within ``rel``); between consecutive pieces of the trajectory with
    no edge (restarts at surface crossings) nothing jumps; and each segment's recorded states
    are the dense trajectory's."""
    a = result.automaton
    ev = evaluator(a)
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        edge = _edge_taken(ev, before)
        for i, state in enumerate(a.states):
            if state not in edge.reset:
                assert before.x_end[i] == after.x_start[i], (
                    f"{state} jumps from {before.x_end[i]!r} to {after.x_start[i]!r} at "
                    f"t = {before.t_end!r} ({before.edge}, which does not reset it)"
                )
        values = ev.state_values(before.t_end, before.x_end.tolist(), result.parameters)
        expected = ev.reset(edge, values)
        for state in edge.reset:
            i = a.states.index(state)
            assert math.isclose(after.x_start[i], expected[state], rel_tol=rel, abs_tol=1e-300), (
                f"{before.edge} at t = {before.t_end!r} sets {state} to {after.x_start[i]!r}, "
                f"its reset says {expected[state]!r}"
            )
    reset_times = {s.t_end for s in trace[:-1] if _edge_taken(ev, s).reset}
    pieces = result.trajectory.pieces
    for first, second in zip(pieces, pieces[1:]):
        if first.t_end in reset_times:
            continue
        assert np.array_equal(first.y[:, -1], second.y[:, 0]), (
            f"the trajectory jumps at t = {first.t_end!r} without a reset"
        )
    for segment in trace:
        if segment.t_end > segment.t_start:
            start = result.trajectory(segment.t_start)
            np.testing.assert_allclose(start, segment.x_start, rtol=1e-12, atol=1e-300)


def check_reset_targets(result: Result, tol: float = RESET_TOL) -> None:
    """After every edge with a reset, the state satisfies the target mode's invariant
    (relaxed by ``tol``), including targets that an entry cascade leaves at once."""
    a = result.automaton
    ev = evaluator(a)
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        edge = _edge_taken(ev, before)
        if not edge.reset:
            continue
        values = ev.state_values(after.t_start, after.x_start.tolist(), result.parameters)
        assert ev.invariant(after.mode, values, tol), (
            f"after {before.edge} at t = {before.t_end!r} the state is outside the invariant "
            f"of {after.label}: {a.mode(after.mode).invariant}"
        )


def check_invariants_along(result: Result, samples: int = 50, tol: float = 1e-6) -> None:
    """The active mode's invariant holds (relaxed by ``tol``) at ``samples`` times inside every
    segment of positive duration: no guard was stepped over."""
    a = result.automaton
    ev = evaluator(a)
    for segment in result.trace:
        if segment.t_end <= segment.t_start:
            continue
        times = np.linspace(segment.t_start, segment.t_end, samples + 2)[1:-1]
        states = result.trajectory(times)
        for j, t in enumerate(times):
            values = ev.state_values(float(t), states[:, j].tolist(), result.parameters)
            assert ev.invariant(segment.mode, values, tol), (
                f"at t = {t!r} the state is outside the invariant of {segment.label}: "
                f"{a.mode(segment.mode).invariant}"
            )

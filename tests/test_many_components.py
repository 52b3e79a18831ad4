"""Rules that matter once a model has many components: event limits per component, and
guards that leave a mode to second order (field-scale strings: hundreds of cells)."""

import math

import pytest

from hybridrill import Edge, HybridAutomaton, Mode, PortGraph, simulate
from hybridrill.ports import Subsystem


def clock(phase: float) -> Subsystem:
    """``x = sin(t + phase)``: a self-loop at every upward zero crossing."""
    automaton = HybridAutomaton(
        ["x", "v"],
        [Mode("on", {"x": "v", "v": "-x"})],
        [Edge("on", "on", "x", "rising", name="tick")],
        initial_state={"x": math.sin(phase), "v": math.cos(phase)},
        name="clock",
    )
    return Subsystem(automaton, [], type_name="clock")


@pytest.mark.parametrize("backend", ["compiled", "scipy"])
def test_many_components_switching_together_are_not_zeno(backend):
    """60 clocks whose ticks fall within 0.003 s of each other: 60 events in less than the
    rate window's 0.005 s, one per component. The rate limit is per component, so this is not
    Zeno; one component ticking 50 times within 0.005 s would be."""
    graph = PortGraph()
    phases = [-0.5 - 5e-5 * k for k in range(60)]  # every clock ticks near t = 0.5
    for k, phase in enumerate(phases):
        graph.add(f"c{k}", clock(phase))
    result = simulate(graph.compose(), 1.0, backend=backend, rtol=1e-10, atol=1e-12)
    assert result.status == "completed"
    ticks = sorted(v.t_end for v in result.trace if v.edge)
    assert len(ticks) == 60
    for tick, phase in zip(sorted(-p for p in phases), ticks):
        assert tick == pytest.approx(phase, abs=1e-8)  # x = sin(t + phase) = 0 at t = -phase
    assert ticks[-1] - ticks[0] < 0.005


def test_a_guard_that_leaves_its_mode_by_its_second_derivative_fires_at_entry():
    """``x'' = 1`` from rest at ``x = 0`` with the invariant ``x <= 0``: the guard ``x`` is on
    its surface with a zero rate, and the state leaves the mode at once (to second order).
    The look-ahead of "Leaving the mode" extrapolates the state to second order too; to first
    order the state would not have moved, and the run stopped with an invariant violation."""
    automaton = HybridAutomaton(
        ["x", "v"],
        [Mode("a", {"x": "v", "v": "1"}, "x <= 0"), Mode("b", {"x": "v", "v": "1"})],
        [Edge("a", "b", "x", "rising")],
        initial_state={"x": 0.0, "v": 0.0},
    )
    for backend in ("compiled", "scipy"):
        result = simulate(automaton, 1.0, backend=backend)
        assert result.trace.edges == ["a->b"]
        assert result.trace[0].t_end == 0.0
        assert result.final_state["x"] == pytest.approx(0.5, rel=1e-9)

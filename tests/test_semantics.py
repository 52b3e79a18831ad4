"""Guard semantics: simultaneous crossings, priorities, guards zero at a segment's start,
cascades, discontinuities inside flows, Zeno and chattering, invariants, solver failures."""

import math

import numpy as np
import pytest

from hybridrill import (
    ChatteringError,
    Edge,
    HybridAutomaton,
    Mode,
    SolverError,
    ZenoError,
    simulate,
)

TIGHT = dict(rtol=1e-10, atol=1e-12)


def ramp(edges, x0=0.0, extra_modes=()):
    """x' = 1 in every mode; the edges decide what happens."""
    names = {"a"} | {e.source for e in edges} | {e.target for e in edges} | set(extra_modes)
    modes = [Mode(n, {"x": "1"}) for n in sorted(names)]
    return HybridAutomaton(["x"], modes, edges, initial_mode="a", initial_state={"x": x0})


# -- two guards crossing in one step ---------------------------------------------------------
@pytest.mark.parametrize("order", [1, -1])
def test_two_guards_in_one_step_earliest_wins(order):
    edges = [
        Edge("a", "b", "x - 1", "rising"),
        Edge("a", "c", "x - 1 - 1e-7", "rising"),
    ][::order]
    result = simulate(ramp(edges), 2.0, **TIGHT)
    # x' = 1 has no error, so steps only grow: the step that crossed x = 1 started well
    # before it and is far longer than 1e-7, so both guards crossed inside it
    last_step_start = result.trajectory.pieces[0].t[-2]
    assert 1.0 - last_step_start > 1e-3
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(1.0, abs=1e-12)


def test_simultaneous_crossing_resolved_by_priority():
    edges = [
        Edge("a", "b", "x - 1", "rising"),
        Edge("a", "c", "2*(x - 1)", "rising", priority=5),
    ]
    result = simulate(ramp(edges), 2.0, **TIGHT)
    assert result.trace.modes == ["a", "c"]
    assert result.trace[0].edge == "a->c"


def test_simultaneous_crossing_tie_goes_to_first_declared():
    edges = [
        Edge("a", "c", "2*(x - 1)", "rising"),
        Edge("a", "b", "x - 1", "rising"),
    ]
    result = simulate(ramp(edges), 2.0, **TIGHT)
    assert result.trace.modes == ["a", "c"]


# -- a guard that is zero when a segment starts ----------------------------------------------
def oscillator(direction):
    """x = sin(t): x is exactly zero at t = 0 and moving up."""
    return HybridAutomaton(
        ["x", "v"],
        [Mode("a", {"x": "v", "v": "-x"}), Mode("b", {"x": "v", "v": "-x"})],
        [Edge("a", "b", "x", direction)],
        initial_state={"x": 0.0, "v": 1.0},
    )


@pytest.mark.parametrize(
    "direction, expected", [("rising", 2 * math.pi), ("falling", math.pi), ("either", math.pi)]
)
def test_guard_zero_at_start_fires_only_after_a_genuine_crossing(direction, expected):
    result = simulate(oscillator(direction), 7.0, **TIGHT)
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(expected, abs=1e-8)


def test_guard_zero_at_start_and_moving_to_its_firing_side_does_not_fire():
    # x starts on the surface x = 0 and rises: leaving the surface is not a crossing
    result = simulate(ramp([Edge("a", "b", "x", "rising")]), 3.0, **TIGHT)
    assert result.trace.modes == ["a"]


def test_self_loop_reset_onto_the_surface_does_not_refire():
    # the bouncing ball restarts on h = 0 after every impact; each impact fires exactly once
    ball = HybridAutomaton(
        ["h", "v"],
        [Mode("fall", {"h": "v", "v": "-9.81"})],
        [Edge("fall", "fall", "h", "falling", reset={"v": "-0.5*v"})],
        initial_state={"h": 1.0, "v": 0.0},
    )
    result = simulate(ball, 1.2, **TIGHT)
    impacts = result.trace.times()
    assert np.all(np.diff(impacts) > 0.1)


# -- the cascade at entry --------------------------------------------------------------------
def test_entry_cascade_takes_an_edge_already_past_its_surface():
    edges = [Edge("a", "b", "x - 1", "rising"), Edge("b", "c", "x - 1.5", "rising")]
    result = simulate(ramp(edges, x0=2.0), 1.0, **TIGHT)
    assert result.trace.modes == ["a", "b", "c"]
    assert [s.duration for s in result.trace[:2]] == [0.0, 0.0]
    assert result.trace.edges == ["a->b", "b->c"]
    assert result.counters.n_transitions == 2


def test_cascade_that_never_settles_is_diagnosed():
    edges = [Edge("a", "b", "x", "rising"), Edge("b", "a", "x", "rising")]
    with pytest.raises(ZenoError, match="cascade") as caught:
        simulate(ramp(edges, x0=1.0), 1.0, max_cascade=20)
    assert caught.value.result.status == "zeno"
    assert len(caught.value.result.trace) > 20


def test_reset_applied_with_values_before_the_reset():
    swap = HybridAutomaton(
        ["x", "y"],
        [Mode("a", {"x": "1", "y": "0"}), Mode("b", {"x": "0", "y": "0"})],
        [Edge("a", "b", "x - 1", "rising", reset={"x": "y", "y": "x"})],
        initial_state={"x": 0.0, "y": 5.0},
    )
    result = simulate(swap, 2.0, **TIGHT)
    assert result.final_state["x"] == 5.0
    assert result.final_state["y"] == pytest.approx(1.0, abs=1e-12)


# -- discontinuities inside a flow -----------------------------------------------------------
def test_sign_in_a_flow_equals_the_system_split_into_two_modes():
    relay = HybridAutomaton(
        ["x", "v"], [Mode("m", {"x": "v", "v": "-sign(x)"})], initial_state={"x": 1.0, "v": 0.0}
    )
    split = HybridAutomaton(
        ["x", "v"],
        [Mode("pos", {"x": "v", "v": "-1"}), Mode("neg", {"x": "v", "v": "1"})],
        [Edge("pos", "neg", "x", "falling"), Edge("neg", "pos", "x", "rising")],
        initial_mode="pos",
        initial_state={"x": 1.0, "v": 0.0},
    )
    one = simulate(relay, 30.0, **TIGHT)
    two = simulate(split, 30.0, **TIGHT)
    assert one.counters.n_crossings == two.counters.n_transitions == 11
    crossings = math.sqrt(2) * (1 + 2 * np.arange(11))
    np.testing.assert_allclose(two.trace.times(), crossings, atol=1e-9)
    times = np.linspace(0, 30, 3001)
    np.testing.assert_allclose(one(times), two(times), atol=1e-9)


def test_heaviside_of_time_is_a_time_event():
    step = HybridAutomaton(["x"], [Mode("m", {"x": "Heaviside(t - 1)"})])
    result = simulate(step, 3.0, **TIGHT)
    assert result.counters.n_crossings == 1
    assert result.final_state["x"] == pytest.approx(2.0, abs=1e-12)
    # the integrator never stepped across the kink
    assert 1.0 in np.round(result.t, 12)


@pytest.mark.parametrize("flow", ["Min(1, 2 - x)", "where(x < 1, 1, 2 - x)", "1 - Max(0, x - 1)"])
def test_kinks_of_min_max_and_piecewise(flow):
    system = HybridAutomaton(["x"], [Mode("m", {"x": flow})])
    result = simulate(system, 3.0, rtol=1e-12, atol=1e-14)
    assert result.counters.n_crossings == 1
    assert result.final_state["x"] == pytest.approx(2 - math.exp(-2), abs=1e-11)


def test_abs_in_a_flow():
    system = HybridAutomaton(["x"], [Mode("m", {"x": "abs(t - 1)"})])
    result = simulate(system, 2.0, **TIGHT)
    assert result.final_state["x"] == pytest.approx(1.0, abs=1e-12)
    assert result.counters.n_crossings == 1


def test_sliding_along_a_surface_follows_the_filippov_solution():
    # x' = -sign(x) + 0.5 reaches x = 0 at t = 2; both sides then push it back onto the
    # surface, and it stays there (the equivalent branch is 0.5)
    system = HybridAutomaton(["x"], [Mode("m", {"x": "-sign(x) + 0.5"})], initial_state={"x": 1})
    result = simulate(system, 5.0, **TIGHT)
    assert result.status == "completed"
    assert result.trajectory(1.0)[0] == pytest.approx(0.5, abs=1e-9)
    for time in (2.5, 3.0, 5.0):
        assert abs(result.trajectory(time)[0]) < 1e-9


def test_sliding_ends_where_the_equivalent_branch_reaches_one():
    # x' = -sign(x) + 2*sin(t) from x = 0.1 hits zero, slides until 2*sin(t) = 1 (t = pi/6),
    # then leaves upwards: x(t) = -(t - pi/6) + 2*(cos(pi/6) - cos(t)) until it returns
    system = HybridAutomaton(
        ["x"], [Mode("m", {"x": "-sign(x) + 2*sin(t)"})], initial_state={"x": 0.1}
    )
    result = simulate(system, 2.0, **TIGHT)
    for time in (0.3, 0.5):
        assert abs(result.trajectory(time)[0]) < 1e-9
    for time in (1.0, 1.5, 2.0):
        expected = -(time - math.pi / 6) + 2 * (math.cos(math.pi / 6) - math.cos(time))
        assert result.trajectory(time)[0] == pytest.approx(expected, abs=1e-8)


def test_sliding_of_a_flow_not_affine_in_its_branch_is_diagnosed_as_chattering():
    system = HybridAutomaton(["x"], [Mode("m", {"x": "-sign(x)**3 + 0.5"})], initial_state={"x": 1})
    with pytest.raises(ChatteringError, match=r"sign\(x\).*not affine") as caught:
        simulate(system, 5.0, **TIGHT)
    result = caught.value.result
    assert result.status == "zeno"
    assert result.t_final == pytest.approx(2.0, abs=1e-9)
    assert result.trajectory(1.0)[0] == pytest.approx(0.5, abs=1e-9)


# -- invariants, failures --------------------------------------------------------------------
def test_leaving_an_invariant_without_a_guard_is_reported():
    system = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "1"}, invariant="x <= 1"), Mode("b", {"x": "1"})],
        [Edge("a", "b", "x - 2", "rising")],
    )
    with pytest.raises(SolverError, match="invariant") as caught:
        simulate(system, 3.0, **TIGHT)
    assert caught.value.result.status == "failed"
    assert caught.value.result.t_final == pytest.approx(2.0)


def test_invariant_that_holds_is_silent():
    system = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "1"}, invariant="x <= 1"), Mode("b", {"x": "1"}, invariant="x >= 1")],
        [Edge("a", "b", "x - 1", "rising")],
    )
    assert simulate(system, 3.0, **TIGHT).status == "completed"


def test_flow_that_cannot_be_evaluated_keeps_the_run_so_far():
    system = HybridAutomaton(
        ["x", "y"], [Mode("m", {"x": "-1", "y": "log(x)"})], initial_state={"x": 1.0, "y": 0.0}
    )
    # log(x) is -inf at x = 0 and NaN beyond: the integrator's steps past t = 1 fail
    with pytest.raises(SolverError, match=r"the flow is not finite .* from t = 1\.0") as caught:
        simulate(system, 3.0)
    result = caught.value.result
    assert result.status == "failed"
    assert result.t_final == pytest.approx(1.0, abs=1e-6)
    assert result.trajectory(0.5)[0] == pytest.approx(0.5)


def test_event_limit_in_total():
    relay = HybridAutomaton(
        ["x", "v"], [Mode("m", {"x": "v", "v": "-sign(x)"})], initial_state={"x": 1.0, "v": 0.0}
    )
    with pytest.raises(ZenoError, match="max_events") as caught:
        simulate(relay, 100.0, max_events=5)
    assert caught.value.result.counters.n_events == 6


# -- results ---------------------------------------------------------------------------------
def test_run_is_deterministic_bit_for_bit():
    relay = HybridAutomaton(
        ["x", "v"],
        [Mode("m", {"x": "v", "v": "-sign(x) - 0.01*v"})],
        initial_state={"x": 1.0, "v": 0.0},
    )
    first, second = simulate(relay, 10.0), simulate(relay, 10.0)
    assert np.array_equal(first.t, second.t)
    assert np.array_equal(first.y, second.y)
    assert first.trace.times().tolist() == second.trace.times().tolist()


def test_without_dense_output_the_trace_and_steps_are_kept():
    result = simulate(ramp([Edge("a", "b", "x - 1", "rising")]), 2.0, dense=False)
    assert result.trace.modes == ["a", "b"]
    assert result.final_state["x"] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="dense"):
        result(0.5)


def test_segments_touch_and_record_states():
    result = simulate(oscillator("either"), 20.0, **TIGHT)
    for before, after in zip(result.trace, result.trace[1:]):
        assert before.t_end == after.t_start
        np.testing.assert_array_equal(before.x_end, after.x_start)  # no reset on these edges


def test_sample_includes_both_ends():
    result = simulate(ramp([]), 1.0)
    times, states, modes = result.sample(0.25)
    np.testing.assert_allclose(times, [0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(states[0], times)
    assert modes == ["a"] * 5


# -- a guard that crosses zero and comes back within one step --------------------------------
@pytest.mark.parametrize(
    "direction, sign", [("falling", 1), ("either", 1), ("rising", -1), ("either", -1)]
)
def test_double_crossing_inside_one_step_is_found(direction, sign):
    # x = sign*((t - 1)**2 - 0.001) goes through zero and back within 0.063 time units around
    # t = 1; its flow is a polynomial, so the integrator takes steps far longer than that
    dip = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": f"{2 * sign}*(t - 1)"}), Mode("b", {"x": "0"})],
        [Edge("a", "b", "x", direction)],
        initial_state={"x": sign * (1 - 0.001)},
    )
    expected = 1 - 0.001**0.5
    result = simulate(dip, 3.0, **TIGHT)
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(expected, abs=1e-10)


def test_shallow_undershoot_of_the_oscillator_is_not_missed():
    # at these parameters the bit speed undershoots zero by 0.03 rad/s for 0.04 s at the end of
    # each slip, inside one integration step
    J, k, Tc, Ts, Omega = 0.125, 1.0, 0.5, 0.875, 17.0
    model = HybridAutomaton(
        ["phi_r", "phi_b", "w_b"],
        [
            Mode("stick", {"phi_r": "Omega", "phi_b": "0", "w_b": "0"}),
            Mode("slip", {"phi_r": "Omega", "phi_b": "w_b", "w_b": "(k*(phi_r - phi_b) - Tc)/J"}),
        ],
        [
            Edge("stick", "slip", "k*(phi_r - phi_b) - Ts", "rising"),
            Edge("slip", "stick", "w_b", "falling", reset={"w_b": "0"}),
        ],
        parameters=dict(J=J, k=k, Tc=Tc, Ts=Ts, Omega=Omega),
    )
    w0, D = math.sqrt(k / J), (Ts - Tc) / k
    slip = (math.pi + 2 * math.atan(Omega / (w0 * D))) / w0
    result = simulate(model, 10.0, **TIGHT)
    for segment in result.trace[1:-1]:
        if segment.mode == "slip":
            assert segment.duration == pytest.approx(slip, rel=1e-8)


# -- review fixes ----------------------------------------------------------------------------
def test_cascade_limit_counts_edges_exactly():
    edges = [Edge("a", "b", "x", "rising"), Edge("b", "a", "x", "rising")]
    with pytest.raises(ZenoError, match=r"after 100 edges \(max_cascade\)") as caught:
        simulate(ramp(edges, x0=1.0), 1.0)  # the defaults: the cascade limit, not the rate
    assert caught.value.result.counters.n_transitions == 100


def test_guard_that_jumps_through_zero_at_a_surface_fires():
    # sign(x - 1) jumps from -1 to +1 when x crosses 1: the rising edge fires there
    jump = ramp([Edge("a", "b", "sign(x - 1)", "rising")])
    result = simulate(jump, 3.0, **TIGHT)
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(1.0, abs=1e-9)


def test_reset_that_cannot_be_evaluated_is_a_solver_error():
    system = ramp([Edge("a", "b", "x - 1", "rising", reset={"x": "log(x - 1)"})])
    with pytest.raises(SolverError, match=r"reset of edge 'a->b' .* non-finite state") as caught:
        simulate(system, 3.0)
    assert caught.value.result.t_final == pytest.approx(1.0)


def test_reset_to_a_non_finite_state_keeps_the_state_before_it():
    system = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "1"}), Mode("b", {"x": "1"})],
        [Edge("a", "b", "x - 2", "rising", reset={"x": "big*x"})],
        parameters={"big": 1e308},
    )
    with pytest.raises(SolverError, match="non-finite") as caught:
        simulate(system, 3.0)
    result = caught.value.result
    assert result.final_mode == "a" and result.counters.n_transitions == 0
    assert result.final_state["x"] == pytest.approx(2.0)
    assert result.trace[-1].edge is None


def test_negated_invariant_is_relaxed_not_tightened():
    system = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "1"}, invariant="not (1 < x < 3)"), Mode("b", {"x": "1"})],
        [Edge("a", "b", "x - 1", "rising")],
    )
    result = simulate(system, 2.0, **TIGHT)  # leaves a at x = 1, on the invariant's boundary
    assert result.trace.modes == ["a", "b"]


def test_a_mode_left_at_once_does_not_chatter():
    # mode a would chatter on x = 0 (not affine: no sliding), but its edge fires at entry
    system = HybridAutomaton(
        ["x", "y"],
        [Mode("a", {"x": "-sign(x)**3 + 0.5", "y": "1"}), Mode("b", {"x": "0", "y": "1"})],
        [Edge("a", "b", "y - 1", "rising")],
        initial_state={"x": 0.0, "y": 2.0},
    )
    result = simulate(system, 1.0)
    assert result.trace.modes == ["a", "b"] and result.trace[0].duration == 0.0


def test_tangent_start_leaving_to_the_firing_side_does_not_fire():
    # x' = t starts on x = 0 with zero slope and rises: like a non-tangent start, not a crossing
    system = HybridAutomaton(
        ["x"], [Mode("a", {"x": "t"}), Mode("b", {"x": "t"})], [Edge("a", "b", "x", "rising")]
    )
    assert simulate(system, 2.0, **TIGHT).trace.modes == ["a"]
    # and coming back through zero is a crossing: x' = t*(t - 2) dips below and rises again
    system = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "t*(t - 2)"}), Mode("b", {"x": "0"})],
        [Edge("a", "b", "x", "rising")],
    )
    result = simulate(system, 4.0, **TIGHT)
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(3.0, abs=1e-8)  # t**3/3 - t**2 = 0


def test_a_discontinuity_that_jumps_by_zero_is_no_event():
    """``Tc*sign(v)`` with ``Tc = 0`` is no discontinuity: its surface is not watched (a
    string of many frictionless inertias would otherwise count every zero of every speed)."""
    spring = HybridAutomaton(
        ["x", "v"],
        [Mode("m", {"x": "v", "v": "-x - Tc*sign(v)"})],
        parameters={"Tc": 0.0},
        initial_state={"x": 1.0, "v": 0.0},
    )
    free = simulate(spring, 10.0, **TIGHT)
    assert free.counters.n_crossings == 0 and free.counters.n_events == 0
    assert free(10.0)[0] == pytest.approx(math.cos(10.0), abs=1e-8)
    rubbing = simulate(spring, 10.0, parameters={"Tc": 0.05}, **TIGHT)
    assert rubbing.counters.n_crossings >= 3  # v changes sign about every pi

"""Ill-posed and pathological models: each ends with a clear status and message, never a hang.

Static friction below kinetic friction (the Karnopp model is then ill-posed), guards that graze
their surface, guards tangent to high order at a segment start, instantaneous cascades that
never settle (in one automaton and across the components of a port graph). Every run here is
bounded by a wall-clock alarm, so a hang fails the test instead of stopping the suite. Known
bugs found on the way are documented with ``xfail(strict=True)`` at the end.
"""

import contextlib
import math
import signal
import time

import pytest

from hybridrill import (
    Edge,
    HybridAutomaton,
    Mode,
    ModelError,
    PortGraph,
    Subsystem,
    ZenoError,
    simulate,
)
from hybridrill.components import bit, constant_wob, drillstring, pipe
from hybridrill.ports import inputs, outputs
from hybridrill.testing import prescribed_motion, rig_automaton

TIGHT = dict(rtol=1e-10, atol=1e-12)
WALL = 20.0
"""Seconds any run here may take (they take well under one)."""


@contextlib.contextmanager
def bounded(seconds: float = WALL):
    """Fail with ``TimeoutError`` if the block runs longer than ``seconds``; also assert the
    wall time afterwards."""

    def expired(signum, frame):
        raise TimeoutError(f"the run did not end within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    start = time.perf_counter()
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.perf_counter() - start < seconds


# -- static friction below kinetic friction ------------------------------------------------------
STATIC_BELOW_KINETIC = {
    # constant law: the Coulomb level mu_b*Rb*Wob/2 = 3 N m is above Tsb = 1 N m
    "constant": ("constant", {"bit.Tsb": 1.0, "bit.mu_b": 1.5, "bit.Rb": 4.0}),
}


def static_below_kinetic_run(t_end=100.0):
    law, parameters = STATIC_BELOW_KINETIC["constant"]
    return simulate(drillstring(2, law=law).compose(), t_end, parameters=parameters)


def test_static_friction_below_kinetic_stops_with_a_diagnosis_not_a_hang():
    """With the Coulomb level above the static torque, the bit that breaks away brakes back
    into its band at once, breaks away again, and so on: the Karnopp model chatters between
    transition and slip. The run stops as Zeno soon after the breakaway, naming the edges that
    cycle, and keeps what was computed."""
    with bounded(), pytest.raises(ZenoError) as caught:
        static_below_kinetic_run()
    stop = caught.value
    assert stop.result.status == "zeno"
    assert "Zeno behaviour" in stop.message and "bit.transition->slip" in stop.message
    breakaway = stop.result.trace.times("bit.stick->transition")
    assert len(breakaway) == 1 and stop.result.t_final < breakaway[0] + 1e-2
    bit_edges = [e for e in stop.result.trace.edges if e.startswith("bit.")]
    assert bit_edges[0] == "bit.stick->transition"
    assert set(bit_edges[1:]) <= {"bit.transition->slip", "bit.slip->transition"}


def constant_torque_bit(law="stribeck"):
    """A bit driven by a constant torque ``T0`` (the pipe of the rig at rest, twisted)."""
    return rig_automaton(law)


def test_stribeck_with_static_below_kinetic_is_refused():
    """The Stribeck law needs ``0 < mu_cb < mu_sb`` (eq. 4); the other way round is refused
    with the condition and the values, before any run."""
    for flat in (constant_torque_bit(), drillstring(2).compose()):
        with pytest.raises(ModelError, match="mu_cb < mu_sb; got mu_cb = 0.8, mu_sb = 0.5"):
            simulate(flat, 5.0, parameters={"bit.mu_sb": 0.5, "bit.mu_cb": 0.8})


@pytest.mark.parametrize("law", ["stribeck", "constant"])
def test_a_bit_started_on_its_band_edge_and_braking_enters_the_band(law):
    flat = rig_automaton(law)
    Dv = flat.parameters["bit.Dv"]
    parameters = {"Omega": Dv, "phi0": 0.0}  # no string torque: the friction brakes the bit
    result = simulate(
        flat,
        1.0,
        parameters=parameters,
        initial_state={"bit.omega": Dv},
        initial_mode=("run", "run", "slip", "run"),
        **TIGHT,
    )
    assert result.trace.edges[0] == "bit.slip->stick"
    assert result.trace[0].t_end < 1e-6


def test_a_state_that_leaves_its_mode_through_a_band_just_left_takes_that_edge():
    """A contact with no static friction (``Fs = 0``: a cell of a vertical well) at rest under a
    torque that starts with zero first and second derivatives: the guard ``T - Fs`` stays on
    its surface, so a band replaces it; the band is left on the guard's firing side with the
    state out of ``stick``'s invariant: the edge fires there (it used to stop the run with an
    invariant violation)."""
    automaton = HybridAutomaton(
        ["w"],
        [Mode("stick", {"w": "0"}, "t**3 <= Fs"), Mode("slip", {"w": "t**3"})],
        [Edge("stick", "slip", "t**3 - Fs", "rising")],
        parameters={"Fs": 0.0},
        initial_state={"w": 0.0},
    )
    for backend in ("compiled", "scipy"):
        with bounded():
            result = simulate(automaton, 1.0, backend=backend, **TIGHT)
        assert result.status == "completed"
        assert result.trace.edges == ["stick->slip"]
        switch = result.trace[0].t_end
        assert 0.0 < switch < 1e-2  # where t**3 leaves its band of 4*delta
        assert result.trajectory.y[0, -1] == pytest.approx((1.0 - switch**4) / 4, rel=1e-8)


# -- grazing guards -----------------------------------------------------------------------------
def oscillator(level, direction="rising"):
    """x = sin(t); the guard ``x - level`` (``level - x`` for a falling edge, so that the
    guard starts on the side it crosses from)."""
    guard = f"{level!r} - x" if direction == "falling" else f"x - {level!r}"
    return HybridAutomaton(
        ["x", "v"],
        [Mode("a", {"x": "v", "v": "-x"}), Mode("b", {"x": "v", "v": "-x"})],
        [Edge("a", "b", guard, direction)],
        initial_state={"x": 0.0, "v": 1.0},
    )


@pytest.mark.parametrize("direction", ["rising", "falling", "either"])
@pytest.mark.parametrize("level", [1.0, 1.0 - 1e-12])
def test_a_guard_that_grazes_its_surface_does_not_fire(level, direction):
    """``x = sin(t)`` touches ``x = 1`` tangentially (and dips within the zero tolerance below
    it): touching is not a crossing; the run goes on to its end."""
    with bounded():
        result = simulate(oscillator(level, direction), 4 * math.pi, **TIGHT)
    assert result.status == "completed" and result.trace.modes == ["a"]
    assert result.final_state["x"] == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("direction", ["rising", "falling", "either"])
def test_a_guard_that_just_crosses_its_surface_fires_where_it_crosses(direction):
    """``x = sin(t)`` goes ``1e-6`` beyond the level, for 0.003 time units, inside one step."""
    with bounded():
        result = simulate(oscillator(1.0 - 1e-6, direction), 4 * math.pi, **TIGHT)
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(math.asin(1 - 1e-6), abs=1e-7)


def grazing_drive() -> Subsystem:
    """A pipe top turning back and forth: angle ``A*sin(w*t)``."""
    return prescribed_motion("A*sin(w*t)", "A*w*cos(w*t)", {"A": 1.0, "w": 1.0}, "swing")


def swinging_bit():
    graph = PortGraph({"A": 1.0})
    graph.add("top", grazing_drive(), A="A").add("pipe", pipe(), k=1.0, c=0.0)
    graph.add("bit", bit()).add("wob", constant_wob())
    for end, node in (("top", "top"), ("bottom", "bit")):
        graph.connect(f"{node}.angle", f"pipe.angle_{end}")
        graph.connect(f"{node}.speed", f"pipe.speed_{end}")
    graph.connect("pipe.torque", "bit.string").connect("wob.force", "bit.wob")
    return graph.compose()


SWING = swinging_bit()


def test_a_bit_whose_torque_grazes_the_static_torque_stays_stuck():
    """The string torque ``k*A*sin(t)`` reaches ``Ts = 8`` exactly at its peaks and turns back:
    the stick guard ``|Te| - Ts`` grazes zero tangentially and the bit stays stuck."""
    with bounded():
        result = simulate(SWING, 20.0, parameters={"A": 8.0}, **TIGHT)
    assert result.status == "completed"
    assert {s.label["bit"] for s in result.trace} == {"stick"}


@pytest.mark.parametrize("excess, max_step", [(1e-2, math.inf), (1e-3, 0.1), (1e-6, 0.1)])
def test_a_bit_whose_torque_just_exceeds_the_static_torque_breaks_away(excess, max_step):
    """Above ``Ts`` by a fraction ``excess`` at the peaks, the bit breaks away where
    ``k*A*sin(t) = Ts``. A stuck bit driven by prescribed motion has a constant state, so the
    integrator's steps grow without bound: a short excursion needs a ``max_step`` below it
    (semantics.md, 'Crossings hidden inside one step')."""
    with bounded():
        result = simulate(
            SWING, 20.0, parameters={"A": 8.0 * (1 + excess)}, max_step=max_step, **TIGHT
        )
    assert result.trace.edges[0] == "bit.stick->transition"
    assert result.trace[0].t_end == pytest.approx(math.asin(1 / (1 + excess)), abs=1e-9)


@pytest.mark.xfail(
    strict=True,
    reason="documented limitation (semantics.md, 'What the check does not catch'): the "
    "hidden-crossing check evaluates the guard only at the extremum of a cubic Hermite model "
    "of the step; a stuck bit under prescribed motion has a constant state, so one step spans "
    "[1.11, pi] and the 0.09 s excursion of |Te| above Ts (by 0.1 %) is missed: the bit stays "
    "stuck with |Te| > Ts and no invariant check between events notices",
)
def test_a_short_excursion_above_the_static_torque_is_found_with_default_settings():
    result = simulate(SWING, 20.0, parameters={"A": 8.0 * (1 + 1e-3)}, **TIGHT)
    assert result.trace.edges[:1] == ["bit.stick->transition"]


def test_a_guard_tangent_to_high_order_at_a_segment_start_fires_only_after_crossing():
    """``x' = t**2*(t - 2)`` from ``x = 0``: the guard ``x`` and its first two derivatives
    vanish at the start (a band event watches it), then ``x`` dips below 0 and comes back up
    through 0 at ``t = 8/3``, where the rising edge fires."""
    system = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "t**2*(t - 2)"}), Mode("b", {"x": "0"})],
        [Edge("a", "b", "x", "rising")],
    )
    with bounded():
        result = simulate(system, 4.0, **TIGHT)
    assert result.trace.modes == ["a", "b"]
    assert result.trace[0].t_end == pytest.approx(8 / 3, abs=1e-8)


# -- cascades that never settle ------------------------------------------------------------------
def test_a_self_loop_whose_reset_keeps_its_guard_past_the_surface_is_stopped():
    runaway = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "0"})],
        [Edge("a", "a", "x", "rising", reset={"x": "x + 1"}, name="again")],
        initial_state={"x": 1.0},
    )
    with bounded(), pytest.raises(ZenoError, match=r"did not settle after 100 edges") as caught:
        simulate(runaway, 1.0)
    stop = caught.value
    assert stop.result.status == "zeno" and "again" in stop.message
    assert stop.result.counters.n_transitions == 100
    assert stop.result.final_state["x"] == pytest.approx(101.0)


def chaser(name: str, chase: bool) -> Subsystem:
    """Modes ``up`` (output +level) and ``down`` (-level). A chaser goes to the sign of its
    input, an evader to the opposite sign; both only ever fire at entry (their guards are
    constants once the input is resolved)."""
    go_down, go_up = ("-u", "u") if chase else ("u", "-u")
    automaton = HybridAutomaton(
        [],
        [Mode("up", {}, outputs={"out": "level"}), Mode("down", {}, outputs={"out": "-level"})],
        [Edge("up", "down", go_down, "rising"), Edge("down", "up", go_up, "rising")],
        parameters={"level": 1.0},
        inputs=["u"],
        outputs={"out": None},
        name=name,
    )
    return Subsystem(
        automaton, [*inputs(u="dimensionless"), *outputs(out="dimensionless")], type_name=name
    )


def test_a_cascade_across_components_that_never_settles_is_stopped():
    """Two components each switch on the other's output, one chasing, one evading: at ``t =
    0`` they take edges for ever. The cascade limit stops it and names the edges."""
    graph = PortGraph()
    graph.add("chaser", chaser("chaser", True)).add("evader", chaser("evader", False))
    graph.connect("chaser.out", "evader.u").connect("evader.out", "chaser.u")
    ring = HybridAutomaton(["clock"], [Mode("run", {"clock": "1"})])  # something to integrate
    clock = Subsystem(ring, [], type_name="clock")
    graph.add("clock", clock)
    with bounded(), pytest.raises(ZenoError, match="cascade") as caught:
        simulate(graph.compose(), 1.0, max_cascade=50)
    stop = caught.value
    assert stop.result.status == "zeno" and stop.result.t_final == 0.0
    assert "chaser." in stop.message and "evader." in stop.message
    assert stop.result.counters.n_transitions == 50


def test_a_long_cascade_limit_still_ends_quickly():
    edges = [Edge("a", "b", "x", "rising"), Edge("b", "a", "x", "rising")]
    ping = HybridAutomaton(
        ["x"], [Mode("a", {"x": "1"}), Mode("b", {"x": "1"})], edges, initial_state={"x": 1.0}
    )
    with bounded(), pytest.raises(ZenoError, match="cascade"):
        simulate(ping, 1.0, max_cascade=20_000)


# -- a crossing inside the step where scipy stopped for another event ---------------------------
def dip_and_step():
    """``x = (t - 1)**2 - 0.01`` dips below 0 on ``(0.9, 1.1)``, inside one integration step
    (the flow is a polynomial, so steps are long); ``y = t - 1.05`` crosses 0 at ``1.05``."""
    return HybridAutomaton(
        ["x", "y"],
        [
            Mode("a", {"x": "2*(t - 1)", "y": "1"}),
            Mode("b", {"x": "0", "y": "0"}),
            Mode("c", {"x": "0", "y": "0"}),
        ],  # fmt: skip
        [Edge("a", "b", "x", "falling"), Edge("a", "c", "y", "rising")],
        initial_state={"x": 1 - 0.01, "y": -1.05},
    )


def test_the_dip_alone_is_found():
    """Without the second guard the dip is a crossing hidden inside a step, which the
    simulator finds (semantics.md, 'Crossings hidden inside one step')."""
    alone = HybridAutomaton(
        ["x"],
        [Mode("a", {"x": "2*(t - 1)"}), Mode("b", {"x": "0"})],
        [Edge("a", "b", "x", "falling")],
        initial_state={"x": 1 - 0.01},
    )
    result = simulate(alone, 3.0, **TIGHT)
    assert result.trace[0].t_end == pytest.approx(0.9, abs=1e-10)


def test_a_crossing_inside_the_step_of_another_event_is_located():
    result = simulate(dip_and_step(), 3.0, **TIGHT)
    assert result.trace.edges == ["a->b"]
    assert result.trace[0].t_end == pytest.approx(0.9, abs=1e-9)


RIG_CASE = {
    "Omega": 14.0, "phi0": 0.0, "Wob0": 2.0, "pipe.k": 1.6487212707001282, "pipe.c": 0.0,
    "bit.Jb": 0.1353352832366127, "bit.cb": 0.0, "bit.Dv": 6.14421235332821e-06,
    "bit.Rb": 1.0666666666666667, "bit.mu_sb": 0.9375, "bit.mu_cb": 0.5,
    "bit.gamma_b": 0.36787944117144233,
}  # fmt: skip
"""Found by tests/test_properties_hybrid.py: a bit on a rig comes back into its band with
``|Te| > Ts`` and enters transition backwards; within the next step ``|Te|`` falls to ``Ts``
(transition->stick is located) while ``|omega|`` went through ``Dv`` and back."""


def test_the_bit_case_runs_with_a_small_max_step():
    """The documented workaround: a ``max_step`` below the excursion."""
    result = simulate(rig_automaton("stribeck"), 3.0, parameters=RIG_CASE, max_step=1e-3, **TIGHT)
    assert result.trace.edges[:4] == [
        "bit.stick->transition", "bit.transition->slip", "bit.slip->transition",
        "bit.transition->slip",
    ]  # fmt: skip
    assert result.trace[3].t_end == pytest.approx(1.72467301, abs=1e-7)


def test_the_bit_takes_transition_to_slip_inside_a_step_that_ends_elsewhere():
    result = simulate(rig_automaton("stribeck"), 3.0, parameters=RIG_CASE, **TIGHT)
    assert result.trace[3].edge == "bit.transition->slip"
    assert result.trace[3].t_end == pytest.approx(1.72467301, abs=1e-7)


def test_a_ball_at_rest_on_the_floor_is_zeno_at_once_not_after_falling_through_it():
    from conftest import EXAMPLES

    from hybridrill import loads_model

    text = (EXAMPLES / "bouncing_ball.toml").read_text().replace("h = 1.0", "h = 0.0")
    with pytest.raises(ZenoError, match="edge 'impact' leaves the state where it fires") as caught:
        loads_model(text).simulate(t_end=10.0)
    result = caught.value.result
    assert result.t_final == 0.0 and result.final_state == {"h": 0.0, "v": 0.0}


def test_a_mode_entered_past_its_own_exit_is_warned_of(tmp_path, capsys):
    """Static torque below the kinetic one: the bit enters slip at rest, decelerates at once and
    turns backwards; the run completes, and the command line says why it is wrong."""
    from conftest import EXAMPLES

    from hybridrill import load_model, loads_model
    from hybridrill.analysis import unfired_guards
    from hybridrill.cli import main

    good = (EXAMPLES / "spring_bit.toml").read_text()
    text = good.replace("Ts = 8.0", "Ts = 3.0").replace('"0 < Tc < Ts", ', "")
    result = loads_model(text).simulate()
    found = unfired_guards(result, 1e-10)
    assert result.status == "completed" and min(result.y[2]) < 0  # backwards
    assert found[0].startswith("at t = 2.56849315068 mode 'slip' began on the guard of edge ")
    assert "'slip->stick' (w_b = 0, falling)" in found[0]
    assert unfired_guards(load_model(EXAMPLES / "spring_bit.toml").simulate(), 1e-10) == []
    path = tmp_path / "backwards.toml"
    path.write_text(text)
    assert main(["run", str(path)]) == 0
    err = capsys.readouterr().err
    assert f"hybridrill: warning: {path}: at t = 2.56849315068 mode 'slip'" in err

"""The time-stepping solver (``solver="stepping"``): events captured at the end of fixed steps
by the same edge rules, checked against closed forms and against the event-driven loop as the
step is refined."""

import importlib
import math

import numpy as np
import pytest
from conftest import EXAMPLES

from hybridrill import Edge, HybridAutomaton, Mode, ModelError, PortGraph, load_model, simulate
from hybridrill.components import field_string, synthetic_geometry
from hybridrill.components.field import stable_step
from hybridrill.ports import Subsystem


def impacts(h0: float, g: float, e: float, t_end: float) -> list[float]:
    """The impact times before ``t_end`` of a ball dropped from ``h0`` (closed form)."""
    t = math.sqrt(2 * h0 / g)
    speed = g * t
    times = []
    while t < t_end:
        times.append(t)
        speed *= e
        t += 2 * speed / g
    return times


@pytest.mark.parametrize("dt", [1e-3, 1e-4])
def test_the_bouncing_ball_impacts_come_within_a_step_of_the_closed_form(dt):
    ball = load_model(EXAMPLES / "bouncing_ball.toml")
    result = ball.simulate(t_end=3.0, solver="stepping", dt=dt)
    found = result.trace.times("impact")
    expected = impacts(1.0, 9.81, 0.8, 3.0)
    assert len(found) == len(expected)  # one impact each: the edge is not taken again at once
    # recorded at the end of the step of the crossing; the overshoots add up a little
    assert np.max(np.abs(found - expected)) < 3 * dt
    assert round(3.0 / dt) - 1 <= result.counters.n_steps <= round(3.0 / dt)


def test_the_paper_s_string_converges_to_the_event_driven_run():
    """The stick-slip case of the paper (Omega = 16): the same edges as the event-driven run,
    at times that approach its times as the step shrinks."""
    model = load_model(EXAMPLES / "navarro2004.toml")
    exact = [(v.t_end, v.edge) for v in model.simulate(t_end=40.0).trace if v.edge]
    errors = []
    for dt in (1e-3, 1e-4):
        run = model.simulate(t_end=40.0, solver="stepping", dt=dt)
        captured = [(v.t_end, v.edge) for v in run.trace if v.edge]
        assert [e for _, e in captured] == [e for _, e in exact]
        errors.append(max(abs(a - b) for (a, _), (b, _) in zip(captured, exact)))
        assert errors[-1] < 2 * dt
    assert errors[1] < errors[0] / 5


def test_a_field_string_converges_to_the_event_driven_run():
    """Twenty cells on the wall from rest: the first breakaway of each contact cell, by the
    event-driven loop and by the time-stepping solver at two steps."""
    geometry = synthetic_geometry(2500.0)
    model = field_string(geometry, 20).compose()
    exact = simulate(model, 3.0, dense=False)

    def first(result, cell):
        return result.trace.times(f"{cell}.stick->transition")[0]

    cells = [f"cell{i}" for i in range(13, 19)]  # on the wall, and broken away by t = 3 s
    step = stable_step(geometry, 20)
    errors = []
    for dt in (step / 4, step / 40):
        run = simulate(model, 3.0, solver="stepping", dt=dt)
        errors.append(max(abs(first(run, c) - first(exact, c)) for c in cells))
    assert errors[0] < 10 * step / 4
    assert errors[1] < errors[0] / 3


def test_records_are_thinned_to_the_budget_and_end_at_t_end(monkeypatch):
    simulate_module = importlib.import_module("hybridrill.simulate")
    ball = load_model(EXAMPLES / "bouncing_ball.toml")
    monkeypatch.setattr(simulate_module, "STEPPING_BYTES", 8 * 3 * 100)  # 100 points of 2 states
    run = ball.simulate(t_end=1.0, solver="stepping", dt=1e-3)
    assert 100 <= len(run.trajectory.t) <= 102
    assert run.trajectory.t[-1] == pytest.approx(1.0)
    assert run.trajectory.t[0] == 0.0


def clock() -> Subsystem:
    """``x = -sin(t)``: a self-loop at every upward zero crossing of ``x`` (t = pi, 3 pi, ...)."""
    automaton = HybridAutomaton(
        ["x", "v"],
        [Mode("on", {"x": "v", "v": "-x"})],
        [Edge("on", "on", "x", "rising", name="tick")],
        initial_state={"x": 0.0, "v": -1.0},
        name="clock",
    )
    return Subsystem(automaton, [], type_name="clock")


def test_full_transition_records_are_emptied_in_the_middle_of_a_step():
    """200 clocks tick at the same steps; the transition records (8,192 rows) fill up in the
    middle of a step's captures, which go on after they are emptied: every tick is kept."""
    graph = PortGraph()
    for k in range(200):
        graph.add(f"c{k}", clock())
    run = simulate(graph.compose(), 320.0, solver="stepping", dt=2e-3)
    ticks = np.sort(run.trace.times())
    n = len([k for k in range(60) if math.pi + 2 * math.pi * k < 320.0])
    assert len(ticks) == 200 * n > 8192
    expected = np.repeat(math.pi + 2 * math.pi * np.arange(n), 200)
    assert np.max(np.abs(ticks - expected)) < 2 * 2e-3


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"solver": "stepping"}, "needs its step: dt > 0"),
        ({"solver": "stepping", "dt": -1.0}, "dt"),
        ({"solver": "stepping", "dt": math.nan}, "dt"),
        ({"solver": "steps", "dt": 1e-3}, "unknown solver 'steps'"),
    ],
)
def test_bad_stepping_settings_are_refused(settings, message):
    ball = load_model(EXAMPLES / "bouncing_ball.toml")
    with pytest.raises(ModelError, match=message):
        ball.simulate(t_end=1.0, **settings)

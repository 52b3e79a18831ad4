"""Simulations against closed-form results: the 1-DOF stick-slip oscillator, the bouncing
ball, and a thermostat with hysteresis."""

import math
import time

import numpy as np
import pytest
from conftest import EXAMPLES
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from hybridrill import Edge, HybridAutomaton, Mode, ZenoError, simulate
from hybridrill.io.modelfile import load_model

TIGHT = dict(rtol=1e-10, atol=1e-12)


# -- the 1-DOF stick-slip oscillator ---------------------------------------------------------
def oscillator_closed_form(J, k, Ts, Tc, Omega):
    w0 = math.sqrt(k / J)
    D = (Ts - Tc) / k
    stick = 2 * (Ts - Tc) / (k * Omega)
    slip = (math.pi + 2 * math.atan(Omega / (w0 * D))) / w0
    peak = Omega + math.sqrt(Omega**2 + (Ts - Tc) ** 2 / (k * J))
    return stick, slip, peak


def check_oscillator(model, parameters, cycles=2):
    p = {**model.parameters, **parameters}
    stick, slip, peak = oscillator_closed_form(p["J"], p["k"], p["Ts"], p["Tc"], p["Omega"])
    first = p["Ts"] / (p["k"] * p["Omega"])
    t_end = first + (cycles + 0.5) * (stick + slip)
    result = model.simulate(parameters=parameters, t_end=t_end, **TIGHT)
    trace = result.trace
    assert result.status == "completed"
    assert trace.modes[:2] == ["stick", "slip"]
    assert trace[0].duration == pytest.approx(first, rel=1e-6)
    # every complete stick after the first, and every complete slip
    complete = trace[1:-1]
    assert len(complete) >= 2 * cycles
    for segment in complete:
        expected = stick if segment.mode == "stick" else slip
        assert segment.duration == pytest.approx(expected, rel=1e-6), segment
    for segment in complete:
        if segment.mode != "slip":
            continue
        best = minimize_scalar(
            lambda s: -result(s)[2],
            bounds=(segment.t_start, segment.t_end),
            method="bounded",
            options={"xatol": 1e-10 * segment.t_end},
        )
        assert -best.fun == pytest.approx(peak, rel=1e-6)
    return result


def test_oscillator_example_file():
    model = load_model(EXAMPLES / "spring_bit.toml")
    result = check_oscillator(model, {}, cycles=4)
    # in stick the bit does not move, in slip it only moves forward
    for segment in result.trace:
        if segment.mode == "stick":
            assert segment.x_end[1] == segment.x_start[1]


@given(
    J=st.floats(0.005, 0.2),
    k=st.floats(0.02, 1.0),
    Tc=st.floats(0.5, 10.0),
    excess=st.floats(0.05, 2.0),
    Omega=st.floats(0.5, 30.0),
)
def test_oscillator_closed_form(J, k, Tc, excess, Omega):
    model = load_model(EXAMPLES / "spring_bit.toml")
    check_oscillator(model, dict(J=J, k=k, Tc=Tc, Ts=Tc * (1 + excess), Omega=Omega))


# -- the bouncing ball -----------------------------------------------------------------------
def ball(e, g=9.81, h0=1.0):
    return HybridAutomaton(
        ["h", "v"],
        [Mode("fall", {"h": "v", "v": "-g"})],
        [Edge("fall", "fall", "h", "falling", reset={"v": "-e*v"})],
        parameters={"g": g, "e": e},
        initial_state={"h": h0, "v": 0.0},
    )


def impact_times(e, g, h0, n):
    t1 = math.sqrt(2 * h0 / g)
    v1 = g * t1
    times = [t1]
    for i in range(1, n):
        times.append(times[-1] + 2 * e**i * v1 / g)
    accumulation = t1 + 2 * e * v1 / (g * (1 - e))
    return np.array(times), accumulation


@pytest.mark.parametrize("e", [0.5, 0.8, 0.95])
def test_bouncing_ball_impacts_and_zeno(e):
    g, h0 = 9.81, 1.0
    _, accumulation = impact_times(e, g, h0, 1)
    start = time.perf_counter()
    with pytest.raises(ZenoError) as caught:
        simulate(ball(e, g, h0), accumulation + 1.0, **TIGHT)
    wall = time.perf_counter() - start
    assert wall < 10.0
    result = caught.value.result
    assert result.status == "zeno"
    assert "fall->fall" in result.message
    impacts = result.trace.times("fall->fall")
    assert len(impacts) >= 20
    expected, _ = impact_times(e, g, h0, len(impacts))
    # every impact kept, and each where the geometric series puts it
    np.testing.assert_allclose(impacts, expected, rtol=0, atol=1e-8)
    assert result.t_final <= accumulation + 1e-8
    assert result.t_final > accumulation - 1e-2


def test_bouncing_ball_before_accumulation_completes():
    e, g, h0 = 0.8, 9.81, 1.0
    expected, accumulation = impact_times(e, g, h0, 5)
    result = simulate(ball(e, g, h0), expected[-1] + 0.01, **TIGHT)
    assert result.status == "completed"
    np.testing.assert_allclose(result.trace.times(), expected, rtol=0, atol=1e-8)
    # right-continuous at each impact: the velocity after the reset
    first = result.trace[0].t_end
    assert result(first)[1] == pytest.approx(e * g * expected[0], rel=1e-8)
    assert result(first - 1e-9)[1] == pytest.approx(-g * expected[0], rel=1e-8)


# -- a thermostat with hysteresis ------------------------------------------------------------
def test_thermostat_switching_times():
    a, q, env, low, high = 0.3, 12.0, 10.0, 18.0, 22.0
    thermostat = HybridAutomaton(
        ["T"],
        [Mode("off", {"T": "-a*(T - env)"}), Mode("on", {"T": "-a*(T - env) + q"})],
        [
            Edge("on", "off", "T - high", "rising"),
            Edge("off", "on", "T - low", "falling"),
        ],
        parameters=dict(a=a, q=q, env=env, high=high, low=low),
        initial_mode="on",
        initial_state={"T": low},
    )
    result = simulate(thermostat, 60.0, **TIGHT)
    hot = env + q / a
    heating = math.log((low - hot) / (high - hot)) / a
    cooling = math.log((high - env) / (low - env)) / a
    complete = result.trace[:-1]
    assert len(complete) >= 6
    for segment in complete:
        expected = heating if segment.mode == "on" else cooling
        assert segment.duration == pytest.approx(expected, rel=1e-8)

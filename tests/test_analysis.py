"""Mode-trace analysis, metrics and classification, and `hybridrill analyze`."""

import json
import math

import pytest
from conftest import EXAMPLES

from hybridrill import load_model
from hybridrill.analysis import (
    classify,
    compare_runs,
    component_phases,
    model_metrics,
    trace_statistics,
)
from hybridrill.cli import main

NAVARRO = EXAMPLES / "navarro2004.toml"


@pytest.fixture(scope="module")
def navarro():
    return load_model(NAVARRO)


def test_trace_statistics_of_the_oscillator_match_the_closed_form():
    model = load_model(EXAMPLES / "spring_bit.toml")
    result = model.simulate(t_end=100.0)
    p = model.parameters
    stick = 2 * (p["Ts"] - p["Tc"]) / (p["k"] * p["Omega"])
    stats = trace_statistics(component_phases(result.trace, "main"))
    assert stats["dwell"]["stick"]["mean"] == pytest.approx(stick, rel=1e-8)
    assert stats["dwell"]["stick"]["std"] == pytest.approx(0.0, abs=1e-7)
    assert stats["transitions"] == {"stick": {"slip": 13}, "slip": {"stick": 13}}
    assert sum(stats["time_in_mode"].values()) == pytest.approx(100.0)
    w0, D = math.sqrt(p["k"] / p["J"]), (p["Ts"] - p["Tc"]) / p["k"]
    slip = (math.pi + 2 * math.atan(p["Omega"] / (w0 * D))) / w0
    assert stats["period"]["mean"] == pytest.approx(stick + slip, rel=1e-8)
    assert stats["period"]["cv"] < 1e-8


@pytest.mark.parametrize(
    "parameters, t_end, expected",
    [
        ({}, 100.0, "stick_slip"),
        ({"Omega": 17.0}, 100.0, "steady_slip"),
        ({"Wob0": 0.1472}, 100.0, "steady_slip"),
        ({"Omega": 16.0}, 4.0, "stuck"),  # the bit has not broken away yet
    ],
)
def test_classification(navarro, parameters, t_end, expected):
    result = navarro.simulate(parameters=parameters, t_end=t_end)
    metrics = model_metrics(navarro, result)
    assert metrics["classification"] == expected
    assert classify(result, metrics) == expected


def test_unfinished_runs_are_classified_so(navarro):
    from hybridrill import SimulationStopped

    with pytest.raises(SimulationStopped) as caught:
        navarro.simulate(t_end=100.0, max_events=10)
    result = caught.value.result
    assert classify(result, model_metrics(navarro, result)) == "unfinished"


def test_limit_cycle_metrics(navarro):
    metrics = model_metrics(navarro, navarro.simulate())
    assert metrics["return_map"]["converged"] is True
    assert metrics["period_cv"] < 1e-3
    assert metrics["speed_ratio"] == pytest.approx(metrics["bit_speed_max"] / 16.0, rel=1e-2)
    assert metrics["torque_fluctuation_T_b"] > 0.3


def test_compare_remedy_off_and_on(navarro):
    off, on = navarro.simulate(), navarro.simulate(parameters={"ka": 0.01, "ca": 0.07})
    report = compare_runs(navarro, off, navarro, on)
    assert report["a"]["classification"] == "stick_slip"
    assert report["b"]["classification"] == "steady_slip"
    assert report["difference"]["stick_fraction"] == pytest.approx(-report["a"]["stick_fraction"])
    assert 0 < report["first_divergence"] < 10


def test_analyze_command(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    for path, extra in ((a, []), (b, ["--set", "Kw=0.1"])):
        assert main(["run", str(NAVARRO), "--json", *extra]) == 0
        path.write_text(capsys.readouterr().out)
    assert main(["analyze", str(a), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["components"]) == {"pid", "bit"}
    assert report["components"]["bit"]["transitions"]["slip"]["stick"] >= 15
    assert report["metrics"]["classification"] == "stick_slip"
    assert main(["analyze", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    assert "stick_fraction" in out and "part at t =" in out
    broken = tmp_path / "broken.json"
    broken.write_text('{"segments": [{"t_start": 0}]}')
    assert main(["analyze", str(broken)]) == 2
    assert "segments[0]: expected t_start, t_end and mode" in capsys.readouterr().err


def test_plot_command(tmp_path, capsys):
    png = tmp_path / "run.png"
    assert (
        main(["plot", str(NAVARRO), "--set", "Omega=17", "--t-end", "30", "--out", str(png)]) == 0
    )
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
    ball = tmp_path / "ball.png"
    assert main(["plot", str(EXAMPLES / "bouncing_ball.toml"), "--out", str(ball)]) == 3
    assert ball.exists()
    capsys.readouterr()


def test_metrics_without_the_trajectory_are_the_same(navarro, capsys):
    from hybridrill.analysis import Recorder

    full = model_metrics(navarro, navarro.simulate())
    recorder = Recorder(navarro)
    light_run = navarro.simulate(dense=False, observe=recorder)
    assert all(piece.sol is None for piece in light_run.trajectory.pieces)
    assert model_metrics(navarro, light_run, recorder=recorder) == full
    assert main(["run", str(NAVARRO), "--json", "--no-trajectory"]) == 0
    assert json.loads(capsys.readouterr().out)["metrics"] == json.loads(json.dumps(full))

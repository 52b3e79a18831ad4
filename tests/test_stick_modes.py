"""Stick-slip metrics for any model: ``[analysis] stick_modes`` and ``speed``, the belt example
against its closed form, ``not_applicable`` for a model without stuck modes, the bit unchanged."""

import json
import math
import re

import pytest
from conftest import EXAMPLES

from hybridrill import ModelError, load_model
from hybridrill.analysis import classify, model_metrics, stick_modes
from hybridrill.cli import main
from hybridrill.io.modelfile import loads_model
from hybridrill.sweep import Sweep, parse_grid, read_rows

BELT = EXAMPLES / "belt.toml"
NAVARRO = EXAMPLES / "navarro2004.toml"
THERMOSTAT = EXAMPLES / "thermostat.toml"


@pytest.fixture(scope="module")
def belt():
    return load_model(BELT)


@pytest.fixture(scope="module")
def belt_run(belt):
    return belt.simulate(backend="scipy")


def belt_cycle(p):
    """The belt's first stick, stick and slip times, and its least speed, in closed form."""
    D, w = (p["Fs"] - p["Fk"]) / p["k"], math.sqrt(p["k"] / p["m"])
    first = p["Fs"] / (p["k"] * p["vb"])
    slip = (2 * math.pi - 2 * math.atan(D * w / p["vb"])) / w
    return first, 2 * D / p["vb"], slip, -math.hypot(p["vb"], D * w)


def stuck_time(p, window):
    """Time stuck in ``window``: the stuck intervals [0, first], then a stick of ``stick``
    after every slip of ``slip``, each cut to the window."""
    first, stick, slip, _ = belt_cycle(p)
    intervals, start, end = [], 0.0, first
    while start < window[1]:
        intervals.append((start, end))
        start = end + slip
        end = start + stick
    return sum(max(0.0, min(b, window[1]) - max(a, window[0])) for a, b in intervals)


@pytest.mark.parametrize("window", [None, (3.0, 17.5), (10.0, 40.0)])
def test_belt_stick_fraction_matches_the_closed_form(belt, belt_run, window):
    metrics = model_metrics(belt, belt_run, window)
    t0, t1 = window or (20.0, 40.0)
    assert metrics["window"] == [t0, t1]
    expected = stuck_time(belt.parameters, (t0, t1)) / (t1 - t0)
    assert metrics["stick_fraction"] == pytest.approx(expected, abs=1e-8)


def test_belt_period_speed_and_classification(belt, belt_run):
    _, stick, slip, lowest = belt_cycle(belt.parameters)
    metrics = model_metrics(belt, belt_run)
    assert metrics["period"] == pytest.approx(stick + slip, rel=1e-8)
    assert metrics["bit_speed_max"] == pytest.approx(belt.parameters["vb"], rel=1e-9)
    assert metrics["bit_speed_min"] == pytest.approx(lowest, rel=1e-6)
    assert metrics["classification"] == classify(belt_run, metrics) == "stick_slip"
    assert metrics["return_map"]["converged"] is True
    stuck = model_metrics(belt, belt.simulate(backend="scipy", t_end=2.0))
    assert stuck["classification"] == "stuck"  # before the first breakaway


def test_belt_without_trajectory_and_in_a_sweep(belt, belt_run, tmp_path, capsys):
    code = main(["run", str(BELT), "--backend", "scipy", "--no-trajectory", "--json"])
    assert code == 0
    light = json.loads(capsys.readouterr().out)["metrics"]
    assert light["stick_fraction"] == pytest.approx(model_metrics(belt, belt_run)["stick_fraction"])
    out = tmp_path / "belt.csv"
    grids = [parse_grid("vb=0.2:0.3:2")]
    Sweep(str(BELT), grids, str(out), t_end=20.0, settings={"backend": "scipy"}).run()
    rows = {float(r["vb"]): r for r in read_rows(out)[1]}
    assert {r["classification"] for r in rows.values()} == {"stick_slip"}
    expected = stuck_time(belt.parameters, (10.0, 20.0)) / 10.0
    assert float(rows[0.2]["stick_fraction"]) == pytest.approx(expected, abs=1e-8)


def test_defaults_the_bit_and_a_raw_stick_mode():
    assert stick_modes(load_model(NAVARRO)) == ("bit", ("stick",))
    assert stick_modes(load_model(EXAMPLES / "spring_bit.toml")) == ("main", ("stick",))
    assert stick_modes(load_model(THERMOSTAT)) is None
    text = BELT.read_text().replace('stick_modes = ["stick"]\n', "")
    assert stick_modes(loads_model(text)) == ("main", ("stick",))


def test_the_library_bit_is_unchanged_when_named():
    default = load_model(NAVARRO)
    text = NAVARRO.read_text() + '\n[analysis]\nstick_modes = ["bit.stick"]\nspeed = "omega_b"\n'
    named = loads_model(text)
    assert stick_modes(named) == ("bit", ("stick",))
    run = default.simulate(backend="scipy", t_end=30.0)
    assert model_metrics(named, run) == model_metrics(default, run)
    none = loads_model(NAVARRO.read_text() + "\n[analysis]\nstick_modes = []\n")
    assert stick_modes(none) is None and model_metrics(none, run) == {}
    assert classify(run, {}) == "not_applicable"


def test_thermostat_is_not_applicable(tmp_path, capsys):
    thermostat = load_model(THERMOSTAT)
    run = thermostat.simulate(backend="scipy", t_end=20.0)
    assert model_metrics(thermostat, run) == {}
    assert classify(run, model_metrics(thermostat, run)) == "not_applicable"
    out, png = tmp_path / "t.csv", tmp_path / "t.png"
    command = ["sweep", str(THERMOSTAT), "--grid", "a=0.2:0.3:2", "--grid", "q=10:12:2"]
    command += ["--t-end", "20", "--backend", "scipy", "--out", str(out), "--plot", str(png)]
    assert main(command) == 0
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "no stuck modes" in warnings[0]
    assert {r["classification"] for r in read_rows(out)[1]} == {"not_applicable"}
    assert png.read_bytes()[:4] == b"\x89PNG"


RAW_ERRORS = [
    ('stick_modes = ["stik"]', "stick_modes", "unknown mode 'stik' (did you mean 'stick'?)"),
    ('stick_mode = ["stick"]', "stick_mode", "unknown key 'stick_mode'"),
    ('speed = "vv"', "speed", "unknown signal 'vv'"),
    ('stick_modes = "stick"', "stick_modes", "expected an array of strings"),
]


@pytest.mark.parametrize("line, key, message", RAW_ERRORS)
def test_a_bad_analysis_table_is_refused_naming_file_and_key(tmp_path, capsys, line, key, message):
    path = tmp_path / "bad.toml"
    text = BELT.read_text().replace('stick_modes = ["stick"]', line)
    path.write_text(text.replace('speed = "v"', "") if "speed" in line else text)
    with pytest.raises(ModelError) as caught:
        load_model(path)
    assert caught.value.file == str(path) and caught.value.path == ("analysis", key)
    assert message in str(caught.value)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and f"analysis.{key}" in err


@pytest.mark.parametrize(
    "modes, message",
    [
        ('["bit.stik"]', "unknown mode 'stik' (did you mean 'stick'?)"),
        ('["bti.stick"]', "unknown component 'bti' (did you mean 'bit'?)"),
        ('["stick"]', "expected a component's mode, component.mode"),
        ('["bit.stick", "pid.linear"]', "of one component, got modes of bit, pid"),
    ],
)
def test_component_stick_modes_are_checked(modes, message):
    text = NAVARRO.read_text() + f"\n[analysis]\nstick_modes = {modes}\n"
    with pytest.raises(ModelError, match=re.escape(message)) as caught:
        loads_model(text, file="navarro.toml")
    assert caught.value.path == ("analysis", "stick_modes")

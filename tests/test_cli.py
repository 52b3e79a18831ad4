"""The command line: run, check, show; JSON and CSV output; exit codes; errors without
tracebacks."""

import csv
import json
import subprocess
import sys

import pytest
from conftest import EXAMPLES

from hybridrill.cli import main

MODEL = str(EXAMPLES / "spring_bit.toml")

BALL = """
[model]
name = "ball"
[parameters]
g = 9.81
e = 0.8
[automaton]
states = ["h", "v"]
initial_state = { h = 1.0, v = 0.0 }
[automaton.modes.fall]
flow = { h = "v", v = "-g" }
[[automaton.edges]]
source = "fall"
target = "fall"
guard = "h"
direction = "falling"
reset = { v = "-e*v" }
[simulation]
t_end = 10.0
"""


def run(capsys, *args):
    try:
        code = main(list(args))
    except SystemExit as exit:  # argparse's own errors
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err


def test_run_prints_a_summary(capsys):
    code, out, err = run(capsys, "run", MODEL)
    assert code == 0 and err == ""
    assert "completed at t = 60" in out
    assert "stick->slip" in out


def test_run_json_has_the_stable_keys(capsys):
    code, out, _ = run(capsys, "run", MODEL, "--json", "--set", "Omega=10", "--t-end", "30")
    assert code == 0
    doc = json.loads(out)
    for key in (
        "model",
        "parameters",
        "t_end",
        "status",
        "message",
        "n_events",
        "n_rhs",
        "timing",
        "segments",
        "final_state",
        "metrics",
    ):
        assert key in doc
    assert doc["model"] == "spring-driven-bit"
    assert doc["parameters"]["Omega"] == 10.0
    assert doc["t_end"] == 30.0 and doc["status"] == "completed" and doc["message"] == ""
    assert set(doc["timing"]) == {"compile_s", "simulate_s"}
    first = doc["segments"][0]
    assert set(first) >= {"t_start", "t_end", "mode", "edge"}
    assert first["mode"] == {"main": "stick"} and first["edge"] == "stick->slip"
    assert first["t_end"] == pytest.approx(8.0 / (0.073 * 10.0))
    assert doc["segments"][-1]["edge"] is None
    assert doc["n_events"] == len(doc["segments"]) - 1
    assert doc["final_state"]["phi_r"] == pytest.approx(300.0)
    # a raw automaton's mode `stick` is its stuck mode; it names no speed ([analysis] speed)
    metrics = doc["metrics"]
    assert metrics["classification"] == "stick_slip" and metrics["window"] == [15.0, 30.0]
    assert metrics["n_stick_phases"] == 1 and metrics["bit_speed_max"] is None


def test_run_tolerances_and_method(capsys):
    code, out, _ = run(
        capsys, "run", MODEL, "--json", "--rtol", "1e-6", "--atol", "1e-8", "--method", "RK45"
    )
    assert code == 0
    coarse = json.loads(out)
    _, out, _ = run(capsys, "run", MODEL, "--json")
    assert coarse["n_rhs"] != json.loads(out)["n_rhs"]


def test_run_csv(tmp_path, capsys):
    target = tmp_path / "run.csv"
    code, _, _ = run(capsys, "run", MODEL, "--csv", str(target), "--dt", "0.5")
    assert code == 0
    rows = list(csv.reader(target.open()))
    assert rows[0] == ["t", "phi_r", "phi_b", "w_b", "mode"]
    assert len(rows) == 1 + 121
    assert rows[1] == ["0.0", "0.0", "0.0", "0.0", "stick"]
    assert float(rows[-1][0]) == 60.0
    assert {r[4] for r in rows[1:]} == {"stick", "slip"}


def test_zeno_run_exits_3_and_keeps_its_output(tmp_path, capsys):
    ball = tmp_path / "ball.toml"
    ball.write_text(BALL)
    code, out, err = run(
        capsys, "run", str(ball), "--json", "--csv", str(tmp_path / "b.csv"), "--dt", "0.01"
    )
    assert code == 3
    doc = json.loads(out)
    assert doc["status"] == "zeno"
    assert "fall->fall" in doc["message"]
    assert len(doc["segments"]) > 20
    assert "run stopped early (zeno)" in err
    assert (tmp_path / "b.csv").exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["run", MODEL, "--set", "Omga=1"], "unknown parameter"),
        (["run", MODEL, "--set", "Omega"], "expected NAME=NUMBER"),
        (["run", MODEL, "--set", "Omega=fast"], "expected NAME=NUMBER"),
        (["run", MODEL, "--set", "Omega=nan"], "expected NAME=NUMBER"),
        (["run", MODEL, "--set", "J=-1"], "--set J=-1: the parameters must satisfy J > 0"),
        (
            ["sweep", MODEL, "--grid", "Omega=1:2:2", "--set", "J=-1", "--out", "x.csv"],
            "--set J=-1",
        ),
        (["run", MODEL, "--rtol", "-1"], "expected a positive number"),
        (["run", MODEL, "--csv", "x.csv"], "--csv needs --dt"),
        (["run", MODEL, "--t-end", "-5"], "t_end"),
        (["run", "missing.toml"], "cannot read the model file"),
        (["check", "missing.toml"], "cannot read the model file"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, message):
    code, out, err = run(capsys, *args)
    assert code == 2
    assert out == ""
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_check_and_show(capsys):
    code, out, _ = run(capsys, "check", MODEL)
    assert code == 0 and "ok" in out and "2 modes" in out
    code, out, _ = run(capsys, "show", MODEL)
    assert code == 0
    assert "mode slip" in out and "dw_b/dt = (-Tc + k*(-phi_b + phi_r))/J" in out
    assert "edge slip->stick" in out and "reset w_b := 0" in out


def test_errors_from_the_real_command_have_no_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        (EXAMPLES / "spring_bit.toml").read_text().replace('guard = "w_b"', 'guard = "w_b.real"')
    )
    for args in (["check", str(bad)], ["run", str(bad)], ["show", str(bad)]):
        done = subprocess.run(
            [sys.executable, "-m", "hybridrill", *args], capture_output=True, text=True
        )
        assert done.returncode == 2
        assert "Traceback" not in done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1
        assert lines[0].startswith(f"hybridrill: error: {bad}: automaton.edges[1].guard: ")


def test_csv_without_dense_output_is_a_clear_error(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text(
        (EXAMPLES / "spring_bit.toml")
        .read_text()
        .replace("[simulation]", "[simulation]\ndense = false")
    )
    code, out, err = run(capsys, "run", str(model), "--csv", str(tmp_path / "x.csv"), "--dt", "1")
    assert code == 2
    assert "cannot write" in err and "dense" in err and "Traceback" not in err


def test_dt_without_csv(capsys):
    code, _, err = run(capsys, "run", MODEL, "--dt", "1")
    assert code == 2 and "--dt goes with --csv" in err


def test_closed_pipe_is_quiet():
    done = subprocess.run(
        f"{sys.executable} -m hybridrill run {MODEL} | head -n 1",
        shell=True,
        capture_output=True,
        text=True,
    )
    assert done.stdout.startswith("model spring-driven-bit")
    assert done.stderr == ""


def test_run_json_has_the_trace_statistics(capsys):
    code, out, _ = run(capsys, "run", MODEL, "--json")
    trace = json.loads(out)["trace"]["main"]
    assert trace["transitions"] == {"stick": {"slip": 8}, "slip": {"stick": 7}}
    assert trace["dwell"]["stick"]["mean"] == pytest.approx(2 * 3 / (0.073 * 16), rel=1e-8)

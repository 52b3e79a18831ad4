"""Ctrl-C, SIGTERM and time limits (issue 16): ``hybridrill run`` stops at a safe point, prints
one line, exits 130 (``SIGINT``) or 143 (``SIGTERM``) and keeps what it computed (``--json``,
``--csv``); a sweep keeps its rows and its workers end with it (even when it is killed); a
stiff point beyond ``--point-timeout`` is recorded as ``timeout`` and the sweep goes on."""

import csv
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from conftest import time_limit

from hybridrill import TimeLimitError, loads_model
from hybridrill.cli import main

ROOT = pathlib.Path(__file__).resolve().parent.parent

LONG = """
[model]
name = "long"

[parameters]
w = 1.0

[automaton]
states = ["x", "v"]
initial_mode = "go"
initial_state = { x = 1.0, v = 0.0 }

[automaton.modes.go]
flow = { x = "v", v = "-w*x" }

[simulation]
t_end = 100000.0
max_step = 0.001
"""
"""A run of 10^8 steps: minutes, stopped by the tests after its first call of the loop."""

STIFF = """
[model]
name = "stiff"

[parameters]
k = 1.0

[automaton]
states = ["x"]
initial_mode = "go"
initial_state = { x = 0.0 }

[automaton.modes.go]
flow = { x = "-k*(x - cos(t))" }

[simulation]
t_end = 10.0
"""
"""With ``k = 1e12`` the default explicit method takes steps of some 1e-12 s: hours."""

RUNNER = textwrap.dedent(
    """
    import importlib, pathlib, sys
    simulate = importlib.import_module("hybridrill.simulate")  # the module, not the function
    marker, original = pathlib.Path(sys.argv[1]), simulate.advance

    def advance(run):  # the run is under way once the loop has returned once
        code = original(run)
        marker.touch()
        return code

    simulate.advance = advance
    from hybridrill.cli import main
    sys.exit(main(sys.argv[2:]))
    """
)
"""``hybridrill`` with a marker file touched when the compiled loop first returns."""


def start(tmp_path, *args) -> tuple[subprocess.Popen, pathlib.Path]:
    marker = tmp_path / "started"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(
        [sys.executable, "-c", RUNNER, str(marker), *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    return process, marker


def wait_for(condition, process, seconds: float = 120.0) -> None:
    deadline = time.monotonic() + seconds
    while not condition():
        if process.poll() is not None:
            raise AssertionError(f"ended early ({process.returncode}): {process.stderr.read()}")
        if time.monotonic() > deadline:
            process.kill()
            raise AssertionError(f"not started within {seconds} s")
        time.sleep(0.05)


def model_file(tmp_path, text: str, name: str) -> pathlib.Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "signum, backend, code", [(signal.SIGINT, "compiled", 130), (signal.SIGTERM, "scipy", 143)]
)
def test_run_stopped_by_a_signal_keeps_its_result(tmp_path, signum, backend, code):
    import json

    model = model_file(tmp_path, LONG, "long.toml")
    samples = tmp_path / "samples.csv"
    process, marker = start(
        tmp_path, "run", model, "--backend", backend, "--json", "--csv", samples, "--dt", "0.5"
    )
    wait_for(marker.exists, process)
    time.sleep(0.3)
    process.send_signal(signum)
    out, err = process.communicate(timeout=60)
    assert process.returncode == code, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if "compiling" not in line]
    assert len(lines) == 1 and lines[0].startswith("hybridrill: interrupted at t = "), err
    assert signal.Signals(signum).name in lines[0]
    document = json.loads(out)
    assert document["status"] == "interrupted"
    assert 0 < document["t_final"] < 100000.0
    with samples.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["t", "x", "v", "mode"]
    assert float(rows[-1][0]) <= document["t_final"] < float(rows[-1][0]) + 0.5  # up to the stop
    assert len(rows) > 2


@pytest.mark.parametrize("signals", [1, 2])
def test_a_signal_after_the_run_ended_keeps_its_result(tmp_path, capsys, monkeypatch, signals):
    """The window after the run's last safe point: the result is still printed and written
    (exit 130); a second signal stops the command at once."""
    import hybridrill.cli

    measure = hybridrill.cli.model_metrics

    def late(*args, **kwargs):  # the run has ended: its report is being made
        for _ in range(signals):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)  # (the handler runs at the next bytecode)
        return measure(*args, **kwargs)

    monkeypatch.setattr(hybridrill.cli, "model_metrics", late)
    model = model_file(tmp_path, STIFF, "short.toml")
    samples = tmp_path / "samples.csv"
    with time_limit(60):
        code = main(["run", str(model), "--t-end", "1", "--csv", str(samples), "--dt", "0.5"])
    out, err = capsys.readouterr()
    assert code == 130 and "Traceback" not in err
    if signals == 1:
        assert "model stiff: completed at t = 1" in out and samples.exists()
        assert err.strip().endswith("interrupted (SIGINT) after the run ended; its result is kept")
    else:
        assert err.strip().endswith("hybridrill: interrupted (SIGINT)") and not samples.exists()


def test_an_interrupted_sweep_leaves_no_work_on_its_dask_cluster(tmp_path):
    """The batches not yet run are cancelled on the cluster, not left for its workers."""
    distributed = pytest.importorskip("distributed")
    from hybridrill.sweep import Sweep, parse_grid

    model = model_file(tmp_path, LONG, "long.toml")
    out = str(tmp_path / "r.csv")
    sweep = Sweep(str(model), [parse_grid("w=1:2:16")], out, t_end=1000.0, batch_size=1)

    def stop(done, total):
        raise KeyboardInterrupt

    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        (worker,) = cluster.workers.values()
        with time_limit(120), pytest.raises(KeyboardInterrupt):
            sweep.run(scheduler=cluster.scheduler_address, progress=stop)
        stopped = time.monotonic()
        while (
            cluster.scheduler.tasks or worker.state.executing
        ) and time.monotonic() < stopped + 20:
            time.sleep(0.01)
        assert not cluster.scheduler.tasks  # none left to run for the sweep
        took = time.monotonic() - stopped  # the running point (some 1.6 s) stopped at once
        assert not worker.state.executing and took < 0.5, took


def children(pid: int) -> list[int]:
    """The child processes of ``pid`` (Linux's /proc)."""
    path = pathlib.Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    try:
        status = pathlib.Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return status.rsplit(")", 1)[1].split()[0] != "Z"


def rows_in(path: pathlib.Path) -> int:
    return max(len(path.read_text().splitlines()) - 1, 0) if path.exists() else 0


def sweep(tmp_path) -> tuple[subprocess.Popen, pathlib.Path]:
    model = model_file(tmp_path, LONG, "long.toml")
    out = tmp_path / "results.csv"
    process, _ = start(
        tmp_path, "sweep", model, "--grid", "w=1:2:40", "--t-end", "500", "--jobs", "2",
        "--out", out,
    )  # fmt: skip
    wait_for(lambda: rows_in(out) >= 2, process)
    return process, out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sweep_interrupted_keeps_its_rows_and_ends_its_workers(tmp_path):
    from hybridrill.sweep import read_rows

    process, out = sweep(tmp_path)
    workers = children(process.pid)
    assert workers
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "Traceback" not in err
    said = [line for line in err.splitlines() if "hybridrill: interrupted" in line]
    assert len(said) == 1 and f"{out} keeps" in said[0], err
    _, rows = read_rows(out, repair=False)
    assert len(rows) >= 2
    assert len({row["w"] for row in rows}) == len(rows)  # no point twice
    assert all(row["status"] == "completed" for row in rows)
    with time_limit(10):
        while any(map(alive, workers)):
            time.sleep(0.05)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sweep_workers_end_when_the_sweep_is_killed(tmp_path):
    process, _ = sweep(tmp_path)
    workers = children(process.pid)
    assert workers
    process.kill()  # SIGKILL: no handler runs in the parent
    process.communicate(timeout=30)
    with time_limit(10):
        while any(map(alive, workers)):
            time.sleep(0.05)


# -- time limits ---------------------------------------------------------------------------------
@pytest.mark.parametrize("backend", ["compiled", "scipy"])
def test_max_wall_s_stops_a_stiff_run_with_its_partial_result(backend):
    model = loads_model(STIFF)
    with time_limit(60), pytest.raises(TimeLimitError) as stop:
        model.simulate(parameters={"k": 1e12}, max_wall_s=0.2, backend=backend)
    result = stop.value.result
    assert result.status == "timeout"
    assert 0 < result.t_final < 10.0
    assert "max_wall_s = 0.2 s" in result.message


def test_sweep_point_timeout_records_the_point_and_goes_on(tmp_path, capsys):
    from hybridrill.sweep import read_rows

    model = model_file(tmp_path, STIFF, "stiff.toml")
    out = tmp_path / "results.csv"
    with time_limit(120):
        code = main(
            ["sweep", str(model), "--grid", "k=1e12:1:2", "--point-timeout", "0.3",
             "--out", str(out)]
        )  # fmt: skip
    assert code == 0, capsys.readouterr().err
    _, rows = read_rows(out)
    status = {float(row["k"]): row["status"] for row in rows}
    assert status == {1e12: "timeout", 1.0: "completed"}
    assert "max_wall_s = 0.3 s" in rows[0]["message"]


def test_point_timeout_must_be_positive(capsys, tmp_path):
    model = model_file(tmp_path, STIFF, "stiff.toml")
    with pytest.raises(SystemExit) as exit:
        main(["sweep", str(model), "--grid", "k=1", "--point-timeout", "0", "--out", "x.csv"])
    assert exit.value.code == 2
    assert "--point-timeout: '0': expected a positive number" in capsys.readouterr().err

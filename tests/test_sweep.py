"""Parameter sweeps: grids, results written as they come, resume, failures, executors."""

import csv
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import EXAMPLES

from hybridrill import ModelError
from hybridrill.cli import main
from hybridrill.sweep import Sweep, parse_grid, read_rows

NAVARRO = str(EXAMPLES / "navarro2004.toml")
SPRING = str(EXAMPLES / "spring_bit.toml")


def test_grid_syntax():
    assert parse_grid("Omega=4:20:33").values[::16] == (4.0, 12.0, 20.0)
    assert parse_grid("Wob0=0.5").values == (0.5,)
    for bad in ("Omega", "Omega=1:2", "Omega=1:2:0", "Omega=a:b:3", "=1:2:3", "Omega=1:inf:3"):
        with pytest.raises(ModelError):
            parse_grid(bad)


def rows(path):
    return read_rows(path)[1]


def test_sweep_rows_have_parameters_status_classification_and_metrics(tmp_path):
    out = tmp_path / "r.csv"
    sweep = Sweep(
        NAVARRO, [parse_grid("Omega=16:17:2"), parse_grid("Wob0=1:1:1")], str(out), t_end=100.0
    )
    assert sweep.run() == (2, 2)
    by_omega = {float(r["Omega"]): r for r in rows(out)}
    assert by_omega[16.0]["classification"] == "stick_slip"
    assert by_omega[17.0]["classification"] == "steady_slip"
    assert by_omega[16.0]["status"] == "completed"
    assert float(by_omega[16.0]["period"]) == pytest.approx(5.775, abs=1e-3)
    assert by_omega[17.0]["period"] == ""  # None


def test_failed_points_are_recorded_and_do_not_stop_the_sweep(tmp_path):
    out = tmp_path / "r.csv"
    # J <= 0 is refused by the model's constraints: those points are errors
    Sweep(SPRING, [parse_grid("J=-0.0318:0.0318:3")], str(out), t_end=20.0).run()
    result = {float(r["J"]): r for r in rows(out)}
    assert set(result) == {-0.0318, 0.0, 0.0318}
    for bad in (-0.0318, 0.0):
        assert result[bad]["status"] == "error" and "J > 0" in result[bad]["message"]
        assert result[bad]["classification"] == "unfinished"
    assert result[0.0318]["status"] == "completed"
    # a run that stops early is recorded with its status and diagnosis
    zeno = tmp_path / "zeno.csv"
    Sweep(str(EXAMPLES / "bouncing_ball.toml"), [parse_grid("e=0.5:0.8:2")], str(zeno)).run()
    assert {r["status"] for r in rows(zeno)} == {"zeno"}
    assert all("Zeno behaviour" in r["message"] for r in rows(zeno))


def test_unknown_parameters_and_other_sweeps_are_refused(tmp_path):
    with pytest.raises(ModelError, match="unknown parameter 'Omgea'"):
        Sweep(NAVARRO, [parse_grid("Omgea=1:2:2")], str(tmp_path / "r.csv"))
    out = tmp_path / "r.csv"
    Sweep(SPRING, [parse_grid("k=0.07:0.08:2")], str(out), t_end=10.0).run()
    with pytest.raises(ModelError, match="holds a sweep with other settings"):
        Sweep(SPRING, [parse_grid("J=0.03:0.04:2")], str(out), t_end=10.0).pending()


def test_killed_sweep_resumes_every_point_exactly_once(tmp_path):
    out = tmp_path / "r.csv"
    command = [
        sys.executable,
        "-m",
        "hybridrill",
        "sweep",
        SPRING,
        "--grid",
        "Omega=5:20:12",
        "--grid",
        "Tc=4:6:3",
        "--t-end",
        "600",
        "--backend",
        "scipy",  # some 0.15 s a point: slow enough to be killed half way
        "--out",
        str(out),
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline:
        if out.exists() and len(out.read_text().splitlines()) > 8:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    first = rows(out)
    assert 5 <= len(first) < 36, "the sweep was not killed half way"
    with open(out, "a") as handle:  # as if killed in the middle of writing a row
        handle.write("12.5,5.0,compl")
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert f"({36 - len(first)} run now, {len(first)} already there)" in done.stdout
    final = rows(out)
    keys = [(r["Omega"], r["Tc"]) for r in final]
    assert len(keys) == len(set(keys)) == 36
    assert final[: len(first)] == first


def test_local_processes_and_dask_give_the_same_rows(tmp_path):
    grids = [parse_grid("Omega=10:20:3"), parse_grid("Wob0=0.5:1:2")]
    serial, local, dask = (tmp_path / f"{n}.csv" for n in ("serial", "local", "dask"))
    Sweep(NAVARRO, grids, str(serial), t_end=60.0).run()
    Sweep(NAVARRO, grids, str(local), t_end=60.0).run(jobs=2)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        Sweep(NAVARRO, grids, str(dask), t_end=60.0).run(scheduler=cluster.scheduler_address)

    def table(path):
        return sorted(
            (r["Omega"], r["Wob0"], r["classification"], r["stick_fraction"], r["bit_speed_max"])
            for r in rows(path)
        )

    assert table(serial) == table(local) == table(dask)
    assert len(table(serial)) == 6


def test_sweep_command_with_plot(tmp_path, capsys):
    out, png = tmp_path / "r.csv", tmp_path / "map.png"
    sweep = ["sweep", NAVARRO, "--grid", "Omega=10:20:3", "--grid", "Wob0=0.5:1.5:3"]
    sweep += ["--t-end", "60", "--out", str(out)]
    code = main([*sweep, "--jobs", "2", "--plot", str(png)])
    assert code == 0
    assert "9 points (9 run now, 0 already there)" in capsys.readouterr().out
    assert png.read_bytes()[:4] == b"\x89PNG"
    code = main(sweep)
    assert code == 0 and "(0 run now, 9 already there)" in capsys.readouterr().out
    header = next(csv.reader(open(out)))
    assert header[:4] == ["Omega", "Wob0", "status", "classification"]
    assert os.path.getsize(out) > 0


def test_a_sweep_with_other_settings_is_not_mixed_in(tmp_path):
    out = tmp_path / "r.csv"
    grids = [parse_grid("Omega=10:20:2")]
    Sweep(NAVARRO, grids, str(out), t_end=30.0).run()
    with pytest.raises(ModelError, match="t_end differ"):
        Sweep(NAVARRO, grids, str(out), t_end=60.0).run()
    with pytest.raises(ModelError, match="fixed differ"):
        Sweep(NAVARRO, grids, str(out), t_end=30.0, fixed={"Kw": 0.1}).run()
    assert Sweep(NAVARRO, grids, str(out), t_end=30.0).run() == (0, 2)


def test_batches_hold_every_pending_point_exactly_once(tmp_path):
    sweep = Sweep(
        NAVARRO,
        [parse_grid("Omega=4:20:33"), parse_grid("Wob0=0.1:2:20")],
        str(tmp_path / "r.csv"),
    )
    todo = sweep.points()
    for workers in (1, 2, 7):
        batches = sweep.batches(todo, workers)
        assert [p for batch in batches for p in batch] == todo
        assert max(len(b) for b in batches) <= sweep.batch_size
        assert len(batches) >= min(len(todo), 7 * workers)  # work for every worker
    assert sweep.batches(todo[:3], 2) == [[p] for p in todo[:3]]


def test_maps_with_a_metric_panel_and_a_difference_map(tmp_path, capsys):
    from hybridrill.plotting_map import difference_map

    grids = ["--grid", "Omega=10:20:3", "--grid", "Wob0=0.5:1:2", "--t-end", "60"]
    off, on = tmp_path / "off.csv", tmp_path / "on.csv"
    off_png, diff_png = tmp_path / "off.png", tmp_path / "diff.png"
    sweep = ["sweep", NAVARRO, *grids]
    assert main([*sweep, "--out", str(off), "--plot", str(off_png), "--metric", "severity"]) == 0
    on_run = [*sweep, "--set", "Kw=0.1", "--out", str(on)]
    assert main([*on_run, "--against", str(off), "--plot", str(diff_png)]) == 0
    before = {(r["Omega"], r["Wob0"]): r["classification"] for r in rows(off)}
    after = {(r["Omega"], r["Wob0"]): r["classification"] for r in rows(on)}
    changed = sum(before[k] != after[k] for k in before)
    assert f"{changed} of 6 points changed class" in capsys.readouterr().out
    assert changed > 0  # the weight-on-bit feedback cures some of the stick-slip
    for png in (off_png, diff_png):
        assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
    counts = difference_map(off, on, tmp_path / "again.png", metric="severity")
    assert counts["changed"] == changed == sum(v for k, v in counts.items() if " -> " in k)
    assert main([*sweep, "--out", str(off), "--plot", str(off_png), "--metric", "nope"]) == 2
    assert "no column 'nope'" in capsys.readouterr().err
    assert main([*sweep, "--out", str(off), "--metric", "severity"]) == 2  # without --plot
    capsys.readouterr()

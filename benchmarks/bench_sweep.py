"""Benchmark: stability maps of examples/navarro2004.toml, the whole command and its parts.

A grid of Omega = 4..20 x Wob0 = 0.1..2 (``--side`` points each way), every point a 100 s run
from rest with all its metrics over 50-100 s, written to a results file as it finishes. In one
run of this script:

1. **the whole command**, ``hybridrill sweep ... --jobs 2`` in a fresh process (start-up, the
   engine loaded from its cache, the sweep, the file): the headline number;
2. the sweep in this process, **serial**, **``jobs=2``** and on a **Dask** ``LocalCluster`` of 2
   worker processes (the cluster started before the clock);
3. the **hand-written numba loop** (``benchmarks/handwritten_numba.py``: the same equations,
   DOP853, dense output, no metrics) over the same points, serially: its points per second
   against hybridrill's serial rate (metrics included) and its rate per process with
   ``jobs=2``;
4. **batches that pay**: a loop of ``simulate`` and ``model_metrics`` calls (what a careful
   user writes with the API) against ``measure_points`` (the compiled batches) on the same
   points;
5. with ``--baseline FILE``: the classification of every point against a results file of the
   same grid made by another version (``--side`` must match it).

    python benchmarks/bench_sweep.py --side 100                 # the issue's table
    python benchmarks/bench_sweep.py --side 20 --write base.csv # a results file to compare
    python benchmarks/bench_sweep.py --side 20 --baseline base.csv
    python benchmarks/bench_sweep.py --side 20 --backend scipy  # the scipy backend's rows
    python benchmarks/bench_sweep.py --side 100 --executors whole --previous /tmp/base

The rows of 2-4 are on the compiled backend unless ``--backend scipy``.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
MODEL = str(HERE.parent / "examples" / "navarro2004.toml")
EXECUTORS = ("whole", "serial", "jobs2", "dask", "numba", "batch")
CPU: dict[str, float] = {}
"""The processor time (user and system, the process and its children) of each whole command,
by results file: less sensitive than wall time to other work on the machine."""


def grid_args(side: int) -> list[str]:
    return ["--grid", f"Omega=4:20:{side}", "--grid", f"Wob0=0.1:2:{side}", "--window", "50:100"]


def whole_command(
    side: int, folder: str, backend: str, tree: str | None = None
) -> tuple[float, str]:
    """``hybridrill sweep`` in a fresh process (of the package in ``tree``, if given: another
    version's checkout): seconds and the results file."""
    out = os.path.join(folder, "previous.csv" if tree else "whole.csv")
    command = [sys.executable, "-m", "hybridrill", "sweep", MODEL, *grid_args(side)]
    command += ["--jobs", "2", "--backend", backend, "--out", out]
    env = dict(os.environ)
    if tree:
        env["PYTHONPATH"] = os.path.abspath(tree)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(  # not in the checkout: `-m` would import the package there
        command, capture_output=True, text=True, timeout=3600, env=env, cwd=folder
    )
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU[out] = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    if done.returncode != 0:
        raise SystemExit(f"the sweep command failed: {done.stderr[-2000:]}")
    return seconds, out


def in_process(side: int, folder: str, backend: str, label: str, **how) -> tuple[float, str]:
    from hybridrill.sweep import Sweep, parse_grid

    out = os.path.join(folder, f"{label}.csv")
    grids = [parse_grid(f"Omega=4:20:{side}"), parse_grid(f"Wob0=0.1:2:{side}")]
    start = time.perf_counter()
    Sweep(MODEL, grids, out, window=(50.0, 100.0), settings={"backend": backend}).run(**how)
    return time.perf_counter() - start, out


def numba_loop(side: int) -> float:
    """The hand-written loop over the grid, serially: seconds (its compile done before)."""
    sys.path.insert(0, str(HERE))
    import handwritten_numba as hand

    hand.run(hand.parameters(16.0, 1.0), 1.0, 1e-8, 1e-10, 20000)  # compiled (and cached)
    start = time.perf_counter()
    for omega in np.linspace(4, 20, side):
        for wob in np.linspace(0.1, 2, side):
            hand.run(hand.parameters(float(omega), float(wob)), 100.0, 1e-8, 1e-10, 20000)
    return time.perf_counter() - start


def batches_against_a_loop(count: int, backend: str) -> tuple[float, float, int]:
    """A loop of simulate + model_metrics against measure_points on ``count`` points of the
    grid: seconds of each, and the points whose metrics differ (none, exactly)."""
    from hybridrill import load_model
    from hybridrill.analysis import measure_points, model_metrics

    model = load_model(MODEL)
    side = max(int(np.sqrt(count)), 1)
    points = [
        {"Omega": float(o), "Wob0": float(w)}
        for o in np.linspace(4, 20, side)
        for w in np.linspace(0.1, 2, side)
    ]
    start = time.perf_counter()
    loop = [
        model_metrics(model, model.simulate(parameters=p, backend=backend), (50.0, 100.0))
        for p in points
    ]
    looped = time.perf_counter() - start
    start = time.perf_counter()
    batch, _ = measure_points(model, points, window=(50.0, 100.0), backend=backend)
    batched = time.perf_counter() - start
    return looped, batched, sum(a != b for a, b in zip(loop, batch))


def classes(path: str) -> dict[tuple[str, str], str]:
    from hybridrill.sweep import read_rows

    return {(r["Omega"], r["Wob0"]): r["classification"] for r in read_rows(path)[1]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=20)
    parser.add_argument("--backend", default="compiled", choices=("compiled", "scipy"))
    parser.add_argument("--executors", nargs="+", default=list(EXECUTORS), choices=EXECUTORS)
    parser.add_argument("--batch-points", type=int, default=400, help="points of row 4")
    parser.add_argument("--baseline", help="a results CSV of the same grid, another version")
    parser.add_argument("--write", help="keep the serial sweep's results file here")
    parser.add_argument(
        "--previous",
        metavar="TREE",
        help="a checkout of another version (git worktree add /tmp/base main): its whole "
        "command timed too, right after this version's (its engine compiled first if needed)",
    )
    args = parser.parse_args()
    n, backend = args.side, args.backend
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f}"
    )
    print(f"sweep: {n} x {n} points of {pathlib.Path(MODEL).name}, 100 s each, from rest, "
          f"window 50-100, {backend} backend")  # fmt: skip
    from hybridrill.sweep import run_point

    run_point(MODEL, {}, settings={"backend": backend})  # compiled (and cached) first
    times: dict[str, float] = {}
    files: dict[str, str] = {}
    points = n * n
    with tempfile.TemporaryDirectory() as folder:
        if "whole" in args.executors:
            times["whole"], files["whole"] = whole_command(n, folder, backend)
            if args.previous:
                whole_command(2, folder, backend, args.previous)  # its engine compiled
                os.remove(os.path.join(folder, "previous.csv"))
                os.remove(os.path.join(folder, "previous.csv.sweep.json"))
                times["previous"], files["previous"] = whole_command(
                    n, folder, backend, args.previous
                )
        if "serial" in args.executors:
            times["serial"], files["serial"] = in_process(n, folder, backend, "serial")
        if "jobs2" in args.executors:
            times["jobs2"], files["jobs2"] = in_process(n, folder, backend, "jobs2", jobs=2)
        if "dask" in args.executors:
            from distributed import LocalCluster

            with LocalCluster(
                n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster:
                address = cluster.scheduler_address
                times["dask"], files["dask"] = in_process(
                    n, folder, backend, "dask", scheduler=address
                )  # the workers start: hybridrill imported, the model and engine loaded
                times["dask_warm"], files["dask_warm"] = in_process(
                    n, folder, backend, "dask_warm", scheduler=address
                )  # the same workers again: they kept the model and the engine
        if "numba" in args.executors:
            times["numba"] = numba_loop(n)
        labels = {
            "whole": "`hybridrill sweep --jobs 2`, whole command",
            "previous": f"the same command, the version in {args.previous}",
            "serial": "in this process, serial",
            "jobs2": "in this process, jobs=2",
            "dask": "Dask LocalCluster, 2 worker processes (new workers)",
            "dask_warm": "the same Dask workers, a second sweep",
            "numba": "hand-written numba loop, serial (no metrics)",
        }
        print("\n| run | points | seconds | points/s |\n|---|---|---|---|")
        for key, label in labels.items():
            if key in times:
                print(f"| {label} | {points} | {times[key]:.2f} | {points / times[key]:.0f} |")
        if "numba" in times:
            rate = points / times["numba"]
            for key in ("serial", "jobs2", "whole", "dask", "dask_warm"):
                if key in times:
                    workers = 1 if key == "serial" else 2
                    share = points / times[key] / workers / rate
                    print(f"{key}: {share:.2f} of the numba loop's points/s per process "
                          f"({workers} process{'es' if workers > 1 else ''})")  # fmt: skip
        for key in ("jobs2", "dask", "dask_warm", "whole"):
            if key in times and "serial" in times:
                print(f"{key}: {times['serial'] / times[key]:.2f}x the serial throughput")
        for key in ("whole", "previous"):
            if key in files and files[key] in CPU:
                print(f"{key}: {CPU[files[key]]:.2f} s of processor time (the command and its "
                      "worker processes)")  # fmt: skip
        if "previous" in times:
            cpu = CPU[files["previous"]] / CPU[files["whole"]]
            print(f"whole command: {times['previous'] / times['whole']:.2f}x faster than the "
                  f"version in {args.previous} (wall time), {cpu:.2f}x less processor "
                  "time")  # fmt: skip
        if len(files) > 1:
            first, *others = files
            same = {k: classes(files[k]) == classes(files[first]) for k in others}
            print(f"the same classification at every point as {first}: {same}")
        if args.baseline:
            base, now = classes(args.baseline), classes(next(iter(files.values())))
            agree = sum(base.get(k) == v for k, v in now.items())
            print(f"classification against {args.baseline}: the same at {agree} of {len(base)}"
                  f" points ({len(now)} here)")  # fmt: skip
            for k, v in now.items():
                if base.get(k) != v:
                    print(f"  differs at Omega = {k[0]}, Wob0 = {k[1]}: {base.get(k)} -> {v}")
        if args.write and files:
            shutil.copy(files.get("serial", next(iter(files.values()))), args.write)
    if "batch" in args.executors:
        looped, batched, differ = batches_against_a_loop(args.batch_points, backend)
        count = max(int(np.sqrt(args.batch_points)), 1) ** 2
        print(f"\nbatches: {count} points, a loop of simulate + model_metrics {looped:.2f} s, "
              f"measure_points {batched:.2f} s: {looped / batched:.2f}x faster; metrics "
              f"differing: {differ}")  # fmt: skip


if __name__ == "__main__":
    main()

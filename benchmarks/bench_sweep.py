"""Benchmark: sweep throughput, serial against local processes against a local Dask cluster,
on the scipy and the compiled backends.

A grid of examples/navarro2004.toml (Omega = 4..20, Wob0 = 0.1..2, 100 s each, from rest), run
in this one process: serially, with ``jobs=2``, and on a ``dask.distributed.LocalCluster`` of
2 worker processes, for each backend asked for. Each run is a complete ``Sweep`` (a results
file written as the points finish, every metric of every point); the compiled backend's
kernels are compiled before the timings (and cached on disk: the workers load them). Prints
points per second and the ratios.

    python benchmarks/bench_sweep.py [--side 20] [--backend scipy compiled]
                                     [--executors serial jobs2 dask]
    python benchmarks/bench_sweep.py --side 100 --backend compiled --executors jobs2
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import tempfile
import time

from hybridrill.sweep import Sweep, parse_grid, read_rows, run_point

MODEL = str(pathlib.Path(__file__).resolve().parent.parent / "examples" / "navarro2004.toml")
EXECUTORS = ("serial", "jobs2", "dask")


CLASSES: dict[str, dict[tuple[str, str], str]] = {}  # backend -> point -> classification


def timed(label: str, grids, folder: str, backend: str, **how) -> float:
    out = os.path.join(folder, f"{label}-{backend}.csv")
    start = time.perf_counter()
    ran, total = Sweep(MODEL, grids, out, settings={"backend": backend}).run(**how)
    seconds = time.perf_counter() - start
    header, rows = read_rows(out)
    assert ran == total == len(rows)
    failed = sum(row["status"] not in ("completed",) for row in rows)
    CLASSES[backend] = {(row["Omega"], row["Wob0"]): row["classification"] for row in rows}
    print(
        f"{label:<30} {backend:<9} {total:6d} points {seconds:8.1f} s "
        f"{total / seconds:8.1f} points/s  ({failed} not completed)"
    )
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=20)
    parser.add_argument("--backend", nargs="+", default=["scipy", "compiled"])
    parser.add_argument("--executors", nargs="+", default=list(EXECUTORS), choices=EXECUTORS)
    args = parser.parse_args()
    n = args.side
    grids = [parse_grid(f"Omega=4:20:{n}"), parse_grid(f"Wob0=0.1:2:{n}")]
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    print(f"sweep: {n} x {n} points of {pathlib.Path(MODEL).name}, 100 s each, from rest")
    times: dict[tuple[str, str], float] = {}
    with tempfile.TemporaryDirectory() as folder:
        for backend in args.backend:
            run_point(MODEL, {}, settings={"backend": backend})  # compile (and cache) first
            if "serial" in args.executors:
                times["serial", backend] = timed("serial (jobs=1)", grids, folder, backend)
            if "jobs2" in args.executors:
                times["jobs2", backend] = timed(
                    "local processes (jobs=2)", grids, folder, backend, jobs=2
                )
            if "dask" in args.executors:
                from distributed import LocalCluster

                with LocalCluster(
                    n_workers=2, threads_per_worker=1, dashboard_address=None
                ) as cluster:
                    times["dask", backend] = timed(
                        "dask LocalCluster (2 workers)",
                        grids,
                        folder,
                        backend,
                        scheduler=cluster.scheduler_address,
                    )
    for backend in args.backend:
        serial = times.get(("serial", backend))
        for executor in ("jobs2", "dask"):
            if serial and (executor, backend) in times:
                print(
                    f"{backend}: {executor} {serial / times[executor, backend]:.2f}x "
                    "the serial throughput"
                )
    if "scipy" in CLASSES and "compiled" in CLASSES:
        same = sum(CLASSES["scipy"][k] == v for k, v in CLASSES["compiled"].items())
        print(f"classification: the same on both backends at {same} of {len(CLASSES['scipy'])}")
    for executor in EXECUTORS:
        if (executor, "scipy") in times and (executor, "compiled") in times:
            ratio = times[executor, "scipy"] / times[executor, "compiled"]
            print(f"{executor}: compiled {ratio:.2f}x the scipy backend's throughput")


if __name__ == "__main__":
    main()

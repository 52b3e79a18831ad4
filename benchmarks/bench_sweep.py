"""Benchmark: sweep throughput, serial against local processes against a local Dask cluster.

A 20 x 20 grid of examples/navarro2004.toml (Omega = 4..20, Wob0 = 0.1..2, 100 s each, from
rest), run three times in this one process: serially, with ``jobs=2``, and on a
``dask.distributed.LocalCluster`` of 2 worker processes. Prints points per second and the ratios.

    python benchmarks/bench_sweep.py [--side 20]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import tempfile
import time

from hybridrill.sweep import Sweep, parse_grid, read_rows

MODEL = str(pathlib.Path(__file__).resolve().parent.parent / "examples" / "navarro2004.toml")


def timed(label: str, grids, folder: str, **how) -> float:
    out = os.path.join(folder, f"{label}.csv")
    start = time.perf_counter()
    ran, total = Sweep(MODEL, grids, out).run(**how)
    seconds = time.perf_counter() - start
    assert ran == total == len(read_rows(out)[1])
    print(f"{label:<28} {total:5d} points {seconds:8.1f} s {total / seconds:8.2f} points/s")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=20)
    args = parser.parse_args()
    n = args.side
    grids = [parse_grid(f"Omega=4:20:{n}"), parse_grid(f"Wob0=0.1:2:{n}")]
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    )
    print(f"sweep: {n} x {n} points of {pathlib.Path(MODEL).name}, 100 s each, from rest")
    with tempfile.TemporaryDirectory() as folder:
        serial = timed("serial (jobs=1)", grids, folder)
        local = timed("local processes (jobs=2)", grids, folder, jobs=2)
        from distributed import LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
            dask = timed(
                "dask LocalCluster (2 workers)", grids, folder, scheduler=cluster.scheduler_address
            )
    print(f"speed-up over serial: jobs=2 {serial / local:.2f}x, dask {serial / dask:.2f}x")


if __name__ == "__main__":
    main()

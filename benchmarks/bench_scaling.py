"""Benchmark: how the wall time per simulated second grows with the number of inertias.

The multi-section drillstring of :func:`hybridrill.components.drillstring` with n = 2 to 1000
inertias (``Omega = 16``, ``Wob0 = 1``, from rest), on the scipy and the compiled backend, in
one process. For each: the time to build the model (port graph and composition) and to prepare
it (kernels and evaluator: from a kernel cache of its own, empty at the start, so the first
size compiles the library's kernels and every size its evaluator; the compiled event loop is
shared), the wall time per simulated second (median of repeats, after a first run), right-hand
side evaluations, events, and the compiled backend's speed-up. A run that stops early (Zeno
behaviour) is reported with its diagnosis, its time per second of what it simulated.

    python benchmarks/bench_scaling.py [--t-end 20] [--repeats 3]
                                       [--sizes 2 5 10 20 50 100 200 500 1000]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import statistics
import sys
import tempfile
import time

from hybridrill import SimulationStopped, simulate
from hybridrill.components import drillstring


def run(automaton, t_end: float, backend: str):
    """A run (or, if it stopped early, its partial result) and its diagnosis."""
    try:
        return simulate(automaton, t_end, parameters={"Omega": 16.0}, backend=backend), ""
    except SimulationStopped as stop:
        return stop.result, stop.message


def measure(automaton, t_end: float, repeats: int, backend: str) -> dict:
    from hybridrill.engine.layout import layout_of

    start = time.perf_counter()
    layout_of(automaton)
    prepare = time.perf_counter() - start
    run(automaton, t_end, backend)  # not kept: a long run of a large model holds gigabytes
    walls = []
    for _ in range(repeats):
        result = None  # the previous run's records freed first
        start = time.perf_counter()
        result, message = run(automaton, t_end, backend)
        walls.append(time.perf_counter() - start)
    simulated = result.t_final - result.t_start
    return {
        "prepare": prepare,
        "per_second": statistics.median(walls) / simulated if simulated > 0 else float("nan"),
        "rhs": result.counters.n_rhs,
        "events": result.counters.n_events,
        "status": result.status
        if not message
        else f"{result.status} at t = {result.t_final:.3g}: {message[:90]}",
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--sizes", type=int, nargs="+", default=[2, 5, 10, 20, 50, 100, 200, 500, 1000]
    )
    args = parser.parse_args()
    from hybridrill.engine.jit import cache_root

    folder = tempfile.mkdtemp(prefix="hybridrill-scaling-")
    (pathlib.Path(folder) / "engine").symlink_to(cache_root() / "engine")
    os.environ["HYBRIDRILL_CACHE"] = folder  # an empty kernel cache; the event loop shared
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; "
        f"{args.t_end:g} s of the drillstring from rest, Omega = 16, Wob0 = 1, "
        f"median of {args.repeats}"
    )
    print(
        f"{'n':>5} {'states':>6} {'build [s]':>9} {'backend':<9} {'prepare [s]':>11} "
        f"{'wall/sim s [ms]':>16} {'rhs':>8} {'events':>7} {'speed-up':>9}"
    )
    for n in args.sizes:
        print(f"n = {n} ...", file=sys.stderr, flush=True)
        rows = {}
        start = time.perf_counter()
        automaton = drillstring(n).compose()
        build = time.perf_counter() - start
        for backend in ("scipy", "compiled"):
            rows[backend] = measure(automaton, args.t_end, args.repeats, backend)
        for backend, row in rows.items():
            speedup = rows["scipy"]["per_second"] / row["per_second"]
            print(
                f"{n:5d} {len(automaton.states):6d} {build:9.2f} {backend:<9} "
                f"{row['prepare']:11.2f} {1e3 * row['per_second']:16.3f} "
                f"{row['rhs']:8d} {row['events']:7d} {speedup:9.1f}"
                + ("" if row["status"] == "completed" else f"  ({row['status']})")
            )


if __name__ == "__main__":
    main()

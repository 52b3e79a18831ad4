"""Benchmark: what a model costs before it runs, as the string grows to a thousand cells.

Each measurement is a fresh process that builds a drillstring of ``n`` inertias
(:func:`hybridrill.components.drillstring`: the port graph, then its composition), prepares it
(the layout, the kernels of its distinct component definitions, its fused evaluator) and runs
it for ``--t-end`` simulated seconds on one backend. It reports the wall time of each phase:

* ``graph``, ``compose``: building the model (sympy work, once per model);
* ``prepare``: kernels and evaluator, loaded from the cache or compiled (the notices on stderr
  say which);
* ``first run``: the first simulation (for the compiled backend this loads the compiled event
  loop from its cache).

Three caches are measured:

* **new model**: the kernels of the library's components are in the cache (another model
  used them), the model's evaluator is not: what a new model of library components costs;
* **empty kernel cache**: no kernel compiled yet, the compiled event loop cached (it is
  compiled once per installation);
* **first ever** (``--first-ever``): nothing cached, the event loop compiled too.

    python benchmarks/bench_build.py [--sizes 7 1000] [--backends compiled scipy]
                                     [--first-ever]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile

CHILD = r"""
import json, sys, time
start = time.perf_counter()
from hybridrill import simulate
from hybridrill.components import drillstring
from hybridrill.engine.layout import layout_of
from hybridrill.kernels.cache import compile_seconds
n, backend, t_end = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
times = {"import": time.perf_counter() - start}
clock = time.perf_counter()
graph = drillstring(n)
times["graph"] = time.perf_counter() - clock
clock = time.perf_counter()
automaton = graph.compose()
times["compose"] = time.perf_counter() - clock
clock = time.perf_counter()
layout_of(automaton)
times["prepare"] = time.perf_counter() - clock
kernels = compile_seconds()
clock = time.perf_counter()
result = simulate(automaton, t_end, backend=backend)
times["first run"] = time.perf_counter() - clock
times["engine compile"] = result.timing["compile_s"]
times["kernels compile"] = kernels
times["states"] = len(automaton.states)
times["steps"] = result.counters.n_steps
print(json.dumps(times))
"""

PHASES = ("graph", "compose", "prepare", "first run")


def child(n: int, backend: str, t_end: float, cache: str) -> dict:
    env = {**os.environ, "HYBRIDRILL_CACHE": cache}
    done = subprocess.run(
        [sys.executable, "-c", CHILD, str(n), backend, str(t_end)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout)


def fresh(root: pathlib.Path, name: str, engine: pathlib.Path | None, kernels: pathlib.Path | None):
    """A cache directory under ``root`` sharing ``engine`` and ``kernels`` (copies of the
    kernels, so that what a measurement compiles does not reach the next)."""
    import shutil

    cache = root / name
    cache.mkdir()
    if engine is not None:
        (cache / "engine").symlink_to(engine)
    if kernels is not None:
        shutil.copytree(kernels, cache / "kernels", ignore=shutil.ignore_patterns("*evaluator*"))
    return str(cache)


def report(label: str, n: int, backend: str, row: dict) -> None:
    build = sum(row[p] for p in PHASES)
    phases = "  ".join(f"{p} {row[p]:6.2f}" for p in PHASES)
    print(
        f"{label:<20} n = {n:5d} {backend:<9} {phases}  |  build and compile {build:6.2f} s "
        f"(kernels {row['kernels compile']:.2f} s, event loop {row['engine compile']:.2f} s)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[7, 1000])
    parser.add_argument("--backends", nargs="+", default=["compiled", "scipy"])
    parser.add_argument("--t-end", type=float, default=0.01)
    parser.add_argument("--first-ever", action="store_true")
    args = parser.parse_args()
    from hybridrill.engine.jit import cache_root

    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; each row a fresh "
        f"process: build drillstring(n), prepare it, run {args.t_end:g} s; wall times in s"
    )
    with tempfile.TemporaryDirectory() as folder:
        root = pathlib.Path(folder)
        engine = cache_root() / "engine"
        print("warming the caches (a drillstring of 3 inertias) ...", file=sys.stderr, flush=True)
        warm = fresh(root, "warm", engine, None)
        for backend in args.backends:
            child(3, backend, args.t_end, warm)  # the library's kernels, and the event loop
        kernels = pathlib.Path(warm) / "kernels"
        for n in args.sizes:
            for backend in args.backends:
                row = child(
                    n, backend, args.t_end, fresh(root, f"new-{n}-{backend}", engine, kernels)
                )
                report("new model", n, backend, row)
                row = child(
                    n, backend, args.t_end, fresh(root, f"empty-{n}-{backend}", engine, None)
                )
                report("empty kernel cache", n, backend, row)
        if args.first_ever:
            print("the first ever compile (about a minute) ...", file=sys.stderr, flush=True)
            n, backend = args.sizes[0], args.backends[0]
            row = child(n, backend, args.t_end, fresh(root, "first", None, None))
            report("first ever", n, backend, row)


if __name__ == "__main__":
    main()

"""Benchmark: this version of hybridrill against an earlier one, on the same machine.

The earlier version is checked out from git into a temporary worktree; both run the same
snippet (100 s of ``examples/navarro2004.toml`` from rest at ``Omega = 16``, or each of
``--omega``, on one backend, the scipy one by default, and the run's drillstring metrics) in
child processes that alternate, old and new, so that the machine's noise falls on both alike.
Prints the median times, their ratio, and the median over the rounds of each round's ratio.

    python benchmarks/bench_versions.py [--against REV] [--rounds 5] [--repeats 5]
                                        [--backend scipy|compiled] [--omega 16 17]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent

SNIPPET = """
import gc, json, statistics, sys, time
from hybridrill import load_model
from hybridrill.analysis import model_metrics
model = load_model(sys.argv[1])
values = {"Omega": float(sys.argv[3])}
model.simulate(parameters=values)  # compile
simulate, metrics = [], []
for _ in range(int(sys.argv[2])):
    gc.collect(0); gc.disable()  # no run pays for the objects another left
    start = time.perf_counter()
    result = model.simulate(parameters=values)
    simulate.append(time.perf_counter() - start)
    start = time.perf_counter()
    model_metrics(model, result)
    metrics.append(time.perf_counter() - start)
    gc.enable()
print(json.dumps({"simulate": simulate, "metrics": metrics, "events": result.counters.n_events}))
"""


def run(source: pathlib.Path, repeats: int, backend: str, omega: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(source), "HYBRIDRILL_BACKEND": backend}
    model = str(ROOT / "examples" / "navarro2004.toml")
    out = subprocess.run(
        [sys.executable, "-c", SNIPPET, model, str(repeats), str(omega)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=source,
    )
    return json.loads(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="HEAD~1", help="the earlier git revision")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--backend", default="scipy", choices=["scipy", "compiled"])
    parser.add_argument("--omega", type=float, nargs="+", default=[16.0])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        old = pathlib.Path(folder) / "old"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(old), args.against],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        try:
            times = {
                (name, omega): {"simulate": [], "metrics": []}
                for name in ("old", "new")
                for omega in args.omega
            }
            rounds: dict[tuple, list[float]] = {}
            events = {}
            for _ in range(args.rounds):
                for omega in args.omega:
                    medians = {}
                    for name, source in (("old", old), ("new", ROOT)):
                        out = run(source, args.repeats, args.backend, omega)
                        events[name, omega] = out["events"]
                        for key in ("simulate", "metrics"):
                            times[name, omega][key] += out[key]
                            medians[name, key] = statistics.median(out[key])
                    for key in ("simulate", "metrics"):
                        ratio = medians["new", key] / medians["old", key]
                        rounds.setdefault((omega, key), []).append(ratio)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=ROOT)
    revision = subprocess.run(
        ["git", "rev-parse", "--short", args.against], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    print(
        f"100 s of navarro2004.toml ({args.backend} backend), {args.rounds} alternating rounds "
        f"of {args.repeats}; old = {args.against} ({revision}), new = the working tree"
    )
    for omega in args.omega:
        print(f"Omega = {omega:g}:")
        for key in ("simulate", "metrics"):
            old_median = statistics.median(times["old", omega][key])
            new_median = statistics.median(times["new", omega][key])
            print(
                f"  {key:<9} old {old_median * 1e3:8.2f} ms  new {new_median * 1e3:8.2f} ms  "
                f"new/old {new_median / old_median:.3f} (median of the rounds' ratios "
                f"{statistics.median(rounds[omega, key]):.3f})"
            )
        print(f"  events: old {events['old', omega]}, new {events['new', omega]}")


if __name__ == "__main__":
    main()

"""Benchmark: peak memory of a long run, with and without the dense trajectory.

10,000 s of the stick-slip case of examples/navarro2004.toml (Omega = 16, Wob0 = 1), each run in
a fresh process. ``--no-trajectory`` keeps the mode trace and the metrics (sampled as the run
goes, the same samples as with the trajectory) but not the dense output. Reports the peak
resident set size of each process (and with ``--traced`` the peak of Python allocations, by
tracemalloc), and checks that both runs give the same metrics.

    python benchmarks/bench_memory.py [--t-end 10000] [--traced]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys

MODEL = str(pathlib.Path(__file__).resolve().parent.parent / "examples" / "navarro2004.toml")

CHILD = r"""
import json, resource, sys, time, tracemalloc
from hybridrill import load_model
from hybridrill.analysis import Recorder, model_metrics
model, t_end, light = load_model(sys.argv[1]), float(sys.argv[2]), sys.argv[3] == "light"
traced = sys.argv[4] == "traced"
if traced:
    tracemalloc.start()
start = time.perf_counter()
recorder = Recorder(model, t_end=t_end) if light else None
result = model.simulate(t_end=t_end, dense=not light, observe=recorder)
metrics = model_metrics(model, result, recorder=recorder)
seconds = time.perf_counter() - start
peak = tracemalloc.get_traced_memory()[1] if traced else float("nan")
print(json.dumps({
    "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    "traced_mb": peak / 2**20, "seconds": seconds, "segments": len(result.trace),
    "steps": result.counters.n_steps, "metrics": metrics,
}))
"""


def run(t_end: float, how: str, traced: bool) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", CHILD, MODEL, str(t_end), how, "traced" if traced else "-"],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=10_000.0)
    parser.add_argument(
        "--traced",
        action="store_true",
        help="also measure Python allocations with tracemalloc (several times slower)",
    )
    args = parser.parse_args()
    full, light = run(args.t_end, "full", args.traced), run(args.t_end, "light", args.traced)
    print(
        f"{args.t_end:g} s of navarro2004 (Omega = 16, Wob0 = 1): {full['segments']} segments, "
        f"{full['steps']} steps"
    )
    print(f"{'':26} {'peak RSS [MB]':>14} {'peak traced [MB]':>17} {'time [s]':>9}")
    for label, row in (("with the trajectory", full), ("--no-trajectory", light)):
        print(f"{label:26} {row['rss_mb']:14.1f} {row['traced_mb']:17.1f} {row['seconds']:9.1f}")
    same = full["metrics"] == light["metrics"]
    print(
        f"metrics identical: {same}; classification {light['metrics']['classification']}, "
        f"{light['metrics']['n_stick_phases']} stick phases in the second half"
    )
    if not same:
        raise SystemExit("the two runs disagree")


if __name__ == "__main__":
    main()

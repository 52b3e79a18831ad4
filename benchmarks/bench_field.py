"""Benchmark: the field-scale string of Aarsnes & Shor (2018), 1,000 cells, 60 s from rest.

The synthetic case (``hybridrill.components.field_string(synthetic_geometry(2500), cells)``) at
10, 20 and 60 rpm, on the time-stepping solver (``solver="stepping"``, the step
``stable_step(geometry, cells, mu=0.3, w_c=1)``, as ``examples/aarsnes2018.toml`` takes it),
against the paper's own scheme written in numba (``benchmarks/handwritten_upwind.py``:
first-order upwind on the Riemann invariants, the inclusion resolved per cell and step), in one
process. For each: wall time (after a first run
that compiles), the events, and the motor torque's maximum and its range over the second half.
The event-driven loop is timed on a shorter run of fewer cells (``--events-cells``,
``--events-t-end``): on the full case it takes an event per mode change of every cell. With
``--against REV`` an earlier version, checked out into a temporary worktree, runs the same
case in a child process beside each of this version's runs (the same machine, the same noise).

    python benchmarks/bench_field.py [--cells 1000] [--t-end 60] [--rpm 10 20 60]
                                     [--against REV] [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import handwritten_upwind  # noqa: E402

from hybridrill import SimulationStopped, simulate  # noqa: E402
from hybridrill.components import field_string, synthetic_geometry  # noqa: E402
from hybridrill.components.field import FIELD_DEFAULTS, stable_step  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent

EARLIER = """
import json, sys, time
from hybridrill import simulate
from hybridrill.components import field_string, synthetic_geometry
from hybridrill.components.field import stable_step
cells, rpm, t_end = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
geometry = synthetic_geometry(2500.0)
model = field_string(geometry, cells, parameters={"rpm": rpm}).compose()
dt = stable_step(geometry, cells)
simulate(model, 0.05, solver="stepping", dt=dt, dense=False)  # compiles
start = time.perf_counter()
result = simulate(model, t_end, solver="stepping", dt=dt, dense=False, max_events=10**8)
print(json.dumps({"wall": time.perf_counter() - start, "events": result.counters.n_events}))
"""
"""The case as an earlier version runs it (the API both versions have)."""


def run_earlier(source: pathlib.Path, cells: int, rpm: float, t_end: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(source)}
    out = subprocess.run(
        [sys.executable, "-c", EARLIER, str(cells), str(rpm), str(t_end)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=source,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def motor_torque(model, result) -> np.ndarray:
    """``kp*(w_sp - w_TD) + ki*z`` from the states (the defaults' gains)."""
    names = list(model.states)
    y = result.trajectory.y
    w_sp = y[names.index("speed_control.w_sp")]
    return 38e3 * (w_sp - y[names.index("top.omega")]) + 100e3 * y[names.index("speed_control.z")]


def summary(t: np.ndarray, tau: np.ndarray, t_end: float) -> str:
    late = t >= t_end / 2
    return f"{tau.max():8.0f} {tau[late].min():8.0f} {tau[late].max():8.0f}"


def run_hybridrill(cells: int, rpm: float, t_end: float, **settings):
    geometry = synthetic_geometry(2500.0)
    model = field_string(geometry, cells, parameters={"rpm": rpm}).compose()
    start = time.perf_counter()
    try:
        result = simulate(model, t_end, dense=False, max_events=10**8, **settings)
        status = "completed"
    except SimulationStopped as stop:
        result, status = stop.result, f"{stop.result.status}: {stop.message[:60]}"
    wall = time.perf_counter() - start
    return wall, result, motor_torque(model, result), status


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=1000)
    parser.add_argument("--t-end", type=float, default=60.0)
    parser.add_argument("--rpm", type=float, nargs="+", default=[10.0, 20.0, 60.0])
    parser.add_argument("--events-cells", type=int, default=100)
    parser.add_argument("--events-t-end", type=float, default=10.0)
    parser.add_argument("--against", metavar="REV", help="an earlier version to run beside")
    parser.add_argument(
        "--repeats", type=int, default=1, help="runs of each version per rpm (the median shown)"
    )
    args = parser.parse_args()
    earlier = None
    if args.against:
        earlier = pathlib.Path(tempfile.mkdtemp()) / "earlier"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(earlier), args.against],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        print(f"compiling {args.against} (once; cached) ...", file=sys.stderr, flush=True)
        run_earlier(earlier, args.cells, args.rpm[0], 0.05)
    try:
        _measure(args, earlier)
    finally:
        if earlier is not None:
            subprocess.run(["git", "worktree", "remove", "--force", str(earlier)], cwd=ROOT)


def _measure(args, earlier) -> None:
    geometry = synthetic_geometry(2500.0)
    friction = {"mu": FIELD_DEFAULTS["mu"], "w_c": FIELD_DEFAULTS["w_c"]}
    dt = stable_step(geometry, args.cells, **friction)
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; the synthetic "
        f"case, {args.cells} cells, {args.t_end:g} s from rest; time-stepping step {dt:.3e} s"
    )
    print("compiling (once; cached) ...", file=sys.stderr, flush=True)
    run_hybridrill(args.cells, args.rpm[0], 0.05, solver="stepping", dt=dt)
    handwritten_upwind.run(cells=args.cells, t_end=0.05)
    print(
        f"{'':28s} {'rpm':>4s} {'wall [s]':>9s} {'/ upwind':>9s} {'events':>9s} "
        f"{'tau max':>8s} {'late min':>8s} {'late max':>8s}  status"
    )
    for rpm in args.rpm:
        start = time.perf_counter()
        out = handwritten_upwind.run(cells=args.cells, rpm=rpm, t_end=args.t_end)
        upwind = time.perf_counter() - start
        print(
            f"{'upwind scheme (numba)':28s} {rpm:4.0f} {upwind:9.2f} {1.0:9.1f} {'-':>9s} "
            f"{summary(out[:, 0], out[:, 1], args.t_end)}  completed"
        )
        walls, olds = [], []
        for _ in range(args.repeats):  # this version and the earlier one, in turn
            wall, result, tau, status = run_hybridrill(
                args.cells, rpm, args.t_end, solver="stepping", dt=dt
            )
            walls.append(wall)
            if earlier is not None:
                olds.append(run_earlier(earlier, args.cells, rpm, args.t_end))
        wall = statistics.median(walls)
        print(
            f"{'hybridrill, time stepping':28s} {rpm:4.0f} {wall:9.2f} {wall / upwind:9.1f} "
            f"{result.counters.n_events:9d} {summary(result.trajectory.t, tau, args.t_end)}  "
            f"{status}; runs {', '.join(f'{w:.2f}' for w in walls)} s"
        )
        if earlier is not None:
            old_walls = [o["wall"] for o in olds]
            old = statistics.median(old_walls)
            print(
                f"{args.against[:12] + ', time stepping':28s} {rpm:4.0f} {old:9.2f} "
                f"{old / upwind:9.1f} {olds[0]['events']:9d}  (this version: "
                f"{old / wall:.2f}x faster); runs {', '.join(f'{w:.2f}' for w in old_walls)} s"
            )
    cells, t_end = args.events_cells, args.events_t_end
    print(f"\nthe event-driven loop against time stepping, {cells} cells, {t_end:g} s, 60 rpm:")
    for label, settings in (
        ("hybridrill, events", {}),
        (
            "hybridrill, time stepping",
            {"solver": "stepping", "dt": stable_step(geometry, cells, **friction)},
        ),
    ):
        run_hybridrill(cells, 60.0, 0.05, **settings)  # compiles the model's evaluator
        wall, result, tau, status = run_hybridrill(cells, 60.0, t_end, **settings)
        print(
            f"{label:28s} {60:4d} {wall:9.2f} {'':9s} {result.counters.n_events:9d} "
            f"{summary(result.trajectory.t, tau, t_end)}  {status}"
        )


if __name__ == "__main__":
    main()

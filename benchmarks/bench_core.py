"""Benchmark: hybridrill's scipy and compiled backends against a hand-written solve_ivp loop.

The model is the 1-DOF stick-slip oscillator of ``examples/spring_bit.toml``. Both sides use the
same method, tolerances and dense output, and run in this one process, interleaved, so that the
ratio is meaningful on a noisy machine (absolute times are not comparable across runs).

Run::

    python benchmarks/bench_core.py [--repeats 15] [--t-end 600]
"""

from __future__ import annotations

import argparse
import math
import pathlib
import platform
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

import hybridrill
from hybridrill.io.modelfile import load_model

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "spring_bit.toml"


def hand_written(p: dict, t_end: float, method: str, rtol: float, atol: float):
    """What a careful user writes: two right-hand sides, two terminal events, a restart loop."""
    J, k, Ts, Tc, Omega = p["J"], p["k"], p["Ts"], p["Tc"], p["Omega"]

    def stick(t, y):
        return [Omega, 0.0, 0.0]

    def slip(t, y):
        return [Omega, y[2], (k * (y[0] - y[1]) - Tc) / J]

    def breakaway(t, y):
        return k * (y[0] - y[1]) - Ts

    breakaway.terminal, breakaway.direction = True, 1

    def stops(t, y):
        return y[2]

    stops.terminal, stops.direction = True, -1

    t, y, mode = 0.0, np.zeros(3), "stick"
    switches, pieces, nfev = [], [], 0
    while t < t_end:
        fun, event = (stick, breakaway) if mode == "stick" else (slip, stops)
        sol = solve_ivp(
            fun,
            (t, t_end),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            events=[event],
            dense_output=True,
        )
        nfev += sol.nfev
        pieces.append(sol.sol)
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:
            switches.append(t)
            if mode == "slip":
                y[2] = 0.0
            mode = "slip" if mode == "stick" else "stick"
    return np.array(switches), nfev


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--t-end", type=float, default=600.0)
    parser.add_argument("--method", default="DOP853")
    parser.add_argument("--rtol", type=float, default=1e-10)
    parser.add_argument("--atol", type=float, default=1e-12)
    args = parser.parse_args()

    model = load_model(EXAMPLE)
    settings = dict(method=args.method, rtol=args.rtol, atol=args.atol, backend="scipy")
    start = time.perf_counter()
    first = model.simulate(t_end=args.t_end, **settings)  # compiles
    compile_s = first.timing["compile_s"]
    params = dict(model.parameters)

    fast_settings = dict(settings, backend="compiled")
    fast_compile_s = model.simulate(t_end=args.t_end, **fast_settings).timing["compile_s"]

    ours, theirs, fast = [], [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        result = model.simulate(t_end=args.t_end, **settings)
        ours.append(time.perf_counter() - start)
        start = time.perf_counter()
        fast_result = model.simulate(t_end=args.t_end, **fast_settings)
        fast.append(time.perf_counter() - start)
        start = time.perf_counter()
        switches, nfev = hand_written(params, args.t_end, args.method, args.rtol, args.atol)
        theirs.append(time.perf_counter() - start)

    ours_switches = result.trace.times()
    agreement = float(np.max(np.abs(ours_switches - switches)))
    print(
        f"machine: {platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, hybridrill {hybridrill.__version__}"
    )
    print(
        f"model: {EXAMPLE.name}, t_end = {args.t_end:g} s, {args.method}, "
        f"rtol = {args.rtol:g}, atol = {args.atol:g}, {args.repeats} repeats, interleaved"
    )
    print(
        f"compile (once, cached afterwards): {compile_s:.3f} s; compiled backend "
        f"{fast_compile_s:.3f} s"
    )
    print(f"{'':24} {'min [s]':>10} {'median [s]':>11} {'rhs evals':>10} {'events':>7}")
    print(
        f"{'hybridrill (scipy)':24} {min(ours):10.4f} {statistics.median(ours):11.4f} "
        f"{result.counters.n_rhs:10d} {result.counters.n_events:7d}"
    )
    print(
        f"{'hybridrill (compiled)':24} {min(fast):10.4f} {statistics.median(fast):11.4f} "
        f"{fast_result.counters.n_rhs:10d} {fast_result.counters.n_events:7d}"
    )
    print(
        f"{'hand-written loop':24} {min(theirs):10.4f} {statistics.median(theirs):11.4f} "
        f"{nfev:10d} {len(switches):7d}"
    )
    print(
        f"ratio hybridrill / hand-written: min {min(ours) / min(theirs):.3f}, "
        f"median {statistics.median(ours) / statistics.median(theirs):.3f} (target <= 1.5)"
    )
    print(
        f"ratio hand-written / compiled: min {min(theirs) / min(fast):.1f}, "
        f"median {statistics.median(theirs) / statistics.median(fast):.1f}"
    )
    fast_agreement = float(np.max(np.abs(fast_result.trace.times() - ours_switches)))
    print(f"largest difference of switching times: {agreement:.3g} s")
    print(f"largest difference of switching times, compiled vs scipy: {fast_agreement:.3g} s")
    if not math.isfinite(agreement) or len(ours_switches) != len(switches):
        raise SystemExit("the two loops disagree")


if __name__ == "__main__":
    main()

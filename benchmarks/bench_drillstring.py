"""Benchmark: the paper's drillstring, hybridrill against what users would write instead.

100 s of ``examples/navarro2004.toml`` from rest at ``Omega = 16`` (stick-slip) and
``Omega = 17`` (steady slip), ``Wob0 = 1``, in one process, interleaved:

* hybridrill's compiled backend (the default: the whole run in one call of the compiled event
  loop; its compile time is reported separately, in a fresh process with an empty kernel
  cache and with the cache of the first);
* hybridrill's scipy backend (the same compiled event rules, scipy's solver objects driven
  from Python);
* a hand-written numba event loop of the same equations (``benchmarks/handwritten_numba.py``:
  scipy's DOP853 ported to numba, the dense output of every step, the events of each mode
  written out, located on the interpolant, modes and resets by hand): the speed limit a
  careful user reaches with numba and no generality;
* a hand-written ``solve_ivp`` event loop of the same equations (model (1)-(6): the Karnopp
  modes and the PID saturation as modes, their switching surfaces as terminal events, resets
  by hand), what a careful user writes (who knows that the table never turns back here, and
  so leaves out the event of its ``sign(omega_r)``, which starts at zero);
* the common shortcut: ``sign`` replaced by ``tanh(omega/eps)``, no modes, the saturation by
  ``clip``, solved with LSODA.

For each: wall time (min and median of repeats), right-hand-side evaluations, events, and the
accuracy against a tight-tolerance reference (hybridrill at rtol 1e-12): the largest error of
``omega_b`` on a 0.01 s grid, the largest drift of the stick onset times, the stick fraction.
Ratios are to the hand-written numba loop (time / its time) and to the hand-written
``solve_ivp`` loop ("faster": its time / time). Absolute times are not comparable across
machines or runs.

The comparison with the numba loop is made two ways in the same run, after ``--warmup`` runs of
every contender:

* **interleaved**: the contenders take turns, one run each per round, ``--repeats`` rounds;
  the ratio is the median over the rounds of each round's ratio (hybridrill's time over the
  numba loop's in the same round, so that a change of the machine's load between rounds falls
  on both), and the table's ``/numba`` column is that median too. Each run here finds the
  processor's caches cold after the others;
* **blocks**: ``--block`` runs of hybridrill back to back, then as many of the numba loop,
  ``--blocks`` times: the ratio of the medians of all those runs, and the median over the
  blocks of each pair of blocks' ratio of medians (warm caches).

Every timed run runs with Python's garbage collector off (as :mod:`timeit` does), and the
collector runs between the runs, so that no contender pays for the objects another one left
(the scipy contenders leave many; their collection fell in the next run, hybridrill's). Both
ratios are given in wall-clock time and, on the summary's second line, in the CPU time of the
thread (:func:`time.thread_time`), which leaves out the time other processes take the
processor for (not the caches they leave cold): on a loaded machine use many repeats
(``--repeats 30 --blocks 10``) and read the medians and the CPU-time ratios.

    python benchmarks/bench_drillstring.py [--repeats 5] [--warmup 3] [--blocks 5] [--block 20]
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import handwritten_numba
import numpy as np
from scipy.integrate import solve_ivp

from hybridrill import load_model
from hybridrill.analysis import component_phases, model_metrics, stick_onsets

MODEL = pathlib.Path(__file__).resolve().parent.parent / "examples" / "navarro2004.toml"
T_END = 100.0


def parameters(model, omega: float) -> dict:
    p = dict(model.parameters)
    p["Omega"] = omega
    return p


def friction_terms(p):
    Ts = p["bit.Rb"] * p["Wob0"] * p["bit.mu_sb"]

    def slip(w):
        mu = p["bit.mu_cb"] + (p["bit.mu_sb"] - p["bit.mu_cb"]) * math.exp(
            -p["bit.gamma_b"] * abs(w)
        )
        return p["bit.Rb"] * p["Wob0"] * mu * math.copysign(1.0, w)

    return Ts, slip


def hand_written(p: dict, rtol: float, atol: float):
    """Model (1)-(6) by hand: bit modes stick/transition/slip, PID modes linear/high/low."""
    Jr, cr, Tcr, k, c = p["table.Jr"], p["table.cr"], p["table.Tcr"], p["pipe.k"], p["pipe.c"]
    Jb, cb, Dv = p["bit.Jb"], p["bit.cb"], p["bit.Dv"]
    Om, Kp, Kd, Ki, umax = p["Omega"], p["pid.Kp"], p["pid.Kd"], p["pid.Ki"], p["pid.umax"]
    Ts, slip = friction_terms(p)

    def raw(t, y):
        return Kp * (Om * t - y[0]) + Kd * (Om - y[1]) + Ki * y[2]

    def teb(y):
        return c * (y[1] - y[4]) + k * (y[0] - y[3]) - cb * y[4]

    def rhs(bit, pid):
        def f(t, y):
            u = raw(t, y) if pid == "linear" else (umax if pid == "high" else -umax)
            te = teb(y)
            tf = (
                te
                if bit == "stick"
                else Ts * math.copysign(1.0, te)
                if bit == "transition"
                else slip(y[4])
            )
            torque = c * (y[1] - y[4]) + k * (y[0] - y[3])
            return [
                y[1],
                (u - torque - cr * y[1] - Tcr * math.copysign(1.0, y[1])) / Jr,
                Om * t - y[0],
                y[4],
                (te - tf) / Jb,
            ]

        return f

    def events(bit, pid):
        out = []

        def add(fn, direction, target):
            fn.terminal, fn.direction, fn.target = True, direction, target
            out.append(fn)

        if pid == "linear":
            add(lambda t, y: raw(t, y) - umax, 1, ("pid", "high"))
            add(lambda t, y: raw(t, y) + umax, -1, ("pid", "low"))
        elif pid == "high":
            add(lambda t, y: raw(t, y) - umax, -1, ("pid", "linear"))
        else:
            add(lambda t, y: raw(t, y) + umax, 1, ("pid", "linear"))
        if bit == "stick":
            add(lambda t, y: abs(teb(y)) - Ts, 1, ("bit", "transition"))
        elif bit == "transition":
            add(lambda t, y: abs(y[4]) - Dv, 1, ("bit", "slip"))
            add(lambda t, y: abs(teb(y)) - Ts, -1, ("bit", "stick"))
        else:
            add(lambda t, y: abs(y[4]) - Dv, -1, ("bit", "band"))
        # no event for the table's sign(omega_r): it starts at omega_r = 0, where a plain scipy
        # event fires at once and forever; the user knows the table never turns back here
        return out

    t, y, bit, pid = 0.0, np.zeros(5), "stick", "high"  # u(0) = Kd*Omega > umax
    onsets, nfev, n_events, pieces = [], 0, 0, []
    while t < T_END:
        evs = events(bit, pid)
        sol = solve_ivp(
            rhs(bit, pid),
            (t, T_END),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=evs,
            dense_output=True,
        )
        nfev += sol.nfev
        pieces.append((sol.t[0], sol.t[-1], sol.sol))
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status != 1:
            break
        n_events += 1
        fired = next(e for e, te in zip(evs, sol.t_events) if len(te))
        part, target = fired.target
        if part == "pid":
            pid = target
        elif part == "bit":
            if target == "band":
                y[4] = 0.0
                target = "stick" if abs(teb(y)) <= Ts else "transition"
            elif target == "stick":
                y[4] = 0.0
            if target == "stick":
                onsets.append(t)
            bit = target
    return pieces, onsets, nfev, n_events


def shortcut(p: dict, rtol: float, atol: float, eps: float = 1e-3):
    """The smooth shortcut: tanh instead of sign, no stick mode, clip for the saturation."""
    Jr, cr, Tcr, k, c = p["table.Jr"], p["table.cr"], p["table.Tcr"], p["pipe.k"], p["pipe.c"]
    Jb, cb = p["bit.Jb"], p["bit.cb"]
    Om, Kp, Kd, Ki, umax = p["Omega"], p["pid.Kp"], p["pid.Kd"], p["pid.Ki"], p["pid.umax"]
    Rb, W, ms, mc, g = p["bit.Rb"], p["Wob0"], p["bit.mu_sb"], p["bit.mu_cb"], p["bit.gamma_b"]

    def f(t, y):
        u = min(max(Kp * (Om * t - y[0]) + Kd * (Om - y[1]) + Ki * y[2], -umax), umax)
        torque = c * (y[1] - y[4]) + k * (y[0] - y[3])
        tf = Rb * W * (mc + (ms - mc) * math.exp(-g * abs(y[4]))) * math.tanh(y[4] / eps)
        return [
            y[1],
            (u - torque - cr * y[1] - Tcr * math.tanh(y[1] / eps)) / Jr,
            Om * t - y[0],
            y[4],
            (torque - cb * y[4] - tf) / Jb,
        ]

    sol = solve_ivp(
        f, (0.0, T_END), np.zeros(5), method="LSODA", rtol=rtol, atol=atol, dense_output=True
    )
    return [(0.0, sol.t[-1], sol.sol)], None, sol.nfev, 0


def numba_loop(omega: float, rtol: float, atol: float):
    """The hand-written numba loop: its dense output as pieces, the stick onsets, work."""
    times, states, dense, transitions, nfev = handwritten_numba.simulate(omega, T_END, rtol, atol)
    return (times, states, dense), transitions, nfev


def numba_outputs(run):
    """``(pieces, onsets, nfev, events)`` of a run of the hand-written numba loop."""
    (times, states, dense), transitions, nfev = run
    cuts = np.flatnonzero(np.diff(times) == 0) + 1  # an event time appears twice
    pieces = []
    for a, b in zip([0, *cuts], [*cuts, len(times)]):
        if b - a > 1:
            pieces.append((times[a], times[b - 1], _Dense(times[a:b], states[a:b], dense[a:b])))
    onsets, before = [], handwritten_numba.STICK
    for t, bit, _ in transitions.tolist():  # the bit's entries into stick (not the PID's)
        if bit == handwritten_numba.STICK and before != handwritten_numba.STICK:
            onsets.append(t)
        before = bit
    return pieces, onsets, nfev, len(transitions)


class _Dense:
    """The dense output of one segment of the numba loop, callable like an OdeSolution."""

    def __init__(self, times, states, dense):
        self.times, self.states, self.dense = times, states, dense

    def __call__(self, t):
        t = np.atleast_1d(t)
        k = np.clip(np.searchsorted(self.times, t, side="left"), 1, len(self.times) - 1)
        out = np.empty((len(t), self.states.shape[1]))
        for q, (at, j) in enumerate(zip(t.tolist(), k.tolist())):
            h = self.times[j] - self.times[j - 1]
            handwritten_numba.dense_at(self.times[j - 1], h, self.states[j - 1], self.dense[j],
                                       at, out[q])  # fmt: skip
        return out.T


def evaluate(pieces, times):
    """omega_b on ``times`` from ``(t0, t1, dense output)`` pieces (the later piece at a
    boundary)."""
    out = np.empty(len(times))
    for a, b, sol in pieces:
        inside = (times >= a) & (times <= b)
        if inside.any() and b > a:
            out[inside] = sol(times[inside])[4]
    return out


def stick_fraction(omega_b, times, threshold=1e-3):
    window = times >= T_END / 2
    return float(np.mean(np.abs(omega_b[window]) < threshold))


def compile_times() -> tuple[float, float]:
    """The model's compile time in a fresh process: with an empty kernel cache, then with the
    cache the first one wrote (the compiled event loop, shared by all models and compiled once
    per installation, is taken from this process's cache)."""
    from hybridrill.engine.jit import cache_root

    script = (
        "import json; from hybridrill import load_model;"
        f"m = load_model({str(MODEL)!r});"
        "print(json.dumps(m.simulate(backend='compiled', t_end=1.0).timing))"
    )
    with tempfile.TemporaryDirectory() as cache:
        (pathlib.Path(cache) / "engine").symlink_to(cache_root() / "engine")
        env = {**os.environ, "HYBRIDRILL_CACHE": cache, "HYBRIDRILL_QUIET": "1"}
        seconds = []
        for _ in range(2):
            out = subprocess.run(
                [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
            )
            seconds.append(json.loads(out.stdout)["compile_s"])
    return seconds[0], seconds[1]


def timed(runner):
    """``(runner(), wall-clock seconds, CPU seconds of the thread)``, with the garbage
    collector off during the run and a collection of the youngest objects before it."""
    gc.collect(0)
    gc.disable()
    try:
        start, start_cpu = time.perf_counter(), time.thread_time()
        out = runner()
        return out, time.perf_counter() - start, time.thread_time() - start_cpu
    finally:
        gc.enable()


def _ratios(times: dict, rounds: int) -> str:
    """hybridrill's (compiled) interleaved times against the numba loop's, in words."""
    ours, theirs = times["hybridrill (compiled)"], times["numba loop"]
    each = statistics.median(a / b for a, b in zip(ours, theirs))
    medians = statistics.median(ours) / statistics.median(theirs)
    return f"median of {rounds} rounds' ratios {each:.3f} (ratio of the medians {medians:.3f})"


def _block_ratios(blocks: dict) -> str:
    """hybridrill's (compiled) blocks against the numba loop's, in words."""
    ours, theirs = blocks["hybridrill (compiled)"], blocks["numba loop"]
    each = statistics.median(
        statistics.median(a) / statistics.median(b) for a, b in zip(ours, theirs)
    )
    flat = statistics.median(t for b in ours for t in b) / statistics.median(
        t for b in theirs for t in b
    )
    return f"ratio of the medians {flat:.3f} (median of {len(ours)} blocks' ratios {each:.3f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="interleaved rounds")
    parser.add_argument("--warmup", type=int, default=3, help="untimed runs of each, first")
    parser.add_argument("--blocks", type=int, default=5, help="rounds of back-to-back blocks")
    parser.add_argument("--block", type=int, default=20, help="runs per block")
    parser.add_argument("--rtol", type=float, default=1e-8)
    parser.add_argument("--atol", type=float, default=1e-10)
    args = parser.parse_args()
    model = load_model(MODEL)
    grid = np.arange(0.0, T_END + 1e-9, 0.01)
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; 100 s of "
        f"{MODEL.name} from rest, rtol {args.rtol:g}, atol {args.atol:g}, "
        f"{args.repeats} repeats, interleaved, after {args.warmup} warm-up runs of each"
    )
    summary, cpu_summary = [], []
    for omega in (16.0, 17.0):
        p = parameters(model, omega)
        reference = model.simulate(parameters={"Omega": omega}, rtol=1e-12, atol=1e-14)
        ref_omega = reference(grid)[4]
        ref_onsets = stick_onsets(component_phases(reference.trace, "bit"))
        runners = {
            "hybridrill (compiled)": lambda omega=omega: model.simulate(
                parameters={"Omega": omega}, rtol=args.rtol, atol=args.atol, backend="compiled"
            ),
            "hybridrill (scipy)": lambda omega=omega: model.simulate(
                parameters={"Omega": omega}, rtol=args.rtol, atol=args.atol, backend="scipy"
            ),
            "numba loop": lambda omega=omega: numba_loop(omega, args.rtol, args.atol),
            "solve_ivp loop": lambda p=p: hand_written(p, args.rtol, args.atol),
            "tanh + LSODA": lambda p=p: shortcut(p, args.rtol, args.atol),
        }
        print("compiling (once; cached) ...", file=sys.stderr, flush=True)
        for name in ("hybridrill (compiled)", "hybridrill (scipy)", "numba loop"):
            runners[name]()  # compile before timing (the model's compile time: below)
        for _ in range(args.warmup):
            for runner in runners.values():
                runner()
        times = {name: [] for name in runners}
        cpu = {name: [] for name in runners}
        outputs = {}
        for _ in range(args.repeats):
            for name, runner in runners.items():
                outputs[name], wall, spent = timed(runner)
                times[name].append(wall)
                cpu[name].append(spent)
        solve_ivp_loop = statistics.median(times["solve_ivp loop"])
        ratio = {  # the median of the rounds' ratios to the numba loop
            name: statistics.median(a / b for a, b in zip(times[name], times["numba loop"]))
            for name in runners
        }
        summary.append(f"Omega = {omega:g}: interleaved {_ratios(times, args.repeats)}")
        cpu_summary.append(f"Omega = {omega:g}: interleaved {_ratios(cpu, args.repeats)}")
        kind = model_metrics(model, reference)["classification"]
        print(
            f"\nOmega = {omega:g} ({kind} from rest); reference stick fraction over 50-100 s "
            f"{stick_fraction(ref_omega, grid):.4f}"
        )
        print(
            f"{'':22} {'min [s]':>8} {'median':>8} {'/numba':>7} {'faster':>7} {'rhs':>7} "
            f"{'events':>7} {'max|dw_b|':>10} {'onset drift':>12} {'stick frac':>11}"
        )
        for name, out in outputs.items():
            if name.startswith("hybridrill"):
                result = out
                omega_b = result(grid)[4]
                onsets = stick_onsets(component_phases(result.trace, "bit"))
                nfev, n_events = result.counters.n_rhs, result.counters.n_events
            elif name == "numba loop":
                pieces, onsets, nfev, n_events = numba_outputs(out)
                omega_b = evaluate(pieces, grid)
            else:
                pieces, onsets, nfev, n_events = out
                omega_b = evaluate(pieces, grid)
            if onsets is None:
                drift = "n/a"
            elif len(onsets) != len(ref_onsets):
                drift = f"{len(onsets)} vs {len(ref_onsets)}"
            else:
                drift = f"{np.max(np.abs(np.subtract(onsets, ref_onsets))) if onsets else 0:.2e}"
            error = float(np.max(np.abs(omega_b - ref_omega)))
            median = statistics.median(times[name])
            print(
                f"{name:22} {min(times[name]):8.4f} {median:8.4f} {ratio[name]:7.3f} "
                f"{solve_ivp_loop / median:7.1f} {nfev:7d} {n_events:7d} {error:10.2e} {drift:>12} "
                f"{stick_fraction(omega_b, grid):11.4f}"
            )
    print(
        f"\nhybridrill (compiled) against the numba loop, warm: blocks of {args.block} runs of "
        f"one, then of the other, {args.blocks} rounds (interleaved, as above, each run finds "
        "the caches cold after the others)"
    )
    for k, omega in enumerate((16.0, 17.0)):
        run = {
            "hybridrill (compiled)": lambda omega=omega: model.simulate(
                parameters={"Omega": omega}, rtol=args.rtol, atol=args.atol, backend="compiled"
            ),
            "numba loop": lambda omega=omega: numba_loop(omega, args.rtol, args.atol),
        }
        blocks = {name: [] for name in run}
        cpu_blocks = {name: [] for name in run}
        for _ in range(args.blocks):
            for name, runner in run.items():
                block, cpu_block = [], []
                for _ in range(args.block):
                    _, wall, spent = timed(runner)
                    block.append(wall)
                    cpu_block.append(spent)
                blocks[name].append(block)
                cpu_blocks[name].append(cpu_block)
        ours = [t for block in blocks["hybridrill (compiled)"] for t in block]
        theirs = [t for block in blocks["numba loop"] for t in block]
        print(
            f"Omega = {omega:g}: hybridrill min {min(ours) * 1e3:.3f} ms, median "
            f"{statistics.median(ours) * 1e3:.3f} ms; numba loop min {min(theirs) * 1e3:.3f} ms, "
            f"median {statistics.median(theirs) * 1e3:.3f} ms; of minima "
            f"{min(ours) / min(theirs):.3f}; {_block_ratios(blocks)}"
        )
        summary[k] += f"; blocks {_block_ratios(blocks)}"
        cpu_summary[k] += f"; blocks {_block_ratios(cpu_blocks)}"
    print("\nhybridrill (compiled) / numba loop, wall-clock time:")
    for line in summary:
        print(f"  {line}")
    print("the same in CPU time of the thread:")
    for line in cpu_summary:
        print(f"  {line}")
    cold, warm = compile_times()
    print(
        f"\ncompiled backend, compile time of this model in a fresh process: {cold:.2f} s with "
        f"an empty kernel cache, {warm:.2f} s with the cache"
    )


if __name__ == "__main__":
    main()

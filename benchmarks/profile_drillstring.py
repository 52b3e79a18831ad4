"""Profile: where the compiled backend spends its time on the paper's stick-slip case.

100 s of ``examples/navarro2004.toml`` from rest (rtol 1e-8, atol 1e-10, DOP853, as in
``benchmarks/bench_drillstring.py``), split into what runs around the compiled call and the
compiled call itself, and the compiled call into its parts, against the hand-written numba loop
(``benchmarks/handwritten_numba.py``):

* ``prepare``: :class:`hybridrill.simulate._Run` (the layout looked up, the parameters checked,
  the run's arrays and structures built);
* ``loop``: the calls of the compiled event loop (``advance``), with the records flushed between
  them (:meth:`_Recorder.flush`);
* ``result``: the :class:`~hybridrill.result.Result` (trace, trajectory, counters);
* an evaluator pass (the flow of the whole model), timed alone in a compiled loop, and the number
  of passes the run makes (stages, dense output, the events' values and rates), so that the
  loop's time splits into passes and the rest (the step's arithmetic, the event rules,
  records).

Every figure is the median of ``--repeats`` runs, back to back (warm caches), in CPU time of
the thread (:func:`time.thread_time`: on a machine shared with other work, the time the others
take is left out; the caches they leave cold are not).

    python benchmarks/profile_drillstring.py [--omega 16] [--repeats 200]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import time

import handwritten_numba
import numba
import numpy as np

from hybridrill import load_model
from hybridrill.engine import state as S
from hybridrill.engine.loop import advance
from hybridrill.engine.model import flow
from hybridrill.simulate import _Run, with_settings

MODEL = pathlib.Path(__file__).resolve().parent.parent / "examples" / "navarro2004.toml"
T_END = 100.0


@numba.njit
def _passes(mo, t, x, s, m, dx, n):
    """``n`` flow passes of the evaluator (its outputs and flow)."""
    for k in range(n):
        flow(mo, t + k * 1e-9, x, s, m, dx)
    return dx[0]


def _median(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.thread_time()
        fn()
        times.append(time.thread_time() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--omega", type=float, default=16.0)
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    model = load_model(MODEL)
    values = {"Omega": args.omega}
    options = with_settings(None, {"rtol": 1e-8, "atol": 1e-10, "backend": "compiled"})
    automaton = model.automaton

    def prepare():
        return _Run(automaton, 0.0, T_END, values, None, None, options)

    def whole():
        return model.simulate(parameters=values, rtol=1e-8, atol=1e-10, backend="compiled")

    result = whole()
    counters = result.counters
    prepare_s = _median(prepare, args.repeats)

    loop_times, result_times, calls = [], [], 0
    for _ in range(args.repeats):
        run = prepare()
        run.recorder = _recorder(run)
        run.A["si"][S.SI_DENSE] = 1
        start = time.thread_time()
        calls = 0
        while True:
            code = advance(run.run)
            calls += 1
            run.recorder.flush(run.A, True, code in (S.FINISHED, S.STOPPED))
            if code != S.PAUSED:
                break
        middle = time.thread_time()
        run.calls = calls
        run.result("completed", "")
        loop_times.append(middle - start)
        result_times.append(time.thread_time() - middle)
    loop_s, result_s = statistics.median(loop_times), statistics.median(result_times)
    whole_s = _median(whole, args.repeats)
    numba_s = _median(lambda: handwritten_numba.simulate(args.omega, T_END, 1e-8, 1e-10), 200)

    run = prepare()
    x = np.zeros(len(automaton.states))
    n = 100_000
    _passes(run.model, 0.0, x, run.A["s"], run.A["m"], run.A["f"], 10)
    start = time.thread_time()
    _passes(run.model, 0.0, x, run.A["s"], run.A["m"], run.A["f"], n)
    pass_s = (time.thread_time() - start) / n

    steps, rhs, events = counters.n_steps, counters.n_rhs, counters.n_events
    print(
        f"Omega = {args.omega:g}: {steps} steps, {rhs} rhs, {events} events, {calls} calls of "
        f"the loop; medians of {args.repeats} back to back"
    )
    print(f"whole simulate      {whole_s * 1e3:8.3f} ms")
    print(f"  prepare (_Run)    {prepare_s * 1e3:8.3f} ms")
    print(f"  compiled loop     {loop_s * 1e3:8.3f} ms  (with the flushes between calls)")
    print(f"  result            {result_s * 1e3:8.3f} ms")
    print(f"hand-written numba  {numba_s * 1e3:8.3f} ms")
    print(
        f"one flow pass       {pass_s * 1e9:8.1f} ns  -> rhs passes {rhs * pass_s * 1e3:.3f} ms, "
        f"per step {loop_s / steps * 1e9:.0f} ns in all"
    )


def _recorder(run):
    from hybridrill.simulate import _Recorder

    return _Recorder(len(run.x0), run.rows, True, None, run._mode_at)


if __name__ == "__main__":
    main()

"""Simulation: the event loop on a model's kernels, on either backend.

One call of :func:`simulate` runs the compiled event loop (:func:`hybridrill.engine.loop.
advance`) on the model's layout (:mod:`hybridrill.engine.layout`): it alternates *segments*
(continuous evolution of the mode vector, integrated until the end or the first event) and
*events* (edges taken, surfaces crossed), by the rules of :mod:`hybridrill.engine.rules`, the
same on both backends:

* ``backend="compiled"``: the loop integrates the segments itself with the native stepper
  (:mod:`hybridrill.engine.stepper`, RK45 or DOP853, scipy's step for step), and returns to
  Python only to hand over what it recorded, every :data:`~hybridrill.engine.state.CHUNK`
  steps or so;
* ``backend="scipy"``: the loop returns whenever a segment is to be integrated, and
  :class:`_Run` integrates it with one of scipy's :class:`~scipy.integrate.OdeSolver` classes,
  step by step, the loop's own event detection checking every step (the contract is in
  :mod:`hybridrill.engine.loop`).

A run that cannot go on stops with a :class:`~hybridrill.errors.SimulationStopped` (its
diagnosis in the message) that carries the partial result.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable, Hashable, Mapping, Sequence
from functools import partial

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, Radau
from scipy.integrate._ivp import bdf, lsoda, radau, rk

from .automaton import Automaton
from .engine import dense, ready
from .engine import state as S
from .engine.layout import Layout, layout_of
from .engine.loop import advance, flow_at, step_events
from .engine.stepping import advance_stepping
from .errors import (
    ChatteringError,
    Interrupted,
    ModelError,
    RecordLimitError,
    SimulationStopped,
    SolverError,
    TimeLimitError,
    ZenoError,
)
from .interrupts import checking, clear, requested
from .kernels.cache import compile_seconds
from .options import COMPILED_METHODS, METHODS, SimulationOptions, check_span, with_settings
from .result import Counters, Interpolants, Piece, Result, Trajectory
from .trace import ModeTrace, StateHistory, mode_text

__all__ = ["SimulationOptions", "simulate", "simulate_many", "METHODS"]

STEPPING_BYTES = 1 << 28
"""The most memory the step points of a time-stepping run take (256 MiB): beyond it, only
every k-th step is recorded."""
_SOLVERS = {"RK23": RK23, "RK45": RK45, "DOP853": DOP853, "Radau": Radau, "BDF": BDF}
_SOLVERS["LSODA"] = LSODA


def simulate(
    automaton: Automaton,
    t_end: float,
    *,
    t_start: float = 0.0,
    parameters: Mapping[str, float] | None = None,
    initial_state: Mapping[str, float] | None = None,
    initial_mode: Hashable | None = None,
    options: SimulationOptions | None = None,
    observe: Callable[[Piece], None] | None = None,
    progress: Callable[[float, float], None] | None = None,
    **settings: object,
) -> Result:
    """Simulate a hybrid automaton from ``t_start`` to ``t_end``.

    Parameters
    ----------
    automaton : Automaton
        The automaton (a raw one, or a composition); its kernels are loaded or compiled on
        first use, once per distinct component definition.
    t_end : float
        End time.
    t_start : float, optional
        Start time (default 0).
    parameters : mapping, optional
        Parameter values overriding the automaton's defaults.
    initial_state : mapping, optional
        Initial values overriding the automaton's (some or all states).
    initial_mode : optional
        The initial mode, overriding the automaton's.
    options : SimulationOptions, optional
        Settings; individual settings may also be given as keywords (``rtol=1e-10``).
    observe : callable, optional
        Called with every integration segment (a :class:`~hybridrill.result.Piece` with its
        dense output) as soon as it is done, in time order; so that a run that keeps no dense
        output (``dense=False``) can still be measured (:class:`hybridrill.analysis.Recorder`).
    progress : callable, optional
        Called as ``progress(t, wall)`` each time the run returns to Python between calls of
        the compiled loop (about every thousand steps; the time stepping's every ten thousand):
        the time reached and the wall-clock seconds since the run began, its compile left out.
        The command line says from it how far a long run is.

    Returns
    -------
    Result
        With ``status == "completed"``.

    Raises
    ------
    ModelError
        For an unknown parameter, state or setting, a non-finite value, or a span of more
        than :data:`~hybridrill.options.MAX_STEPS` steps of ``max_step`` (or ``dt``).
    ZenoError
        When the event limits are hit (:class:`~hybridrill.errors.ChatteringError` when the flow
        chatters on a discontinuity surface); ``exc.result`` holds the partial result.
    SolverError
        When the integrator fails, a flow or reset is not finite, or an invariant is violated;
        ``exc.result`` likewise.
    TimeLimitError
        When the run takes longer than ``max_wall_s`` seconds (``exc.result`` likewise).
    Interrupted
        When ``SIGINT`` or ``SIGTERM`` arrives under :func:`hybridrill.interrupts.handled`
        (the command line's): the run stops at its next safe point, ``exc.result`` likewise.

    Examples
    --------
    >>> from hybridrill import HybridAutomaton, Mode, Edge, simulate
    >>> ball = HybridAutomaton(["h", "v"], [Mode("fall", {"h": "v", "v": "-9.81"})],
    ...     [Edge("fall", "fall", "h", "falling", reset={"v": "-0.8*v"})],
    ...     initial_state={"h": 1.0, "v": 0.0})
    >>> result = simulate(ball, 1.0)
    >>> round(result.trace[0].t_end, 6)   # sqrt(2/9.81)
    0.451524
    """
    options = with_settings(options, settings)
    t_start, t_end = _span(t_start, t_end)
    check_span(options, t_start, t_end)
    run = _Run(automaton, t_start, t_end, parameters, initial_state, initial_mode, options)
    run.observe = observe
    run.progress = progress
    return run.execute()


def simulate_many(
    automaton: Automaton,
    t_end: float,
    parameter_sets: Sequence[Mapping[str, float]],
    *,
    t_start: float = 0.0,
    initial_state: Mapping[str, float] | None = None,
    initial_mode: Hashable | None = None,
    options: SimulationOptions | None = None,
    **settings: object,
) -> list[Result]:
    """Simulate one automaton for many parameter points.

    Parameters
    ----------
    automaton : Automaton
    t_end : float
    parameter_sets : sequence of mapping
        One mapping of parameter values (overriding the defaults) per point.
    t_start, initial_state, initial_mode, options, **settings
        As for :func:`simulate`, the same for every point.

    Returns
    -------
    list of Result
        One per point, in order: the one :func:`simulate` gives. A run that stops early is not
        raised: its partial result is returned, with its ``status`` and ``message``.

    Raises
    ------
    ModelError
        For a bad value in any point, before any run.
    Interrupted
        If a signal stopped a run (:mod:`hybridrill.interrupts`): the runs after it are not
        made.
    """
    options = with_settings(options, settings)
    t_start, t_end = _span(t_start, t_end)
    check_span(options, t_start, t_end)
    runs = [
        _Run(automaton, t_start, t_end, p, initial_state, initial_mode, options)
        for p in parameter_sets
    ]
    results = []
    for run in runs:
        try:
            results.append(run.execute())
        except Interrupted:  # the whole batch stops
            raise
        except SimulationStopped as stop:
            results.append(stop.result)
    return results


def _span(t_start: object, t_end: object) -> tuple[float, float]:
    span = []
    for name, value in (("t_start", t_start), ("t_end", t_end)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ModelError(f"expected a number, got {value!r}", (name,))
        if not math.isfinite(value):
            raise ModelError(f"expected a finite number, got {value!r}", (name,))
        span.append(float(value))
    start, end = span
    if not end > start:
        raise ModelError(f"t_end ({end:g}) must be later than t_start ({start:g})", ("t_end",))
    return start, end


def _values(names, defaults, overrides, kind: str) -> dict[str, float]:
    values = dict(defaults)
    for name, value in (overrides or {}).items():
        if name not in values:
            known = ", ".join(values) or "none"
            raise ModelError(f"unknown {kind} {name!r}; known: {known}", (name,))
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            raise ModelError(f"expected a number for {kind} {name!r}, got {value!r}", (name,))
        if not math.isfinite(value):
            raise ModelError(f"expected a finite value for {kind} {name!r}, got {value}", (name,))
        values[name] = float(value)
    return {n: float(values[n]) for n in names}


def _interpolant(solver, n: int):
    """The dense output of a scipy solver's last step in the form of
    :mod:`hybridrill.engine.dense`: ``(kind, rows, t_ref, h, y_old, coef)``."""
    out = solver.dense_output()
    if isinstance(out, rk.Dop853DenseOutput):
        return dense.DOP853, out.F.shape[0], out.t_old, out.h, out.y_old, out.F
    if isinstance(out, rk.RkDenseOutput):
        return dense.RK, out.Q.shape[1], out.t_old, out.h, out.y_old, out.Q.T.copy()
    if isinstance(out, radau.RadauDenseOutput):
        return dense.RADAU, out.Q.shape[1], out.t_old, out.h, out.y_old, out.Q.T.copy()
    if isinstance(out, bdf.BdfDenseOutput):
        h = float(out.denom[0]) if out.order else 1.0
        return dense.BDF, out.order + 1, out.t, h, np.zeros(n), np.ascontiguousarray(out.D)
    if isinstance(out, lsoda.LsodaDenseOutput):
        return dense.LSODA, out.p.size, out.t, out.h, np.zeros(n), out.yh.T.copy()
    raise TypeError(f"unknown dense output {type(out).__name__}")  # pragma: no cover


class _Recorder:
    """What a run recorded, in chunks, made into the result's columns at the end: the step
    points, the interpolants (if kept), where each segment starts, the transitions. With an
    ``observe`` hook, each segment is also handed over whole as soon as it is done."""

    def __init__(self, n_x: int, rows: int, keep: bool, observe, modes):
        self.n_x, self.rows, self.keep = n_x, rows, keep
        self.observe, self.modes = observe, modes
        self.times: list[np.ndarray] = []
        self.points: list[np.ndarray] = []
        self.intervals: list[tuple] = []
        self.starts: list[int] = []  # the first point and interpolant of each segment
        self.first: list[int] = []
        self.n_points = self.n_intervals = 0
        self.open: list[tuple] = []  # the open segment's chunks, for observe
        self.tr_t: list[np.ndarray] = []
        self.tr_i: list[np.ndarray] = []
        self.tr_x: list[np.ndarray] = []
        self.n_trx = 0
        self.nbytes = 0  # recorded so far: step points, interpolants, transitions

    # -- segments -------------------------------------------------------------------------
    def start(self) -> None:
        """A new segment starts."""
        self.close()
        self.starts.append(self.n_points)
        self.first.append(self.n_intervals)

    def add(self, t: np.ndarray, y: np.ndarray, iv: tuple | None) -> None:
        """Step points of the open segment, and their interpolants."""
        self.times.append(t)
        self.points.append(y)
        self.n_points += len(t)
        self.nbytes += t.nbytes + y.nbytes
        if iv is not None and self.keep:
            self.intervals.append(iv)
            self.n_intervals += len(iv[0])
            self.nbytes += sum(a.nbytes for a in iv)
        if self.observe is not None:
            self.open.append((t, y, iv))

    def close(self) -> None:
        """The open segment is done: hand it to ``observe`` (with its dense output)."""
        if not self.open:
            return
        chunks, self.open = self.open, []
        t = np.concatenate([c[0] for c in chunks])
        if len(t) < 2 or not t[-1] > t[0]:
            return
        y = np.concatenate([c[1] for c in chunks])
        iv = _join([c[2] for c in chunks if c[2] is not None], self.rows, self.n_x)
        dense = Trajectory(range(self.n_x), t, y, [0], Interpolants(*iv), [0]).pieces[0].sol
        self.observe(Piece(self.modes(t[0]), t, y.T, dense))

    # -- what the compiled loop recorded ------------------------------------------------------
    def flush(self, A: dict, native: bool, final: bool = False) -> None:
        """Take the records of a call of the loop (``A``: the run's arrays) and empty
        them: copies, unless the loop will not write them again (``final``)."""
        I = A["I"]  # noqa: E741
        take = (lambda a: a) if final else np.copy
        n_tr = I[S.I_NTR]
        if n_tr:
            rows = take(A["tr_i"][:n_tr])
            rows[:, S.TR_OFFSET] += self.n_trx
            self.tr_t.append(take(A["tr_t"][:n_tr]))
            self.tr_i.append(rows)
            self.tr_x.append(take(A["tr_x"][: I[S.I_NTRX]]))
            self.n_trx += I[S.I_NTRX]
            self.nbytes += sum(a[-1].nbytes for a in (self.tr_t, self.tr_i, self.tr_x))
        I[S.I_NTR] = I[S.I_NTRX] = 0
        if not native:
            return
        n_pt, n_iv, n_sg = int(I[S.I_NPT]), int(I[S.I_NIV]), int(I[S.I_NSG])
        I[S.I_NPT] = I[S.I_NIV] = I[S.I_NSG] = 0
        times, points = take(A["pt_t"][:n_pt]), take(A["pt_y"][:n_pt])
        iv = None
        if n_iv:
            iv = tuple(take(A[name][:n_iv]) for name in ("iv_k", "iv_s", "iv_y", "iv_c"))
        if self.observe is None:  # the chunk at once; the segments start where the loop says
            cuts = A["sg"][:n_sg]  # (nothing is open: close() has nothing to hand over)
            self.starts += (cuts[:, 0] + self.n_points).tolist()
            self.first += (cuts[:, 1] + self.n_intervals).tolist()
            self.add(times, points, iv)
            return
        cuts = A["sg"][:n_sg].tolist()
        bounds = [(0, 0), *((a, c) for a, c in cuts), (n_pt, n_iv)]
        for k in range(len(bounds) - 1):  # segment by segment, for observe
            if k:
                self.start()
            (a, c), (b, d) = bounds[k], bounds[k + 1]
            if b > a:
                part = None if iv is None or d <= c else tuple(v[c:d] for v in iv)
                self.add(times[a:b], points[a:b], part)

    def transitions(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if not self.tr_t:
            return np.empty(0), np.empty((0, 6), dtype=np.int64), np.empty(0)
        if len(self.tr_t) > 1:  # join them once
            self.tr_t = [np.concatenate(self.tr_t)]
            self.tr_i = [np.concatenate(self.tr_i)]
            self.tr_x = [np.concatenate(self.tr_x)]
        return self.tr_t[0], self.tr_i[0], self.tr_x[0]

    def trajectory(self, states, modes) -> Trajectory:
        self.close()
        times = _joined(self.times, np.empty(0))
        points = _joined(self.points, np.empty((0, self.n_x)))
        interpolants = (
            Interpolants(*_join(self.intervals, self.rows, self.n_x)) if self.keep else None
        )
        return Trajectory(states, times, points, self.starts, interpolants, self.first, modes)


def _joined(chunks: list[np.ndarray], empty: np.ndarray) -> np.ndarray:
    """The chunks as one array (the chunk itself if there is one)."""
    if len(chunks) == 1:
        return chunks[0]
    return np.concatenate(chunks) if chunks else empty


def _join(chunks: list[tuple], rows: int, n_x: int) -> tuple:
    """Interpolant chunks ``(kinds, spans, y_old, coef)`` into one, coefficients padded to
    ``rows``."""
    if not chunks:
        return (
            np.empty((0, 2), dtype=np.int64),
            np.empty((0, 3)),
            np.empty((0, n_x)),
            np.empty((0, rows, n_x)),
        )
    if len(chunks) == 1 and chunks[0][3].shape[1] == rows:
        return chunks[0]
    kinds = np.concatenate([c[0] for c in chunks])
    spans = np.concatenate([c[1] for c in chunks])
    y_old = np.concatenate([c[2] for c in chunks])
    if all(c[3].shape[1] == rows for c in chunks):
        return kinds, spans, y_old, np.concatenate([c[3] for c in chunks])
    coef = np.zeros((len(kinds), rows, n_x))
    start = 0
    for c in chunks:
        coef[start : start + len(c[0]), : c[3].shape[1]] = c[3]
        start += len(c[0])
    return kinds, spans, y_old, coef


class _Run:
    """One simulation: the model's layout, the run's arrays, and the driver of the loop."""

    def __init__(self, automaton, t_start, t_end, parameters, initial_state, initial_mode, options):
        self.clock = time.perf_counter()
        compiled_before = _compile_clock()
        self.automaton = automaton
        self.layout: Layout = layout_of(automaton)
        self.options = options
        self.t_start, self.t_end = t_start, t_end
        self.values = _values(automaton.parameters, automaton.parameters, parameters, "parameter")
        if not automaton.constraints_hold(self.values):  # compiled; the slow check says which
            automaton.check_parameter_values(self.values)
        self.p = self.layout.parameters(self.values)
        states = _values(automaton.states, automaton.initial_state, initial_state, "state")
        self.x0 = np.array([states[s] for s in automaton.states])
        mode = automaton.initial_mode if initial_mode is None else initial_mode
        self.m0 = self.layout.mode_vector(mode)
        self.stepping = options.solver == "stepping"
        self.native = options.backend == "compiled" or self.stepping
        self.rows = dense.ROWS[options.method]
        code = COMPILED_METHODS.index(options.method) if options.backend == "compiled" else 0
        stride = 1
        if self.stepping:  # every step recorded, unless that would pass the record budget
            steps = math.ceil((t_end - t_start) / options.dt)
            stride = max(1, math.ceil(steps * 8 * (len(automaton.states) + 1) / STEPPING_BYTES))
        sf, si = S.settings(options, t_end, code, self.native, self.layout, stride)
        self.model, self.M = S.model(self.layout, self.p)
        self.run, self.A = S.run(self.layout, self.model, options, self.rows, sf, si)
        self.A["x"][:] = self.x0
        self.A["m"][:] = self.m0
        self.A["F"][S.F_T] = t_start
        self.A["I"][S.I_PHASE] = S.P_ENTER
        self.observe: Callable[[Piece], None] | None = None
        self.progress: Callable[[float, float], None] | None = None
        self.message = ""
        self.compile_s = _compile_clock() - compiled_before

    # -- the loop -------------------------------------------------------------------------
    def execute(self) -> Result:
        """Run to the end.

        Raises
        ------
        SimulationStopped
            With the partial result, if the run stops early.
        """
        keep = self.options.dense and not self.stepping  # time-stepping: no dense output
        self.recorder = _Recorder(len(self.x0), self.rows, keep, self.observe, self._mode_at)
        record_intervals = keep or self.observe is not None
        self.A["si"][S.SI_DENSE] = int(record_intervals)
        self.calls = 0
        loop = advance_stepping if self.stepping else advance
        kind = "stepping" if self.stepping else self.options.backend
        self.halting = ""
        with checking():  # Ctrl-C and SIGTERM: the run stops at a safe point
            while True:
                if not self.calls:
                    with ready(kind) as seconds:
                        code = loop(self.run)
                    self.compile_s += seconds[0]
                else:
                    code = loop(self.run)
                self.calls += 1
                self.recorder.flush(self.A, self.native, code in (S.FINISHED, S.STOPPED))
                if code == S.NEED_SEGMENT:
                    self.segment(record_intervals)
                elif code == S.FINISHED:
                    return self.result("completed", "")
                elif code == S.STOPPED:
                    raise self.stopped()
                reason = self.halting or self._halt()
                if reason:
                    raise self.halted(reason)
                if self.progress is not None:
                    wall = time.perf_counter() - self.clock - self.compile_s
                    self.progress(float(self.A["F"][S.F_T]), wall)

    def _halt(self, pending: int = 0) -> str:
        """Why the run is to stop at this safe point: ``"interrupted"`` (a signal,
        :mod:`hybridrill.interrupts`), ``"timeout"`` (past ``max_wall_s``), ``"memory"``
        (its records, with ``pending`` bytes not yet handed to the recorder, past
        ``max_record_mb``), or ``""``."""
        if requested():
            return "interrupted"
        if time.perf_counter() - self.clock - self.compile_s > self.options.max_wall_s:
            return "timeout"
        if self.recorder.nbytes + pending > self.options.max_record_mb * 2**20:
            return "memory"
        return ""

    def halted(self, reason: str) -> SimulationStopped:
        """The exception of a run stopped at a safe point for ``reason`` (:meth:`_halt`),
        with its partial result."""
        t = float(self.A["F"][S.F_T])
        where = _shortened(self.describe())
        if reason == "interrupted":
            signum = clear()
            message = (
                f"interrupted at t = {t:.12g} ({signal.Signals(signum).name}) in mode "
                f"{where!r}; the run is kept up to there"
            )
            return Interrupted(message, self.result(Interrupted.status, message), signum)
        if reason == "memory":
            message = (
                f"the run's records (steps, dense output) passed max_record_mb = "
                f"{self.options.max_record_mb:g} MiB at t = {t:.12g} of {self.t_end:g} in mode "
                f"{where!r}, the run is kept up to there; take a shorter span, set max_step, "
                "dense = false, or a larger max_record_mb"
            )
            return RecordLimitError(message, self.result(RecordLimitError.status, message))
        message = (
            f"the run took longer than max_wall_s = {self.options.max_wall_s:g} s of wall-clock "
            f"time; stopped at t = {t:.12g} in mode {where!r}, the run is kept up to there"
        )
        return TimeLimitError(message, self.result(TimeLimitError.status, message))

    def segment(self, keep_intervals: bool) -> None:
        """Integrate one segment with scipy's solver (the scipy backend; see the contract in
        :mod:`hybridrill.engine.loop`)."""
        A, opts = self.A, self.options
        F, I = A["F"], A["I"]  # noqa: E741
        t0, y0 = float(F[S.F_T]), A["x"].copy()
        fun = partial(flow_at, self.run)
        solver = _SOLVERS[opts.method](
            fun, t0, y0, self.t_end, rtol=opts.rtol, atol=opts.atol, max_step=opts.max_step
        )
        record = self.recorder
        record.start()
        times, points, intervals = [t0], [y0], []
        n = len(y0)
        # what a step kept in these lists costs, Python's objects included
        step_bytes = 8 * (n + 1) + 160 + (8 * (self.rows + 1) * n + 400 if keep_intervals else 0)
        while True:
            message = solver.step()
            if solver.status == "failed":
                self.message = message or ""
                I[S.I_FAILED] = 1
                I[S.I_PHASE] = S.P_AFTER
                break
            kind, rows, t_ref, h, y_old, coef = _interpolant(solver, n)
            coef = np.ascontiguousarray(coef, dtype=float)
            found = step_events(
                self.run,
                float(solver.t_old),
                float(solver.t),
                np.ascontiguousarray(solver.y),
                int(kind),
                int(rows),
                float(t_ref),
                float(h),
                np.ascontiguousarray(y_old, dtype=float),
                coef,
            )
            t_point = float(F[S.F_T])
            if t_point > solver.t_old:
                times.append(t_point)
                points.append(A["x"].copy())
                if keep_intervals:
                    padded = np.zeros((self.rows, n))
                    padded[:rows] = coef
                    intervals.append((kind, rows, solver.t_old, t_ref, h, np.array(y_old), padded))
            if found:
                break
            self.halting = self._halt(len(times) * step_bytes)
            if self.halting:  # stopped between two steps: the run is kept up to this one
                break
        I[S.I_RHS] += solver.nfev
        iv = None
        if intervals:
            iv = (
                np.array([c[:2] for c in intervals], dtype=np.int64),
                np.array([c[2:5] for c in intervals], dtype=float),
                np.array([c[5] for c in intervals]),
                np.array([c[6] for c in intervals]),
            )
        record.add(np.array(times), np.array(points), iv)

    # -- the mode vector as the run goes (for observe) -----------------------------------------
    def _mode_at(self, t: float) -> Hashable:
        times, table, _ = self.recorder.transitions()
        vector = self.m0.copy()
        for q in range(len(times)):
            if times[q] > t:
                break
            vector[table[q, S.TR_INST]] = table[q, S.TR_TARGET]
        return self.layout.mode_key(vector)

    # -- the result -----------------------------------------------------------------------
    def result(self, status: str, message: str) -> Result:
        A = self.A
        F, I = A["F"], A["I"]  # noqa: E741
        automaton = self.automaton
        t_final = float(F[S.F_T])
        x_final = A["x"].copy()
        times, table, local = self.recorder.transitions()
        trace_ref: list[ModeTrace] = []
        trajectory = self.recorder.trajectory(automaton.states, lambda t: trace_ref[0].mode_at(t))
        inst = self.layout.inst
        history = StateHistory(
            self.x0,
            x_final,
            trajectory.segment_ends,
            trajectory.segment_end_state,
            inst[:, 1].tolist(),
            inst[:, 2].tolist(),
        )
        trace = ModeTrace(self.layout, self.t_start, t_final, self.m0, times, table, local, history)
        trace_ref.append(trace)
        counters = Counters(
            n_rhs=int(I[S.I_RHS]),
            n_steps=int(I[S.I_STEPS]),
            n_segments=int(I[S.I_SEGS]),
            n_transitions=int(I[S.I_TRANS]),
            n_crossings=int(I[S.I_CROSS]),
            n_calls=self.calls,
        )
        wall = time.perf_counter() - self.clock
        return Result(
            automaton=automaton,
            parameters=dict(self.values),
            t_start=self.t_start,
            t_end=self.t_end,
            t_final=t_final,
            status=status,
            message=message,
            trace=trace,
            trajectory=trajectory,
            final_state=dict(zip(automaton.states, x_final.tolist())),
            final_mode=self.layout.mode_key(A["m"]),
            counters=counters,
            timing={"compile_s": self.compile_s, "simulate_s": max(wall - self.compile_s, 0.0)},
        )

    def describe(self, modes=None) -> str:
        key = self.layout.mode_key(self.A["m"] if modes is None else modes)
        return mode_text(self.automaton.mode_label(key))

    def stopped(self) -> SimulationStopped:
        """The exception of a run that stopped, with its diagnosis and partial result."""
        error, message = _diagnose(self)
        return error(message, self.result(error.status, message))


def _compile_clock() -> float:
    return compile_seconds()


def _shortened(modes: str, shown: int = 8) -> str:
    """A mode vector's text cut to its first ``shown`` components (a model of a thousand cells
    would fill the screen)."""
    parts = modes.split(";")
    if len(parts) <= shown:
        return modes
    return ";".join(parts[:shown]) + f";... ({len(parts) - shown} more components)"


def _diagnose(run: _Run) -> tuple[type[SimulationStopped], str]:
    """Why the run stopped, in words (from the loop's stop code)."""
    A, layout, opts = run.A, run.layout, run.options
    F, I = A["F"], A["I"]  # noqa: E741
    reason, i, j = int(I[S.I_STOP]), int(I[S.I_STOP_I]), int(I[S.I_STOP_J])
    t = float(F[S.F_STOP_T])
    where = _shortened(run.describe())
    if reason == S.STOP_EVENTS:
        return (
            ZenoError,
            f"more than {opts.max_events} events (max_events); the last at t = {t:.12g}",
        )
    if reason == S.STOP_RATE:
        window = opts.rate_window
        first = t - float(F[S.F_SPAN])
        names = ", ".join(f"{w} ({n}x)" for w, n in _cycling(run).most_common(4))
        return ZenoError, (
            f"Zeno behaviour: {window} events within {F[S.F_SPAN]:.3g} time units (limit "
            f"{opts.max_event_rate:g} per unit time) from t = {first:.12g} to t = {t:.12g}; "
            f"cycling: {names}"
        )
    if reason == S.STOP_CASCADE:
        times, table, _ = run.recorder.transitions()
        labels = [layout.edge_label(*row[:3]) for row in table[-6:].tolist()]
        hint = ""
        if len(labels) > 1 and len(set(labels)) == 1:  # one edge again and again
            hint = (
                f"; edge {labels[0]!r} leaves the state where it fires again at once (a state "
                "at rest on the boundary of its mode, such as a ball on the floor: the model "
                "needs a mode for it)"
            )
        return ZenoError, (
            f"an instantaneous cascade of edges at t = {t:.12g} did not settle after "
            f"{opts.max_cascade} edges (max_cascade); the last: {', '.join(labels)}{hint}"
        )
    if reason == S.STOP_CHATTERING:
        origin = layout.kernel(i).origins[int(A["m"][i])][j]
        return ChatteringError, (
            f"chattering in mode {where!r} at t = {t:.12g}: the flow pushes the state onto the "
            f"surface of {origin} from both sides, and the sliding motion along it is not "
            "defined (the flow is not affine in its branch, or it is coupled to another sliding "
            "branch, or the equations of the equivalent branches are singular); model the "
            "motion on the surface as a mode of its own, e.g. a stick mode"
        )
    if reason in (S.STOP_ENTERED, S.STOP_LEFT, S.STOP_ENDED):
        when = {S.STOP_ENTERED: "entered", S.STOP_LEFT: "left", S.STOP_ENDED: "ended in"}[reason]
        mode_name = layout.mode_name(i, j)
        invariant = layout.part(i).modes[mode_name].invariant
        from .symbolic import condition_text

        who = "the state" if layout.single else f"component {layout.names[i]!r}"
        return SolverError, (
            f"{who} {when} mode {mode_name!r} at t = {t:.12g} outside its invariant "
            f"{condition_text(invariant)}; the mode's guards do not cover its boundary"
            + ("" if layout.single else f" (the model's modes: {where})")
        )
    if reason == S.STOP_RESET:
        label = layout.edge_label(i, int(A["m"][i]), j)
        kernel = layout.kernel(i)
        xo, nx = layout.inst[i, 1], layout.inst[i, 2]
        after = run.M["after"][xo : xo + nx].tolist()
        states = [s if layout.single else f"{layout.names[i]}.{s}" for s in kernel.states]
        return SolverError, (
            f"the reset of edge {label!r} at t = {t:.12g} gives a non-finite state "
            f"({dict(zip(states, after))}); the run is kept up to the state before it"
        )
    if reason == S.STOP_SOLVER:
        bad = float(A["bad"][0])
        if not math.isnan(bad):
            cause = f"the flow is not finite (NaN or infinite) from t = {bad:.12g} on"
        else:
            cause = run.message or "Required step size is less than spacing between numbers."
        integrator = (
            f"the time-stepping solver (RK4, dt = {opts.dt:g})"
            if opts.solver == "stepping"
            else f"the integrator ({opts.method})"
        )
        return SolverError, (
            f"{integrator} failed in mode {where!r} at t = {t:.12g}: {cause}; the run is kept "
            "up to there"
        )
    if reason == S.STOP_NOT_FINITE:
        mode = int(A["m"][i])
        what = layout.kernel(i).origins[mode]
        n_edges = int(layout.kernel(i).modes[mode, 0])
        if j < n_edges:
            name = f"the guard of edge {layout.edge_label(i, mode, j)!r}"
        else:
            name = f"the surface {what[j - n_edges]}"
        return SolverError, (
            f"{name} in mode {where!r} is not finite (NaN or infinite) at t = {t:.12g}; the "
            "run is kept up to there"
        )
    raise AssertionError(f"unknown stop reason {reason}")  # pragma: no cover


def _cycling(run: _Run):
    """The events of the rate window that filled up (its instance's), by name."""
    from collections import Counter

    A, layout = run.A, run.layout
    window = run.options.rate_window
    owner = max(int(A["I"][S.I_STOP_I]), 0)  # whose window filled up
    total = int(A["nrate"][owner])
    names = []
    for k in range(max(total - window, 0), total):
        kind, i, mode, index = A["ww"][owner * window + k % window].tolist()
        if kind == S.WK_EDGE:
            names.append(layout.edge_label(i, mode, index))
            continue
        band, rest = index % 2, index // 2
        local, which = rest // 3, rest % 3
        kernel = layout.kernel(i)
        if band:
            names.append("a function left its surface tangentially")
        elif which == S.K_SLIDE:
            names.append(f"sliding on {kernel.origins[mode][local]} ends")
        elif which == S.K_SURFACE:
            names.append(f"surface {kernel.origins[mode][local - kernel.modes[mode, 0]]}")
        else:
            names.append(f"{layout.edge_label(i, mode, local)} (condition false)")
    return Counter(names)

"""Simulation: an event-driven loop over :func:`scipy.integrate.solve_ivp`.

One call of :func:`simulate` alternates *segments* and *events*:

1. **Segment.** The current mode's flow is integrated by ``solve_ivp`` with the mode's guards
   and discontinuity surfaces as terminal events (with directions), until the end time or the
   first crossing.
2. **Event.** At a crossing at ``t*``: if edges fired (the located one, and any other that
   crossed at the same instant), the one of highest priority is taken: its reset is applied,
   the target mode is entered, and every guard of the new mode is re-checked at the entry state
   (an instantaneous cascade of edges, bounded by ``max_cascade``). If only discontinuity
   surfaces were crossed, the mode stays and its branches are re-evaluated.

The crossing rules (on-surface tolerance, zero at the start, entry cascade, simultaneity) are
those of :mod:`hybridrill.guards.events`. After each segment, :mod:`hybridrill.guards.verify`
looks for crossings that scipy's end-point test misses (a guard going through zero and back
within one step) and, if it finds one, cuts the segment there.

Limits on events per unit of simulated time and in total stop Zeno runs with a
:class:`~hybridrill.errors.ZenoError` that carries the partial result; a failure of the
integrator raises :class:`~hybridrill.errors.SolverError`, likewise.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .automaton import Automaton
from .compile import CompiledMode, NotSlidable, bind, compile_automaton
from .errors import ChatteringError, ModelError, SimulationStopped, SolverError, ZenoError
from .guards.events import (
    GuardProbe,
    SegmentEvent,
    crossed,
    event_name,
    fires_at_entry,
    initial_branches,
    segment_events,
)
from .guards.verify import hidden_crossing, unseen_crossing
from .guards.zeno import EventLimits
from .options import METHODS, SimulationOptions, with_settings
from .result import Counters, Piece, Result, Trajectory
from .trace import ModeTrace, Segment, mode_text

__all__ = ["SimulationOptions", "simulate", "simulate_many", "METHODS"]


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
    **settings: object,
) -> Result:
    """Simulate a hybrid automaton from ``t_start`` to ``t_end``.

    Parameters
    ----------
    automaton : Automaton
        The automaton; it is compiled on first use and the compiled form is cached.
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

    Returns
    -------
    Result
        With ``status == "completed"``.

    Raises
    ------
    ModelError
        For an unknown parameter, state or setting, or a non-finite value.
    ZenoError
        When the event limits are hit (:class:`~hybridrill.errors.ChatteringError` when the flow
        slides along a discontinuity surface); ``exc.result`` holds the partial result.
    SolverError
        When the integrator fails or a flow cannot be evaluated; ``exc.result`` likewise.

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
    run = _Run(automaton, t_start, t_end, parameters, initial_state, initial_mode, options)
    run.observe = observe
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

    On the compiled backend the event loops of all points run in one compiled call
    (:meth:`hybridrill.compiled.Kernel.run_many`); a point whose loop hands back to Python
    (see :mod:`hybridrill.compiled.loop`) goes on in Python as in :func:`simulate`. On the
    scipy backend this is :func:`simulate` for each point. Either way each result is the one
    :func:`simulate` gives for that point.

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
        One per point, in order. A run that stops early is not raised: its partial result is
        returned, with its ``status`` (``"zeno"``, ``"chattering"``, ``"failed"``) and
        ``message``. ``timing["simulate_s"]`` shares the batch call's time equally.

    Raises
    ------
    ModelError
        For a bad value in any point, before any run.
    """
    options = with_settings(options, settings)
    t_start, t_end = _span(t_start, t_end)
    runs = [
        _Run(automaton, t_start, t_end, p, initial_state, initial_mode, options)
        for p in parameter_sets
    ]
    firsts: list = [None] * len(runs)
    built = time.perf_counter()
    kernel = runs[0].table(runs[0].mode0) if runs else None  # compiled in the first run's time
    start = time.perf_counter()
    if kernel is not None and kernel.loops:
        X = np.array([r.x0 for r in runs])
        P = np.array([r.p_array for r in runs])
        firsts = kernel.run_many(runs[0].mode0, t_start, X, P, t_end, options)
    share = (time.perf_counter() - start) / max(len(runs), 1)
    results = []
    for i, run in enumerate(runs):
        if i:
            run._compile_before = run.compiled.compile_seconds
        run._wall = time.perf_counter() - share - (start - built if i == 0 else 0.0)
        try:
            results.append(run.execute(firsts[i]))
        except SimulationStopped as stop:
            results.append(stop.result)
    return results


def _span(t_start: object, t_end: object) -> tuple[float, float]:
    for name, value in (("t_start", t_start), ("t_end", t_end)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ModelError(f"expected a number, got {value!r}", (name,))
        if not math.isfinite(value):
            raise ModelError(f"expected a finite number, got {value!r}", (name,))
    if not t_end > t_start:
        raise ModelError(f"t_end ({t_end}) must be later than t_start ({t_start})", ("t_end",))
    return float(t_start), float(t_end)


def _values(names, defaults, overrides, kind: str) -> np.ndarray:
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
    return np.array([values[n] for n in names], dtype=float)


@dataclass(slots=True)
class _Outcome:
    """How a segment ended."""

    finished: bool  # reached t_end
    t: float
    x: np.ndarray
    t_prev: float  # the last step before t (for the simultaneity test)
    x_prev: np.ndarray
    located: list[int]  # the events located at t
    ends: tuple | None = None  # the events' values at t_prev and t, if the kernel gave them


class _Run:
    """The state of one simulation while it runs."""

    def __init__(self, automaton, t_start, t_end, parameters, initial_state, initial_mode, options):
        if automaton.inputs:
            raise ModelError(
                f"automaton {automaton.name!r} has inputs ({', '.join(automaton.inputs)}) that "
                "nothing drives; connect it in a port graph before simulating it"
            )
        if not automaton.states:
            raise ModelError(f"automaton {automaton.name!r} has no states to integrate")
        self.automaton = automaton
        self.compiled = compile_automaton(automaton)
        self.options = options
        self.t_start, self.t_end = t_start, t_end
        values = _values(automaton.parameters, automaton.parameters, parameters, "parameter")
        self.p = tuple(float(v) for v in values)  # Python floats: faster in the kernels
        self.p_array = np.array(self.p, dtype=float)  # for the compiled backend
        self._kernel = None  # its kernel, once found
        given = dict(zip(automaton.parameters, self.p))
        if not automaton.constraints_hold(given):  # compiled; the slow check says which fails
            automaton.check_parameter_values(given)
        self.x0 = _values(automaton.states, automaton.initial_state, initial_state, "state")
        mode = automaton.initial_mode if initial_mode is None else initial_mode
        automaton.mode(mode)  # raises ModelError for an unknown mode
        self.mode0 = mode
        self.counters = Counters()
        self.pieces: list[Piece] = []
        self.segments: list[Segment] = []
        self.observe: Callable[[Piece], None] | None = None
        self.limits = EventLimits(options.max_events, options.max_event_rate, options.rate_window)
        self._open: tuple[Hashable, float, np.ndarray] | None = None
        self._compile_before = self.compiled.compile_seconds
        self._wall = time.perf_counter()

    # -- bookkeeping -------------------------------------------------------------------------
    def open_segment(self, mode: Hashable, t: float, x: np.ndarray) -> None:
        self._open = (mode, t, np.array(x, dtype=float))

    def close_segment(self, t: float, x: np.ndarray, edge: str | None) -> None:
        mode, t0, x0 = self._open
        label = self.automaton.mode_label(mode)
        self.segments.append(Segment(mode, label, t0, t, x0, np.array(x, dtype=float), edge))
        self._open = None

    def result(self, status: str, message: str, t: float, x: np.ndarray, mode) -> Result:
        if self._open is not None:
            self.close_segment(t, x, None)
        compile_s = self.compiled.compile_seconds - self._compile_before
        wall = time.perf_counter() - self._wall
        names = self.automaton.parameters
        return Result(
            automaton=self.automaton,
            parameters=dict(zip(names, self.p)),
            t_start=self.t_start,
            t_end=self.t_end,
            t_final=float(t),
            status=status,
            message=message,
            trace=ModeTrace(self.segments),
            trajectory=Trajectory(self.pieces, self.automaton.states),
            final_state=dict(zip(self.automaton.states, map(float, x))),
            final_mode=mode,
            counters=self.counters,
            timing={"compile_s": compile_s, "simulate_s": max(wall - compile_s, 0.0)},
        )

    def stop(self, error: type[SimulationStopped], message: str, t, x, mode):
        return error(message, self.result(error.status, message, t, x, mode))

    def describe(self, mode: Hashable) -> str:
        return mode_text(self.automaton.mode_label(mode))

    def count_event(self, t: float, what: str, mode, x: np.ndarray, rate: bool = True) -> None:
        """Check the event limits (:class:`~hybridrill.guards.zeno.EventLimits`) after one."""
        diagnosis = self.limits.check(t, what, self.counters.n_events, rate)
        if diagnosis is not None:
            raise self.stop(ZenoError, diagnosis, t, x, mode)

    # -- invariants ----------------------------------------------------------------------------
    def check_invariant(self, cm: CompiledMode, t: float, x: np.ndarray, when: str, mode) -> None:
        if not self.options.check_invariants or cm.invariant is None:
            return
        if not cm.invariant(t, x, self.p, self.options.guard_tol):
            raise self.stop(
                SolverError,
                f"the state {when} mode {self.describe(mode)!r} at t = {t:.12g} outside its "
                f"invariant {cm.invariant_text}; the mode's guards do not cover its boundary",
                t,
                x,
                mode,
            )

    # -- discrete steps ------------------------------------------------------------------------
    def enter(
        self,
        mode: Hashable,
        t: float,
        x: np.ndarray,
        skip: frozenset[int] = frozenset(),
        forced: Mapping[int, float] | None = None,
    ):
        """Re-check the guards at entry and take edges until none fires (the cascade).

        The guards are evaluated with the branches the mode's discontinuity surfaces take at
        the entry state, as the next segment will see them. ``skip``: guards of the current
        mode not to fire (those that just left a band around their surface, which is not a
        crossing); ``forced``: branches of surfaces whose sliding motion just ended on a side.
        A mode whose flow slides along surfaces is entered in its sliding variant. The edges of
        one cascade count once in the event-rate test (they happen at one instant); the cascade
        itself is bounded by ``max_cascade``.

        Returns
        -------
        mode, x, compiled mode, branches, and the mode's guards there (a ``GuardProbe``)
        """
        tol = self.options.guard_tol
        for taken in range(self.options.max_cascade + 1):
            cm = self.compiled.mode(mode)
            sigma, sliding = initial_branches(cm, t, x, self.p, tol, forced)
            chatters = False
            if sliding:
                try:
                    cm = self.compiled.mode(mode, sliding)
                except NotSlidable:  # unless an edge leaves the mode at once
                    chatters = True
            probe = GuardProbe(cm, t, x, self.p, sigma, tol)
            fired = [
                g
                for g, value, delta in zip(cm.guards, probe.values, probe.deltas)
                if g.index not in skip
                and fires_at_entry(value, delta, g.direction)
                and g.enabled(t, x, self.p)
            ]
            if not fired and cm.invariant is not None:
                fired = self.leaving(cm, t, x, sigma, skip, probe)
            if not fired:
                if chatters:
                    raise self.chattering(cm, min(sliding), t, x, mode)
                self.check_invariant(cm, t, x, "entered", mode)
                return mode, x, cm, sigma, probe
            if taken == self.options.max_cascade:
                break
            mode, x = self.take(_best(fired), t, x, mode, instant=False)
            skip, forced = frozenset(), None
        chain = ", ".join(s.edge for s in self.segments[-6:])
        raise self.stop(
            ZenoError,
            f"an instantaneous cascade of edges at t = {t:.12g} did not settle after "
            f"{self.options.max_cascade} edges (max_cascade); the last: {chain}",
            t,
            x,
            mode,
        )

    def leaving(self, cm: CompiledMode, t: float, x, sigma, skip, probe: GuardProbe) -> list:
        """The edges whose guards are on their surface and move at once to their firing side
        *out of the mode's invariant*: the state is on the boundary of its mode and leaving it.

        Leaving a surface towards the firing side is otherwise not a crossing (see
        :mod:`hybridrill.guards.events`); here it must fire, or the state would leave the mode
        without an edge. The test looks a moment ahead, ``h`` such that the guard moves by
        ``10*delta``, along the flow.
        """
        tol, p = self.options.guard_tol, self.p
        leaving = []
        for g, value, delta in zip(cm.guards, probe.values, probe.deltas):
            if g.index in skip or g.direction == 0 or abs(value) > delta:
                continue
            rate = cm.lie_derivative("guard", g.index)(t, x, p, sigma)
            if rate != 0:
                h = 10 * delta / abs(rate)
            else:
                second = cm.lie_derivative("guard", g.index, order=2)(t, x, p, sigma)
                if second == 0:
                    continue
                rate, h = second, (20 * delta / abs(second)) ** 0.5
            if rate * g.direction <= 0 or not g.enabled(t, x, p):
                continue
            ahead = x + h * np.asarray(cm.flow(t, x, p, sigma), dtype=float)
            if not cm.invariant(t + h, ahead, p, tol):
                leaving.append(g)
        return leaving

    def chattering(self, cm: CompiledMode, surface: int, t: float, x, mode) -> ChatteringError:
        return self.stop(
            ChatteringError,
            f"chattering in mode {self.describe(mode)!r} at t = {t:.12g}: the flow pushes "
            f"the state onto the surface of {cm.surfaces[surface].origin} from both sides, and "
            "it is not affine in that branch, so the sliding motion along it is not defined; "
            "model the motion on the surface as a mode of its own, e.g. a stick mode",
            t,
            x,
            mode,
        )

    def take(self, guard, t: float, x: np.ndarray, mode, instant: bool = True):
        """Take the edge of ``guard`` at ``(t, x)``; ``instant``: count it in the rate test."""
        if guard.reset is not None:
            after = np.array(guard.reset(t, x, self.p), dtype=float)
            if not np.all(np.isfinite(after)):
                raise self.stop(
                    SolverError,
                    f"the reset of edge {guard.edge.label!r} at t = {t:.12g} gives a non-finite "
                    f"state ({dict(zip(self.automaton.states, after.tolist()))}); the run is "
                    "kept up to the state before it",
                    t,
                    x,
                    mode,
                )
            x_after = after
        else:
            x_after = x
        self.close_segment(t, x, guard.edge.label)
        self.counters.n_transitions += 1
        self.open_segment(guard.target, t, x_after)
        self._where = (t, x_after, guard.target)
        self.count_event(t, guard.edge.label, guard.target, x_after, rate=instant)
        return guard.target, x_after

    # -- one segment ---------------------------------------------------------------------------
    def integrate(self, cm: CompiledMode, mode, t0: float, x0: np.ndarray, sigma, probe):
        """Integrate one segment of ``mode`` from ``(t0, x0)`` with branches ``sigma`` (and
        its guards there, ``probe``) to its first event or the end."""
        opts, p = self.options, self.p
        kernel = self.kernel(cm, mode)
        events = segment_events(
            cm, t0, x0, p, sigma, opts.guard_tol, functions=kernel is None, probe=probe
        )

        def solve(fun):
            return solve_ivp(
                fun,
                (t0, self.t_end),
                x0,
                method=opts.method,
                events=[e.function for e in events] or None,
                dense_output=True,  # event verification needs it; dropped if dense=False
                rtol=opts.rtol,
                atol=opts.atol,
                max_step=opts.max_step,
            )

        failures: list[tuple[float, Exception]] = []
        if kernel is not None:
            sol = kernel.segment(
                cm,
                t0,
                x0,
                self.t_end,
                self.p_array,
                sigma,
                events,
                opts.rtol,
                opts.atol,
                opts.max_step,
                opts.method,
            )
        else:
            try:
                sol = solve(bind(cm.flow, p, sigma))
            except (ArithmeticError, ValueError) as exc:
                sol = self.guarded(solve, cm, sigma, failures, exc, t0, x0, mode)
        if sol.status == -1:
            self.keep(sol.t, sol.y, sol.sol, mode, sol.nfev)
            t, x = float(sol.t[-1]), sol.y[:, -1]
            reason = sol.message
            if failures:
                when, error = failures[0]
                reason = (
                    f"the flow could not be evaluated from t = {when:.12g} on "
                    f"({type(error).__name__}: {error})"
                )
            raise self.stop(
                SolverError,
                f"the integrator ({opts.method}) failed in mode {self.describe(mode)!r} at "
                f"t = {t:.12g}: {reason}; the run is kept up to there",
                t,
                x,
                mode,
            )
        return self.outcome(sol, events, mode), events

    def table(self, mode):
        """The compiled backend's kernel whose table holds ``mode`` (``None`` on scipy's)."""
        if self.options.backend != "compiled":
            return None
        found = self._kernel
        if found is None or mode not in found.index:
            from .compiled import kernel  # numba is optional

            found = self._kernel = kernel(self.compiled, mode)
        return found if mode in found.index else None

    def kernel(self, cm: CompiledMode, mode):
        """The compiled kernel for a segment of ``cm``, or ``None`` for scipy."""
        found = self.table(mode)
        return found if found is not None and found.supports(cm) else None

    def outcome(self, sol, events: list[SegmentEvent], mode) -> _Outcome:
        """Keep the segment, up to a crossing hidden inside a step if there is one."""
        located = getattr(sol, "located", None)  # a compiled segment knows it
        if located is None:
            located = [k for k, te in enumerate(sol.t_events) if len(te)] if sol.t_events else []
        t, y = sol.t, sol.y
        hidden = self.hidden(sol, events, located)
        if hidden is not None:
            t_cross, k = hidden
            keep = int(np.searchsorted(t, t_cross, side="left"))
            t = np.append(t[:keep], t_cross)
            y = np.column_stack([y[:, :keep], sol.sol(t_cross)])
            located = [k]
        self.keep(t, y, sol.sol, mode, sol.nfev)
        last = len(t) - 1
        before = max(last - 1, 0)
        return _Outcome(
            finished=sol.status == 0 and hidden is None,
            t=float(t[last]),
            x=np.array(y[:, last]),
            t_prev=float(t[before]),
            x_prev=y[:, before],
            located=located,
            ends=getattr(sol, "ends", None),
        )

    def hidden(self, sol, events: list[SegmentEvent], located) -> tuple[float, int] | None:
        """The earliest crossing that scipy's end-point test missed, as ``(t, event index)``:
        one hidden inside a step (:func:`~hybridrill.guards.verify.hidden_crossing`), or one
        before the event scipy stopped at, in that event's step
        (:func:`~hybridrill.guards.verify.unseen_crossing`)."""
        if hasattr(sol, "hidden"):  # a compiled segment: the kernel looked already
            return sol.hidden
        found = None
        columns = list(zip(sol.t, sol.y.T))
        for k, event in enumerate(events):
            if event.rate is None:
                continue
            values = np.array([event.function(t, x) for t, x in columns])
            rates = np.array([event.rate(t, x) for t, x in columns])
            along = _along(event.function, sol.sol)
            candidates = [
                hidden_crossing(sol.t, values, rates, along, event.direction, event.delta)
            ]
            if k not in located:
                candidates.append(
                    unseen_crossing(sol.t, values, along, event.direction, event.delta)
                )
            for when in candidates:
                if when is not None and (found is None or when < found[0]):
                    found = (when, k)
        return found

    def guarded(self, solve, cm: CompiledMode, sigma, failures, exc, t0, x0, mode):
        """Integrate the segment again with a flow that returns NaN where it raises.

        A flow raises when a trial step reaches states where it is not defined (``exp``
        overflowing far past a guard, ``log`` of a negative number). With NaN instead, the
        integrator rejects such steps and shrinks them, as it does for any failed step: the
        segment then ends at its event as usual, or, if the flow really cannot go on, the
        integrator fails at its last good step and the run is kept up to there.
        """
        p, flow = self.p, cm.flow

        def flow_or_nan(t, y):
            try:
                return flow(t, y, p, sigma)
            except (ArithmeticError, ValueError) as error:
                failures.append((t, error))
                return [math.nan] * len(y)

        try:
            return solve(flow_or_nan)
        except (ArithmeticError, ValueError) as again:  # an event function raised
            raise self.stop(
                SolverError,
                f"evaluating a guard or surface of mode {self.describe(mode)!r} failed in the "
                f"segment that starts at t = {t0:.12g}: {type(again).__name__}: {again}",
                t0,
                x0,
                mode,
            ) from None

    def keep(self, t: np.ndarray, y: np.ndarray, dense, mode, nfev: int) -> None:
        """Count a segment's work and keep its steps (and ``dense`` output if wanted)."""
        self.counters.n_segments += 1
        self.counters.n_rhs += int(nfev)
        self.counters.n_steps += max(len(t) - 1, 0)
        if len(t) > 1:
            piece = Piece(mode, t, y, dense)
            if self.observe is not None:
                self.observe(piece)
            self.pieces.append(piece if self.options.dense else Piece(mode, t, y, None))

    def crossings(self, outcome: _Outcome, events: list[SegmentEvent]) -> list[SegmentEvent]:
        """The events that happened at the instant the segment stopped."""
        happened = []
        for k, event in enumerate(events):
            if k in outcome.located:
                happened.append(event)
            elif not event.band and outcome.t_prev < outcome.t:
                if outcome.ends is not None:  # computed by the compiled kernel
                    before, now = outcome.ends[0][k], outcome.ends[1][k]
                else:
                    before = event.function(outcome.t_prev, outcome.x_prev)
                    now = event.function(outcome.t, outcome.x)
                if crossed(before, now, event.delta, event.direction):
                    happened.append(event)
        return happened

    # -- the loop ------------------------------------------------------------------------------
    def execute(self, first=None) -> Result:
        """Run to the end; ``first``: the record of the compiled event loop from the start, if
        it ran already (:func:`simulate_many`)."""
        t, x, mode = self.t_start, self.x0, self.mode0
        self.open_segment(mode, t, x)
        try:
            return self.loop(t, x, mode, first)
        except ModelError:
            raise
        except (ArithmeticError, ValueError) as exc:  # a reset, guard or invariant raised
            t, x, mode = self._where
            raise self.stop(
                SolverError,
                f"evaluating a reset, guard or invariant of mode {self.describe(mode)!r} failed "
                f"at t = {t:.12g}: {type(exc).__name__}: {exc}",
                t,
                x,
                mode,
            ) from None

    def loop(self, t: float, x: np.ndarray, mode, first=None) -> Result:
        """Events until the end: on the compiled backend in its event loop, which hands back
        to :meth:`step` for one event whenever it meets something unusual."""
        skip, forced = frozenset(), None
        while True:
            if first is not None:  # the loop ran already, in a batch
                record, first = self.absorb(first), None
            else:
                record = self.fast(mode, t, x, skip, forced)
            if record is not None:
                mode, t, x, skip, forced = record
                if record.finished:
                    return self.result("completed", "", t, x, mode)
                if record.paused:  # it kept its records; it goes on from where it stopped
                    continue
            pending = self.step(mode, t, x, skip, forced)
            mode, t, x, skip, forced = pending[1:]
            if pending[0]:
                return self.result("completed", "", t, x, mode)

    def step(self, mode, t: float, x: np.ndarray, skip, forced):
        """One event in Python: enter ``mode`` at ``(t, x)`` (see :meth:`enter`), integrate
        the next segment and take what ends it.

        Returns
        -------
        tuple
            ``(finished, mode, t, x, skip, forced)``: where the run ended, or the next mode to
            enter and how.
        """
        self._where = (t, x, mode)
        mode, x, cm, sigma, probe = self.enter(mode, t, x, skip, forced)
        skip, forced = frozenset(), None
        finished = not t < self.t_end
        if not finished:
            outcome, events = self.integrate(cm, mode, t, x, sigma, probe)
            t, x = outcome.t, outcome.x
            self._where = (t, x, mode)
            finished = outcome.finished
        if finished:
            self.check_invariant(cm, t, x, "ended in", mode)
            return True, mode, t, x, skip, forced
        happened = self.crossings(outcome, events)
        edges = [
            cm.guards[e.index]
            for e in happened
            if e.kind == "edge" and not e.band and cm.guards[e.index].enabled(t, x, self.p)
        ]
        self.check_invariant(cm, t, x, "left", mode)
        if edges:
            mode, x = self.take(_best(edges), t, x, mode)
        else:
            self.counters.n_crossings += sum(
                e.kind in ("surface", "slide") and not e.band for e in happened
            )
            self.count_event(t, _restart(cm, happened), mode, x)
            skip = frozenset(e.index for e in happened if e.band and e.kind == "edge")
            forced = {e.index: float(e.direction) for e in happened if e.kind == "slide"}
        # a new mode, or new branches of the same one: guards may now be past their surface
        return False, mode, t, x, skip, forced

    def fast(self, mode, t: float, x: np.ndarray, skip, forced):
        """Run the compiled event loop from the checkpoint ``(mode, t, x, skip, forced)``, and
        keep what it did; ``None`` if this run has no loop for ``mode``.

        Returns
        -------
        LoopRecord or None
            Its ``mode, t, x, skip, forced`` (iterable in that order): where the run ended, or
            the checkpoint to go on from in Python.
        """
        kernel = self.table(mode)
        if kernel is None or not kernel.loops:
            return None
        recent = [when for when, _ in self.limits.recent]
        record = kernel.run(
            mode,
            t,
            x,
            skip,
            forced,
            self.t_end,
            self.p_array,
            self.options,
            self.counters.n_events,
            recent,
        )
        return self.absorb(record)

    def absorb(self, record):
        """Keep what a call of the compiled event loop did (its ``LoopRecord``): the pieces,
        the edges taken, the counters and the event window; returns ``record``."""
        for piece_mode, times, states, dense, nfev in record.pieces:
            self.keep(times, states, dense, piece_mode, nfev)
        for when, guard, before, after in record.edges:
            self.close_segment(when, before, guard.edge.label)
            self.open_segment(guard.target, when, after)
        self.counters.n_transitions += record.n_transitions
        self.counters.n_crossings += record.n_crossings
        self.limits.recent.extend(record.window_events(self.limits.window))
        return record


def _along(function, dense):
    """``function(t, x(t))`` along a segment's dense output ``x``."""
    return lambda t: function(t, dense(t))


def _restart(cm: CompiledMode, happened: list[SegmentEvent]) -> str:
    """What made a segment restart in the same mode, for diagnoses."""
    names = []
    for event in happened:
        if event.kind == "slide":
            names.append(f"sliding on {cm.surfaces[event.index].origin} ends")
        else:
            names.append(event_name(cm, event.raw, event.band))
    return ", ".join(names)


def _best(guards):
    """The guard that wins among those firing at one instant: highest priority, then first."""
    return max(guards, key=lambda g: (g.priority, -g.index))

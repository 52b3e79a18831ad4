"""The result of a simulation: a dense trajectory, the mode trace, counters and timing.

Both backends record a run the same way, in columns: the integrator's step points, each
step's interpolant (:mod:`hybridrill.engine.dense`) and where each integration segment starts
(:class:`Trajectory`), and the transitions (:class:`~hybridrill.trace.ModeTrace`).
:class:`Piece` objects, one per segment, are made from them when asked for.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .automaton import Automaton
from .trace import ModeTrace

__all__ = ["MAX_SAMPLES", "Piece", "Trajectory", "Counters", "Result", "sample_count"]

MAX_SAMPLES = 10_000_000
"""The most samples :meth:`Result.sample` takes (``run --csv FILE --dt DT``): some 80 MB a
signal; a span over ``dt`` beyond it is refused before anything is allocated."""


def sample_count(span: float, dt: float) -> int:
    """The number of samples ``t_start + k*dt`` in a span of ``span`` (``span`` itself is one
    when it is a multiple of ``dt``).

    Parameters
    ----------
    span : float
        ``t_final - t_start``, 0 or more.
    dt : float
        The sampling interval, positive and finite.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``dt`` is not a positive finite number, or the count is above :data:`MAX_SAMPLES`
        (before anything is allocated).
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive number, got {dt!r}")
    count = math.floor(span / dt * (1 + 1e-12)) + 1
    if count > MAX_SAMPLES:
        raise ValueError(
            f"a span of {span:g} s sampled every {dt:g} s is {count:.3g} samples, more than "
            f"{MAX_SAMPLES:,} (hybridrill.result.MAX_SAMPLES); take a larger dt"
        )
    return count


@dataclass(frozen=True)
class Piece:
    """One integration segment: the integrator's steps and, if kept, its dense output.

    Attributes
    ----------
    mode : hashable
        The mode the segment integrated.
    t : numpy.ndarray
        The integrator's accepted times, ``t[0]`` the start and ``t[-1]`` the end.
    y : numpy.ndarray
        The states at those times, shape ``(n_states, len(t))``.
    sol : callable or None
        The dense output over ``[t[0], t[-1]]``: ``sol(t)`` like scipy's
        :class:`~scipy.integrate.OdeSolution`.
    """

    mode: Hashable
    t: np.ndarray
    y: np.ndarray
    sol: object | None

    @property
    def t_start(self) -> float:
        return float(self.t[0])

    @property
    def t_end(self) -> float:
        return float(self.t[-1])


@dataclass
class Interpolants:
    """The interpolants of steps, in columns (see :mod:`hybridrill.engine.dense`).

    Attributes
    ----------
    kinds : numpy.ndarray, shape (n, 2)
        Kind and number of coefficient rows.
    spans : numpy.ndarray, shape (n, 3)
        ``t_old``, ``t_ref``, ``h``.
    y_old : numpy.ndarray, shape (n, n_states)
    coef : numpy.ndarray, shape (n, rows, n_states)
    """

    kinds: np.ndarray
    spans: np.ndarray
    y_old: np.ndarray
    coef: np.ndarray

    def __len__(self) -> int:
        return len(self.kinds)

    def evaluate(self, times: np.ndarray, which: np.ndarray) -> np.ndarray:
        """The states at ``times``, each by interpolant ``which[k]``: shape
        ``(len(times), n_states)``."""
        from .engine.dense import interpolate

        out = np.empty((len(times), self.y_old.shape[1]))
        if len(times):
            interpolate(
                np.ascontiguousarray(times, dtype=float),
                np.ascontiguousarray(which, dtype=np.int64),
                self.kinds,
                self.spans,
                self.y_old,
                self.coef,
                out,
            )
        return out


class _Dense:
    """The dense output of one piece of a trajectory, callable like an ``OdeSolution``."""

    def __init__(self, trajectory: Trajectory, index: int):
        self.trajectory, self.index = trajectory, index

    def __call__(self, t):
        times = np.asarray(t, dtype=float)
        flat = np.atleast_1d(times).ravel()
        out = self.trajectory._evaluate(flat, np.full(flat.size, self.index))
        return out[0] if times.ndim == 0 else out.T


class Trajectory:
    """The piecewise-continuous state trajectory of a run, callable at any time.

    At an event time the state may jump (a reset); the trajectory is right-continuous there: it
    returns the state after the reset.

    Parameters
    ----------
    states : sequence of str
        The state names.
    times : numpy.ndarray
        Every step point's time, segment after segment (an event time appears twice: at the
        end of one segment and at the start of the next).
    points : numpy.ndarray, shape (len(times), n_states)
        The states there.
    starts : numpy.ndarray
        The index of each segment's first point.
    interpolants : Interpolants or None
        One per step (none when the run kept no dense output).
    first : numpy.ndarray or None
        The index of each segment's first interpolant.
    modes : callable, optional
        ``modes(t)``: the mode key at time ``t`` (for :attr:`Piece.mode`).
    """

    def __init__(self, states, times, points, starts, interpolants=None, first=None, modes=None):
        self.states = tuple(states)
        self.times = np.asarray(times, dtype=float)
        self.points = np.asarray(points, dtype=float).reshape(len(self.times), len(self.states))
        bounds = np.append(np.asarray(starts, dtype=np.int64), len(self.times))
        begin, stop = bounds[:-1], bounds[1:]
        keep = np.flatnonzero(stop - begin > 1)  # segments of positive duration only
        keep = keep[self.times[stop[keep] - 1] > self.times[begin[keep]]]
        self._starts, self._stops = begin[keep], stop[keep]
        self.interpolants = interpolants
        if interpolants is not None:
            iv = np.append(np.asarray(first, dtype=np.int64), len(interpolants))
            self._iv_start, self._iv_stop = iv[:-1][keep], iv[1:][keep]
        self._modes = modes

    # -- the segments ------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._starts)

    @property
    def segment_starts(self) -> np.ndarray:
        """The start time of each segment (of positive duration)."""
        return self.times[self._starts]

    @property
    def segment_ends(self) -> np.ndarray:
        """The end time of each segment."""
        return self.times[self._stops - 1]

    @property
    def segment_rows(self) -> np.ndarray:
        """The index of each segment's first point and of its first interpolant (0 without
        dense output), shape ``(len(self), 2)``."""
        first = self._iv_start if self.interpolants is not None else np.zeros_like(self._starts)
        return np.stack([self._starts, first], axis=1)

    def segment_end_state(self, k: int) -> np.ndarray:
        """The state at the end of segment ``k``."""
        return self.points[self._stops[k] - 1]

    @cached_property
    def pieces(self) -> tuple[Piece, ...]:
        """The segments as :class:`Piece` objects."""
        out = []
        for k, (a, b) in enumerate(zip(self._starts.tolist(), self._stops.tolist())):
            mode = self._modes(self.times[a]) if self._modes is not None else None
            sol = _Dense(self, k) if self.interpolants is not None else None
            out.append(Piece(mode, self.times[a:b], self.points[a:b].T, sol))
        return tuple(out)

    @property
    def t_start(self) -> float:
        return float(self.times[self._starts[0]]) if len(self) else math.nan

    @property
    def t_end(self) -> float:
        return float(self.times[self._stops[-1] - 1]) if len(self) else math.nan

    def _evaluate(self, times: np.ndarray, pieces: np.ndarray) -> np.ndarray:
        """The states at ``times`` in ``pieces`` (one per time)."""
        spans = self.interpolants.spans
        which = np.searchsorted(spans[:, 0], times, side="left") - 1
        which = np.clip(which, self._iv_start[pieces], self._iv_stop[pieces] - 1)
        return self.interpolants.evaluate(times, which)

    def locate(self, times: np.ndarray) -> np.ndarray:
        """The segment holding each of ``times`` (the later one at an event time)."""
        return np.clip(np.searchsorted(self.segment_starts, times, side="right") - 1, 0, None)

    def __call__(self, time: float | np.ndarray) -> np.ndarray:
        """The state at ``time``: shape ``(n_states,)`` for a scalar, ``(n_states, n)`` else."""
        if not len(self):
            raise ValueError("the trajectory is empty")
        if self.interpolants is None:
            raise ValueError("this run kept no dense output (dense=False)")
        times = np.asarray(time, dtype=float)
        flat = np.atleast_1d(times).ravel()
        if flat.size and (flat.min() < self.t_start or flat.max() > self.t_end):
            raise ValueError(
                f"time outside the trajectory's span [{self.t_start:g}, {self.t_end:g}]"
            )
        out = self._evaluate(flat, self.locate(flat)).T
        return out[:, 0] if times.ndim == 0 else out

    @cached_property
    def t(self) -> np.ndarray:
        """The integrator's accepted times of all segments (an event time appears twice)."""
        if not len(self):
            return np.empty(0)
        return np.concatenate([self.times[a:b] for a, b in zip(self._starts, self._stops)])

    @cached_property
    def y(self) -> np.ndarray:
        """The states at :attr:`t`, shape ``(n_states, len(t))``."""
        if not len(self):
            return np.empty((len(self.states), 0))
        return np.concatenate([self.points[a:b] for a, b in zip(self._starts, self._stops)]).T


@dataclass
class Counters:
    """Work counters of a run.

    Attributes
    ----------
    n_rhs : int
        Right-hand-side (flow) evaluations.
    n_steps : int
        Accepted integration steps.
    n_segments : int
        Integration segments.
    n_transitions : int
        Edges taken (cascades included).
    n_crossings : int
        Crossings of discontinuity surfaces inside a mode.
    n_calls : int
        Calls of the compiled event loop (:func:`hybridrill.engine.loop.advance`): one for a
        whole run on the compiled backend, plus one per pause of a long run (every
        ``CHUNK`` steps, to hand its records over); on the scipy backend, one more per segment.
    """

    n_rhs: int = 0
    n_steps: int = 0
    n_segments: int = 0
    n_transitions: int = 0
    n_crossings: int = 0
    n_calls: int = 0

    @property
    def n_events(self) -> int:
        """Discrete events: edges taken plus surface crossings."""
        return self.n_transitions + self.n_crossings


@dataclass
class Result:
    """What a simulation computed.

    Attributes
    ----------
    automaton : Automaton
        The automaton simulated.
    parameters : dict of str to float
        The parameter values used.
    t_start, t_end : float
        The requested time span.
    t_final : float
        The time reached (``t_end`` unless the run stopped early).
    status : {"completed", "zeno", "failed", "timeout", "interrupted"}
    message : str
        The diagnosis when the run stopped early, else ``""``.
    trace : ModeTrace
    trajectory : Trajectory
        Dense output (when the run kept it) and the integrator's steps.
    final_state : dict of str to float
    final_mode : hashable
    counters : Counters
    timing : dict
        ``compile_s`` (kernels compiled during this run) and ``simulate_s`` (the rest).
    notes : list of str
        What the run suggests is not what the model meant (a controller saturated for the whole
        run, a reference speed never reached; :func:`hybridrill.analysis.run_notes`), added by
        :meth:`hybridrill.Model.simulate`.
    """

    automaton: Automaton
    parameters: Mapping[str, float]
    t_start: float
    t_end: float
    t_final: float
    status: str
    message: str
    trace: ModeTrace
    trajectory: Trajectory
    final_state: Mapping[str, float]
    final_mode: Hashable
    counters: Counters = field(default_factory=Counters)
    timing: Mapping[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def states(self) -> tuple[str, ...]:
        """The state names, in state-vector order."""
        return self.trajectory.states

    @property
    def t(self) -> np.ndarray:
        """The integrator's accepted times (see :attr:`Trajectory.t`)."""
        return self.trajectory.t

    @property
    def y(self) -> np.ndarray:
        """The states at :attr:`t`."""
        return self.trajectory.y

    def __call__(self, time: float | np.ndarray) -> np.ndarray:
        """The state at ``time`` from the dense trajectory (see :class:`Trajectory`)."""
        return self.trajectory(time)

    def sample(self, dt: float) -> tuple[np.ndarray, np.ndarray, list]:
        """Sample the run at ``t_start + k*dt`` up to ``t_final`` (``t_final`` is a sample when
        the span is a multiple of ``dt``).

        Returns
        -------
        times : numpy.ndarray
        states : numpy.ndarray
            Shape ``(n_states, len(times))``.
        modes : list
            The mode active at each time.

        Raises
        ------
        ValueError
            If ``dt`` is not positive and finite, the samples would be more than
            :data:`MAX_SAMPLES`, or the run has no trajectory.
        """
        count = sample_count(self.t_final - self.t_start, dt)
        if not len(self.trajectory):
            raise ValueError("the run has no trajectory to sample (it stopped at its start)")
        times = self.t_start + dt * np.arange(count)
        times[-1] = min(times[-1], self.t_final)
        return times, self.trajectory(times), [self.trace.mode_at(x) for x in times]

    def summary(self) -> dict:
        """The run as JSON-ready data (the stable keys of ``hybridrill run --json``)."""
        return {
            "t_end": float(self.t_end),
            "t_final": float(self.t_final),
            "status": self.status,
            "message": self.message,
            "n_events": self.counters.n_events,
            "n_transitions": self.counters.n_transitions,
            "n_crossings": self.counters.n_crossings,
            "n_rhs": self.counters.n_rhs,
            "n_steps": self.counters.n_steps,
            "timing": {k: float(v) for k, v in self.timing.items()},
            "segments": [s.to_dict() for s in self.trace],
            "final_mode": self.automaton.mode_label(self.final_mode),
            "final_state": {k: float(v) for k, v in self.final_state.items()},
        }

    def __repr__(self) -> str:
        return (
            f"Result({self.status}, t = {self.t_start:g} .. {self.t_final:g}, "
            f"{len(self.trace)} segments, {self.counters.n_events} events)"
        )

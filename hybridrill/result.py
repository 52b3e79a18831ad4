"""The result of a simulation: a dense trajectory, the mode trace, counters and timing."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .trace import ModeTrace

__all__ = ["Piece", "Trajectory", "Counters", "Result"]


@dataclass(frozen=True)
class Piece:
    """One integration segment: the solver's steps and, if kept, its dense output.

    Attributes
    ----------
    mode : hashable
        The mode the segment integrated.
    t : numpy.ndarray
        The solver's accepted times, ``t[0]`` the start and ``t[-1]`` the end.
    y : numpy.ndarray
        The states at those times, shape ``(n_states, len(t))``.
    sol : callable or None
        scipy's :class:`~scipy.integrate.OdeSolution` over ``[t[0], t[-1]]``.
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


class Trajectory:
    """The piecewise-continuous state trajectory of a run, callable at any time.

    At an event time the state may jump (a reset); the trajectory is right-continuous there: it
    returns the state after the reset.

    Parameters
    ----------
    pieces : sequence of Piece
        In time order, touching.
    states : sequence of str
        The state names.
    """

    def __init__(self, pieces: Sequence[Piece], states: Sequence[str]):
        self.pieces = tuple(p for p in pieces if p.t_end > p.t_start)
        self.states = tuple(states)
        self._starts = np.array([p.t_start for p in self.pieces])

    @property
    def t_start(self) -> float:
        return float(self._starts[0]) if self.pieces else math.nan

    @property
    def t_end(self) -> float:
        return self.pieces[-1].t_end if self.pieces else math.nan

    def __call__(self, time: float | np.ndarray) -> np.ndarray:
        """The state at ``time``: shape ``(n_states,)`` for a scalar, ``(n_states, n)`` else."""
        if not self.pieces:
            raise ValueError("the trajectory is empty")
        if any(p.sol is None for p in self.pieces):
            raise ValueError("this run kept no dense output (dense=False)")
        times = np.asarray(time, dtype=float)
        flat = np.atleast_1d(times)
        if flat.size and (flat.min() < self.t_start or flat.max() > self.t_end):
            raise ValueError(
                f"time outside the trajectory's span [{self.t_start:g}, {self.t_end:g}]"
            )
        out = np.empty((len(self.states), flat.size))
        for index, where in self.locate(flat):
            out[:, where] = self.pieces[index].sol(flat[where])
        return out[:, 0] if times.ndim == 0 else out

    def locate(self, times: np.ndarray) -> list[tuple[int, slice | np.ndarray]]:
        """Which piece holds each of ``times`` (the later one at an event time): a list of
        ``(piece index, where)``, ``where`` the positions in ``times`` (a slice when ``times``
        are sorted, as samples usually are)."""
        if len(times) > 1 and not np.all(times[1:] >= times[:-1]):
            which = np.clip(np.searchsorted(self._starts, times, side="right") - 1, 0, None)
            return [(int(k), np.flatnonzero(which == k)) for k in np.unique(which)]
        bounds = [0, *np.searchsorted(times, self._starts[1:], side="left").tolist(), len(times)]
        return [(k, slice(a, b)) for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])) if b > a]

    @cached_property
    def t(self) -> np.ndarray:
        """The solver's accepted times of all pieces (an event time appears twice)."""
        return np.concatenate([p.t for p in self.pieces]) if self.pieces else np.empty(0)

    @cached_property
    def y(self) -> np.ndarray:
        """The states at :attr:`t`, shape ``(n_states, len(t))``."""
        if not self.pieces:
            return np.empty((len(self.states), 0))
        return np.concatenate([p.y for p in self.pieces], axis=1)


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
        Calls of :func:`scipy.integrate.solve_ivp`.
    n_transitions : int
        Edges taken (cascades included).
    n_crossings : int
        Crossings of discontinuity surfaces inside a mode.
    """

    n_rhs: int = 0
    n_steps: int = 0
    n_segments: int = 0
    n_transitions: int = 0
    n_crossings: int = 0

    @property
    def n_events(self) -> int:
        """Discrete events: edges taken plus surface crossings."""
        return self.n_transitions + self.n_crossings


@dataclass
class Result:
    """What a simulation computed.

    Attributes
    ----------
    automaton : HybridAutomaton
        The automaton simulated.
    parameters : dict of str to float
        The parameter values used.
    t_start, t_end : float
        The requested time span.
    t_final : float
        The time reached (``t_end`` unless the run stopped early).
    status : {"completed", "zeno", "failed"}
    message : str
        The diagnosis when the run stopped early, else ``""``.
    trace : ModeTrace
    trajectory : Trajectory
        Dense output (when the run kept it) and the solver's steps.
    final_state : dict of str to float
    final_mode : hashable
    counters : Counters
    timing : dict
        ``compile_s`` (modes compiled during this run) and ``simulate_s`` (the rest).
    """

    automaton: object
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

    @property
    def states(self) -> tuple[str, ...]:
        """The state names, in state-vector order."""
        return self.trajectory.states

    @property
    def t(self) -> np.ndarray:
        """The solver's accepted times (see :attr:`Trajectory.t`)."""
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
        """
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a positive number, got {dt!r}")
        if not self.trajectory.pieces:
            raise ValueError("the run has no trajectory to sample (it stopped at its start)")
        span = self.t_final - self.t_start
        count = int(math.floor(span / dt * (1 + 1e-12))) + 1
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

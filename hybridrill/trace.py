"""The mode trace: which component changed mode, when, and by which edge.

A run records its mode changes in columns (:class:`ModeTrace`), one row per **transition**:
the time, the component, the mode it left, the edge, the mode it entered, the event it belongs
to (the edges of synchronised components share one), and the component's own state before and
after the edge's reset. This stays compact for a model of thousands of components.

Two views are built from it, on demand:

* the **visits** of the model's mode (a :class:`Visit` per stay of the mode vector, in time
  order, touching: each event ends one and starts the next, the edges of synchronised
  components together; a mode that an instantaneous cascade passes through is a visit of zero
  duration): ``trace[i]``, ``trace.modes``, ``trace.table()``; ``trace.edges`` and
  ``trace.times()`` list the transitions, edge by edge;
* the visits of one component's modes (:meth:`ModeTrace.component`), for models too large
  for the first view to be useful.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["Visit", "ModeTrace", "ComponentTrace", "StateHistory", "mode_text"]


CHECKPOINT_ENTRIES = 4_000_000
"""The most mode numbers a :class:`ModeTrace` keeps to find the mode vector of any visit."""

MODE_TEXT_COMPONENTS = 8
"""Above this many components, a mode label is shown as a census of its modes."""


def mode_text(label: Mapping[str, str]) -> str:
    """A mode label as text: ``stick``, or ``pid=linear;bit=stick`` for several components
    (components whose only mode is ``run`` are left out); above
    :data:`MODE_TEXT_COMPONENTS` components, how many are in each mode
    (``stick 79, transition 1, slip 20, run 102``)."""
    if len(label) == 1:
        return next(iter(label.values()))
    if len(label) > MODE_TEXT_COMPONENTS:
        return ", ".join(f"{m} {n}" for m, n in Counter(label.values()).items())
    shown = [f"{c}={m}" for c, m in label.items() if m != "run"]
    return ";".join(shown or (f"{c}={m}" for c, m in label.items()))


@dataclass(frozen=True)
class Visit:
    """One stay of the model in a mode.

    Attributes
    ----------
    mode : hashable
        The mode's key in the automaton (a name, or a tuple of component modes).
    label : dict of str to str
        The mode as ``{component: mode name}``.
    t_start, t_end : float
        Entry and exit times.
    x_start, x_end : numpy.ndarray
        The state at entry (after the reset that led here) and at exit (before the reset of the
        edge that ended the visit).
    edge : str or None
        The label of the edge that ended the visit (the edges of one synchronised event joined
        by ``" + "``); ``None`` for the last one.
    """

    mode: Hashable
    label: Mapping[str, str]
    t_start: float
    t_end: float
    x_start: np.ndarray
    x_end: np.ndarray
    edge: str | None

    @property
    def duration(self) -> float:
        """``t_end - t_start``."""
        return self.t_end - self.t_start

    def to_dict(self) -> dict:
        """The JSON form: ``t_start``, ``t_end``, ``mode`` (the label) and ``edge``."""
        return {
            "t_start": float(self.t_start),
            "t_end": float(self.t_end),
            "mode": dict(self.label),
            "edge": self.edge,
        }


@dataclass(frozen=True)
class ComponentTrace:
    """The visits of one component's modes, in columns.

    Attributes
    ----------
    name : str
    modes : list of str
        The mode of each visit.
    t_start, t_end : numpy.ndarray
        When each visit began and ended.
    edges : list of str or None
        The edge that ended each visit (its label in the component; ``None`` for the last).
    """

    name: str
    modes: list[str]
    t_start: np.ndarray
    t_end: np.ndarray
    edges: list[str | None]

    def __len__(self) -> int:
        return len(self.modes)

    def time_in_mode(self) -> dict[str, float]:
        """Total time in each mode."""
        total: dict[str, float] = {}
        for mode, duration in zip(self.modes, (self.t_end - self.t_start).tolist()):
            total[mode] = total.get(mode, 0.0) + duration
        return total


class ModeTrace(Sequence[Visit]):
    """The mode changes of a run (see the module docstring).

    Parameters
    ----------
    naming
        What names the modes and edges: the run's layout
        (:class:`hybridrill.engine.layout.Layout`).
    t_start, t_final : float
        The span of the run.
    initial : numpy.ndarray
        The mode of each component at ``t_start``.
    times : numpy.ndarray
        The time of each transition.
    table : numpy.ndarray, shape (n, 6)
        Per transition: component, source mode, edge (in its source mode), target mode, event,
        offset of its local states in ``local``.
    local : numpy.ndarray
        The component's state before the reset, then after it, for each transition.
    states : StateHistory, optional
        Where the whole state at a transition comes from (the trajectory); without it,
        :attr:`Visit.x_start` and :attr:`Visit.x_end` are not available.
    """

    def __init__(self, naming, t_start, t_final, initial, times, table, local, states=None):
        self.naming = naming
        self.t_start, self.t_final = float(t_start), float(t_final)
        self.initial = np.asarray(initial, dtype=np.int64)
        self._t = np.asarray(times, dtype=float)
        self._rows = np.asarray(table, dtype=np.int64).reshape(len(self._t), 6)
        self._local = np.asarray(local, dtype=float)
        self.states = states
        events = self._rows[:, 4]
        new = np.ones(len(events), dtype=bool)
        new[1:] = events[1:] != events[:-1]
        self._first = np.append(np.flatnonzero(new), len(events))  # each event's transitions
        self._te = self._t[self._first[:-1]]  # the time of each event

    # -- the transitions ---------------------------------------------------------------------
    @property
    def n_transitions(self) -> int:
        """The number of transitions (edges taken)."""
        return len(self._t)

    @property
    def transition_times(self) -> np.ndarray:
        """The time of each transition."""
        return self._t

    @property
    def transition_table(self) -> np.ndarray:
        """Per transition: component, source mode, edge, target mode, event, offset of its
        local states (see the class docstring)."""
        return self._rows

    def local_states(self, q: int) -> tuple[np.ndarray, np.ndarray]:
        """The component's own state before and after transition ``q``."""
        i, offset = int(self._rows[q, 0]), int(self._rows[q, 5])
        n = self.states.sizes[i] if self.states is not None else (len(self._local) - offset) // 2
        return self._local[offset : offset + n], self._local[offset + n : offset + 2 * n]

    @cached_property
    def edge_labels(self) -> list[str]:
        """The label of each transition's edge (``component.edge`` in a composition)."""
        labels = {}
        out = []
        for row in self._rows[:, :3].tolist():
            key = tuple(row)
            if key not in labels:
                labels[key] = self.naming.edge_label(*key)
            out.append(labels[key])
        return out

    @property
    def n_events(self) -> int:
        """The number of events that took edges (synchronised edges are one)."""
        return len(self._te)

    @property
    def event_times(self) -> np.ndarray:
        """The time of each event that took edges."""
        return self._te

    @cached_property
    def _checkpoints(self) -> tuple[int, np.ndarray]:
        """``(stride, marks)``: the mode vector after every ``stride``-th event, ``stride``
        chosen so that ``marks`` holds at most :data:`CHECKPOINT_ENTRIES` numbers (a run of
        a thousand components and a million events does not keep a billion)."""
        visits, width = len(self._te) + 1, max(len(self.initial), 1)
        stride = max(1, -(-visits * width // CHECKPOINT_ENTRIES))
        bounds = self._first[:visits:stride]  # the first transition after each mark
        marks = np.repeat(self.initial[None, :], len(bounds), axis=0)
        components, targets = self._rows[:, 0], self._rows[:, 3]
        order = np.argsort(components, kind="stable")  # by component, in time within each
        starts = np.searchsorted(components[order], np.arange(len(self.initial) + 1))
        for i in np.flatnonzero(np.diff(starts)).tolist():
            rows = order[starts[i] : starts[i + 1]]
            last = np.searchsorted(rows, bounds, side="left") - 1  # its last row before each
            taken = last >= 0
            marks[taken, i] = targets[rows[last[taken]]]
        return stride, marks

    def _vector(self, visit: int) -> np.ndarray:
        """The mode vector of visit ``visit``: its mark, and the transitions since."""
        stride, marks = self._checkpoints
        vector = marks[visit // stride].copy()
        self._apply(vector, self._first[visit - visit % stride], self._first[visit])
        return vector

    def _apply(self, vector: np.ndarray, a: int, b: int) -> None:
        """Take transitions ``a`` to ``b - 1`` into ``vector`` (the last of a component's
        counts)."""
        if b > a:
            components = self._rows[a:b, 0][::-1]
            _, last = np.unique(components, return_index=True)
            vector[components[last]] = self._rows[a:b, 3][::-1][last]

    def _visits(self, visits: Sequence[int] | np.ndarray) -> np.ndarray:
        """The mode vectors of ``visits`` (in any order), shape ``(len(visits), components)``."""
        # each distinct visit built once, in order, from the last (or its checkpoint)
        unique, inverse = np.unique(np.asarray(visits, dtype=np.int64), return_inverse=True)
        out = np.empty((len(unique), len(self.initial)), dtype=np.int64)
        stride, marks = self._checkpoints
        vector, at = None, -1
        for k, v in enumerate(unique.tolist()):
            if vector is None or v // stride != at // stride:
                vector = self._vector(v)
            else:
                self._apply(vector, self._first[at], self._first[v])
            at = v
            out[k] = vector
        return out[inverse.ravel()]

    def _event_edge(self, e: int) -> str:
        return " + ".join(self.edge_labels[self._first[e] : self._first[e + 1]])

    # -- the visits --------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._te) + 1

    def __getitem__(self, index):  # type: ignore[override]
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        n = len(self)
        if index < 0:
            index += n
        if not 0 <= index < n:
            raise IndexError("visit index out of range")
        vector = self._vector(index)
        key = self.naming.mode_key(vector)
        last = index == n - 1
        t_start = self.t_start if index == 0 else float(self._te[index - 1])
        t_end = self.t_final if last else float(self._te[index])
        x_start = x_end = None
        if self.states is not None:
            if index:
                x_start = self.states.after(self, int(self._first[index]) - 1)
            else:
                x_start = self.states.initial
            x_end = self.states.final if last else self.states.before(self, self._first[index])
        return Visit(
            mode=key,
            label=self.naming.label(vector),
            t_start=t_start,
            t_end=t_end,
            x_start=x_start,
            x_end=x_end,
            edge=None if last else self._event_edge(index),
        )

    def __iter__(self) -> Iterator[Visit]:
        return (self[i] for i in range(len(self)))

    @property
    def modes(self) -> list[Hashable]:
        """The mode of each visit."""
        keys: dict[bytes, Hashable] = {}
        out = []
        for start in range(0, len(self), 4096):  # a block of visits at a time
            for vector in self._visits(np.arange(start, min(start + 4096, len(self)))):
                data = vector.tobytes()
                if data not in keys:
                    keys[data] = self.naming.mode_key(vector)
                out.append(keys[data])
        return out

    @property
    def edges(self) -> list[str]:
        """The labels of the edges taken, in order."""
        return list(self.edge_labels)

    def times(self, edge: str | None = None) -> np.ndarray:
        """The times at which edges were taken (only ``edge`` if given)."""
        if edge is None:
            return self._t.copy()
        return self._t[np.array([label == edge for label in self.edge_labels], dtype=bool)]

    def time_in_mode(self) -> dict[Hashable, float]:
        """Total time spent in each mode."""
        starts = np.concatenate([[self.t_start], self._te])
        ends = np.concatenate([self._te, [self.t_final]])
        total: dict[Hashable, float] = {}
        for mode, duration in zip(self.modes, (ends - starts).tolist()):
            total[mode] = total.get(mode, 0.0) + duration
        return total

    def transitions(self) -> Counter:
        """How often each edge was taken."""
        return Counter(self.edge_labels)

    def mode_at(self, time: float) -> Hashable:
        """The mode active at ``time`` (right-continuous: at a switch, the mode entered)."""
        if time < self.t_start:
            raise ValueError(f"time {time} is before the start of the trace")
        index = int(np.searchsorted(self._te, time, side="right"))
        return self.naming.mode_key(self._vector(index))

    def vectors_at(self, times: np.ndarray) -> np.ndarray:
        """The mode vector at each of ``times`` (right-continuous), shape
        ``(len(times), components)``."""
        return self._visits(np.searchsorted(self._te, np.ravel(times), side="right"))

    def component(self, name: str) -> ComponentTrace:
        """The visits of component ``name``'s modes."""
        i = list(self.naming.names).index(name)
        rows = np.flatnonzero(self._rows[:, 0] == i)
        modes = [int(self.initial[i]), *self._rows[rows, 3].tolist()]
        kernel = self.naming.kernel(i)
        part = self.naming.part(i)
        edges = [
            part.edges[kernel.edges[source, j, 7]].label
            for source, j in self._rows[rows][:, [1, 2]].tolist()
        ]
        times = self._t[rows]
        return ComponentTrace(
            name=name,
            modes=[kernel.mode_names[m] for m in modes],
            t_start=np.concatenate([[self.t_start], times]),
            t_end=np.concatenate([times, [self.t_final]]),
            edges=[*edges, None],
        )

    def __repr__(self) -> str:
        return f"ModeTrace({len(self)} visits, {len(self._t)} transitions)"

    def table(self, limit: int | None = 20) -> str:
        """A readable table of the visits (the first and last ``limit // 2`` if longer)."""
        n = len(self)
        rows: list[int | None] = list(range(n))
        if limit is not None and n > limit:
            half = max(limit // 2, 1)
            rows = [*range(half), None, *range(n - half, n)]
        lines = [f"{'#':>5}  {'t_start':>14}  {'t_end':>14}  {'mode':<24} edge"]
        for i in rows:
            if i is None:
                lines.append(f"{'...':>5}")
                continue
            v = self[i]
            mode = (
                mode_text(v.label)
                if len(v.label) > MODE_TEXT_COMPONENTS
                else ",".join(v.label.values())
            )
            lines.append(f"{i:>5}  {v.t_start:>14.9g}  {v.t_end:>14.9g}  {mode:<24} {v.edge or ''}")
        return "\n".join(lines)


class StateHistory:
    """The whole state before and after each transition, from the trajectory's steps and the
    transitions' local states (see :class:`ModeTrace`).

    Parameters
    ----------
    initial, final : numpy.ndarray
        The state at the start and at the end of the run.
    ends : numpy.ndarray
        The end time of each integration segment, in order.
    last : callable
        ``last(k)``: the state at the end of segment ``k``.
    offsets, sizes : sequence of int
        The offset and number of each component's states in the state vector.
    """

    def __init__(self, initial, final, ends, last, offsets: Sequence[int], sizes: Sequence[int]):
        self.initial, self.final = np.asarray(initial), np.asarray(final)
        self.ends, self.last = np.asarray(ends), last
        self.offsets, self.sizes = list(offsets), list(sizes)

    def before(self, trace: ModeTrace, q: int) -> np.ndarray:
        """The state just before transition ``q``."""
        t = trace.transition_times[q]
        k = int(np.searchsorted(self.ends, t, side="right")) - 1
        if k >= 0:
            x, since = np.array(self.last(k), dtype=float), self.ends[k]
        else:
            x, since = self.initial.copy(), trace.t_start
        first = int(np.searchsorted(trace.transition_times, since, side="left"))
        for r in range(first, q):
            self._apply(trace, r, x)
        return x

    def after(self, trace: ModeTrace, q: int) -> np.ndarray:
        """The state just after transition ``q``."""
        x = self.before(trace, q)
        self._apply(trace, q, x)
        return x

    def _apply(self, trace: ModeTrace, r: int, x: np.ndarray) -> None:
        i = int(trace.transition_table[r, 0])
        start = self.offsets[i]
        x[start : start + self.sizes[i]] = trace.local_states(r)[1]

"""The mode trace: which mode, when, and which edge ended it.

A :class:`ModeTrace` is a sequence of :class:`Segment`, one per visit of a mode, in time order.
Consecutive segments touch: each starts when the previous one ends. A mode that an instantaneous
cascade of edges passes through appears as a segment of zero duration.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Segment", "ModeTrace", "mode_text"]


def mode_text(label: Mapping[str, str]) -> str:
    """A mode label as text: ``stick``, or ``pid=linear;bit=stick`` for several components
    (components whose only mode is ``run`` are left out)."""
    if len(label) == 1:
        return next(iter(label.values()))
    shown = [f"{c}={m}" for c, m in label.items() if m != "run"]
    return ";".join(shown or (f"{c}={m}" for c, m in label.items()))


@dataclass(frozen=True)
class Segment:
    """One visit of a mode.

    Attributes
    ----------
    mode : hashable
        The mode's key in the automaton.
    label : dict of str to str
        The mode as ``{component: mode name}``.
    t_start, t_end : float
        Entry and exit times.
    x_start, x_end : numpy.ndarray
        The state at entry (after the reset that led here) and at exit (before the reset of the
        edge that ended the segment).
    edge : str or None
        The label of the edge that ended the segment; ``None`` for the last segment.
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


class ModeTrace(Sequence[Segment]):
    """The sequence of mode visits of a run.

    Parameters
    ----------
    segments : sequence of Segment
        In time order.
    """

    def __init__(self, segments: Sequence[Segment]):
        self._segments = tuple(segments)
        self._starts = np.array([s.t_start for s in self._segments])

    def __len__(self) -> int:
        return len(self._segments)

    def __getitem__(self, index):  # type: ignore[override]
        if isinstance(index, slice):
            return ModeTrace(self._segments[index])
        return self._segments[index]

    def __iter__(self) -> Iterator[Segment]:
        return iter(self._segments)

    @property
    def modes(self) -> list[Hashable]:
        """The mode of each segment."""
        return [s.mode for s in self._segments]

    @property
    def edges(self) -> list[str]:
        """The labels of the edges taken, in order."""
        return [s.edge for s in self._segments if s.edge is not None]

    def times(self, edge: str | None = None) -> np.ndarray:
        """The times at which edges were taken (only ``edge`` if given)."""
        return np.array(
            [s.t_end for s in self._segments if s.edge is not None and edge in (None, s.edge)]
        )

    def time_in_mode(self) -> dict[Hashable, float]:
        """Total time spent in each mode."""
        total: dict[Hashable, float] = {}
        for s in self._segments:
            total[s.mode] = total.get(s.mode, 0.0) + s.duration
        return total

    def transitions(self) -> Counter:
        """How often each edge was taken."""
        return Counter(self.edges)

    def mode_at(self, time: float) -> Hashable:
        """The mode active at ``time`` (right-continuous: at a switch, the mode entered)."""
        index = int(np.searchsorted(self._starts, time, side="right")) - 1
        if index < 0:
            raise ValueError(f"time {time} is before the start of the trace")
        return self._segments[index].mode

    def __repr__(self) -> str:
        return f"ModeTrace({len(self)} segments)"

    def table(self, limit: int | None = 20) -> str:
        """A readable table of the segments (the first and last ``limit // 2`` if longer)."""
        rows = list(enumerate(self._segments))
        if limit is not None and len(rows) > limit:
            half = max(limit // 2, 1)
            rows = rows[:half] + [None] + rows[-half:]
        lines = [f"{'#':>5}  {'t_start':>14}  {'t_end':>14}  {'mode':<24} edge"]
        for row in rows:
            if row is None:
                lines.append(f"{'...':>5}")
                continue
            i, s = row
            mode = ",".join(f"{v}" for v in s.label.values())
            lines.append(f"{i:>5}  {s.t_start:>14.9g}  {s.t_end:>14.9g}  {mode:<24} {s.edge or ''}")
        return "\n".join(lines)

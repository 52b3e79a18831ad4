"""Zeno and event-limit detection.

A run stops as Zeno when it has had more than ``max_events`` events in all, or when its last
``window`` events took less than ``window / max_rate`` units of simulated time. The diagnosis
names the time span and the events that were cycling. The later edges of an instantaneous
cascade are not counted in the window (they happen at one instant; the cascade has a limit of its
own), but they count in the total.
"""

from __future__ import annotations

from collections import Counter, deque

__all__ = ["EventLimits"]


class EventLimits:
    """The event limits of one run.

    Parameters
    ----------
    max_events : int
        Largest number of events in a run.
    max_rate : float
        Largest number of events per unit of simulated time, over the last ``window`` events.
    window : int
    """

    def __init__(self, max_events: int, max_rate: float, window: int):
        self.max_events = max_events
        self.max_rate = max_rate
        self.window = window
        self.recent: deque[tuple[float, str]] = deque(maxlen=window)

    def check(self, t: float, what: str, n_events: int, rate: bool = True) -> str | None:
        """Record an event ``what`` at ``t`` (the run's ``n_events``-th); return the diagnosis
        if a limit is exceeded, else ``None``. ``rate``: count it in the window. ``what`` is
        a name, or a function that returns it (called only for a diagnosis)."""
        if n_events > self.max_events:
            return f"more than {self.max_events} events (max_events); the last at t = {t:.12g}"
        if not rate:
            return None
        self.recent.append((t, what))
        if len(self.recent) < self.window:
            return None
        first = self.recent[0][0]
        span = t - first
        if span * self.max_rate >= self.window:
            return None
        cycling = Counter(w if isinstance(w, str) else w() for _, w in self.recent).most_common(4)
        names = ", ".join(f"{w} ({n}x)" for w, n in cycling)
        return (
            f"Zeno behaviour: {self.window} events within {span:.3g} time units (limit "
            f"{self.max_rate:g} per unit time) from t = {first:.12g} to t = {t:.12g}; "
            f"cycling: {names}"
        )

"""The time window a run's metrics are taken over."""

from __future__ import annotations

from ..result import Result

__all__ = ["default_window", "clip_window"]


def default_window(result: Result) -> tuple[float, float]:
    """The second half of the run."""
    return (0.5 * (result.t_start + result.t_final), result.t_final)


def clip_window(result: Result, window: tuple[float, float] | None) -> tuple[float, float]:
    """``window`` (default :func:`default_window`) cut to the run's span.

    Raises
    ------
    ValueError
        If no part of the run is left.
    """
    t0, t1 = default_window(result) if window is None else window
    t0, t1 = max(t0, result.t_start), min(t1, result.t_final)
    if not t1 > t0:
        raise ValueError(f"the window [{t0:g}, {t1:g}] holds no part of the run")
    return t0, t1

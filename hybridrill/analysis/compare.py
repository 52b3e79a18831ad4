"""Two runs side by side: e.g. a stick-slip remedy off against on."""

from __future__ import annotations

from ..result import Result
from .metrics import model_metrics
from .phases import Phase, component_phases

__all__ = ["compare_runs", "metric_differences", "first_divergence", "DIVERGENCE_RTOL"]

DIVERGENCE_RTOL = 1e-6
"""How far apart, relative to the runs' span, two phase ends may be and still be the same
time: runs that are equal but for rounding (event times a few 1e-8 s apart after a minute) do
not part."""


def compare_runs(
    model_a,
    run_a: Result,
    model_b,
    run_b: Result,
    window: tuple[float, float] | None = None,
    rtol: float = DIVERGENCE_RTOL,
) -> dict:
    """Metrics of two runs, their differences, and where their bit mode traces part.

    Parameters
    ----------
    model_a, run_a, model_b, run_b
        The two models and their runs.
    window : (float, float), optional
        The metrics' window (default: the second half of each run).
    rtol : float, optional
        The tolerance of :func:`first_divergence`, relative to the runs' span.

    Returns
    -------
    dict
        ``a`` and ``b`` (each run's metrics), ``difference`` (``b - a`` for every numeric
        metric both have), and ``first_divergence``: the first time at which the bit is in a
        different mode in the two runs (``None`` if never, over the shorter run).
    """
    a, b = model_metrics(model_a, run_a, window), model_metrics(model_b, run_b, window)
    divergence = first_divergence(
        component_phases(run_a.trace, "bit"), component_phases(run_b.trace, "bit"), rtol
    )
    return {"a": a, "b": b, "difference": metric_differences(a, b), "first_divergence": divergence}


def metric_differences(a: dict, b: dict) -> dict:
    """``b - a`` for every numeric metric both have."""
    return {
        k: b[k] - a[k]
        for k in a
        if k in b
        and isinstance(a[k], (int, float))
        and isinstance(b[k], (int, float))
        and not isinstance(a[k], bool)
        and not isinstance(b[k], bool)
    }


def first_divergence(
    phases_a: list[Phase], phases_b: list[Phase], rtol: float = DIVERGENCE_RTOL
) -> float | None:
    """The first time at which two phase sequences of a component are in different modes
    (``None`` if never, over the shorter one).

    Parameters
    ----------
    phases_a, phases_b : list of Phase
        The component's phases in the two runs.
    rtol : float, optional
        Two phase ends closer than ``rtol`` times the runs' span (from the earlier start to the
        later end of both) are the same time; ``0`` compares them exactly.

    Returns
    -------
    float or None
        The start of the first pair of phases in different modes, or the earlier end of the
        first pair that ends at different times; ``None`` if they agree.

    Examples
    --------
    >>> a = [Phase("stick", 0.0, 6.558), Phase("slip", 6.558, 10.0)]
    >>> b = [Phase("stick", 0.0, 6.558 + 2.4e-8), Phase("slip", 6.558 + 2.4e-8, 10.0)]
    >>> first_divergence(a, b) is None, first_divergence(a, b, rtol=0.0)
    (True, 6.558)
    """
    tolerance = rtol * _span(phases_a, phases_b)
    for x, y in zip(phases_a, phases_b):
        if x.mode != y.mode:
            return min(x.t_start, y.t_start)
        if abs(x.t_end - y.t_end) > tolerance:
            return min(x.t_end, y.t_end)
    return None


def _span(*runs: list[Phase]) -> float:
    """From the earliest start to the latest end of the phases (``0`` without any)."""
    phases = [p for run in runs for p in run]
    if not phases:
        return 0.0
    return max(p.t_end for p in phases) - min(p.t_start for p in phases)

"""Two runs side by side: e.g. a stick-slip remedy off against on."""

from __future__ import annotations

from ..result import Result
from .metrics import model_metrics
from .phases import Phase, component_phases

__all__ = ["compare_runs", "metric_differences", "first_divergence"]


def compare_runs(model_a, run_a: Result, model_b, run_b: Result, window=None) -> dict:
    """Metrics of two runs, their differences, and where their bit mode traces part.

    Returns
    -------
    dict
        ``a`` and ``b`` (each run's metrics), ``difference`` (``b - a`` for every numeric
        metric both have), and ``first_divergence``: the first time at which the bit is in a
        different mode in the two runs (``None`` if never, over the shorter run).
    """
    a, b = model_metrics(model_a, run_a, window), model_metrics(model_b, run_b, window)
    divergence = first_divergence(
        component_phases(run_a.trace, "bit"), component_phases(run_b.trace, "bit")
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


def first_divergence(phases_a: list[Phase], phases_b: list[Phase]) -> float | None:
    """The first time at which two phase sequences of a component are in different modes
    (``None`` if never, over the shorter one)."""
    for x, y in zip(phases_a, phases_b):
        if x.mode != y.mode:
            return min(x.t_start, y.t_start)
        if x.t_end != y.t_end:
            return min(x.t_end, y.t_end)
    return None

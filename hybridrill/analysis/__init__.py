"""Analysis of runs.

* :mod:`~hybridrill.analysis.phases`: a component's own mode trace (its phases), time in each
  mode, dwell statistics, the transition-count matrix, stick onsets and their period; works on a
  run's :class:`~hybridrill.trace.ModeTrace` or on the segments of a ``--json`` document.
* :mod:`~hybridrill.analysis.metrics`: drillstring stick-slip metrics over a time window, from
  the bit's phases and the run's signals, and the classification of a run; many points run
  and measured in compiled batches (``measure_points``).
* :mod:`~hybridrill.analysis.meter`: what the metrics measure, and measuring a finished run
  (the meter of :mod:`hybridrill.engine.measure`).
* :mod:`~hybridrill.analysis.field`: a field string's metrics (surface torque, the bit's
  sticking, the break-off torque of the start-up, the fraction of the string stuck).
* :mod:`~hybridrill.analysis.compare`: two runs side by side (a controller off against on).
* :mod:`~hybridrill.analysis.document`: the same, for runs saved by ``hybridrill run --json``.
* :mod:`~hybridrill.analysis.notes`: notes on a run that likely does not do what its model
  meant (a controller saturated for the whole run, a set-point never reached).
"""

from .compare import DIVERGENCE_RTOL, compare_runs, first_divergence, metric_differences
from .document import analyze_document, compare_documents, load_run_document
from .field import (
    breakoff,
    first_release,
    oscillation_period,
    string_metrics,
    stuck_fraction,
    stuck_mask,
)
from .metrics import (
    CLASSES,
    PERIODIC_CV,
    STEADY_SEVERITY,
    Recorder,
    classify,
    default_window,
    drillstring_metrics,
    measure_points,
    model_metrics,
    return_map,
    stick_modes,
)
from .notes import RunWarning, run_notes
from .phases import (
    Phase,
    component_phases,
    phases_from_segments,
    stick_onsets,
    trace_statistics,
)

__all__ = [
    "RunWarning",
    "run_notes",
    "analyze_document",
    "compare_documents",
    "first_divergence",
    "DIVERGENCE_RTOL",
    "load_run_document",
    "metric_differences",
    "CLASSES",
    "PERIODIC_CV",
    "STEADY_SEVERITY",
    "Recorder",
    "measure_points",
    "return_map",
    "stick_modes",
    "Phase",
    "classify",
    "compare_runs",
    "component_phases",
    "default_window",
    "drillstring_metrics",
    "model_metrics",
    "phases_from_segments",
    "stick_onsets",
    "trace_statistics",
    "string_metrics",
    "stuck_fraction",
    "breakoff",
    "oscillation_period",
    "stuck_mask",
    "first_release",
]

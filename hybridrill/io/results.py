"""Writing results: the ``--json`` document and sampled CSV files."""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence

from ..result import Result
from ..signals import signals
from ..trace import mode_text
from .files import replace_atomically

__all__ = ["run_document", "write_csv"]


def run_document(model_name: str, result: Result, metrics: Mapping | None = None) -> dict:
    """The JSON document of ``hybridrill run --json``.

    A stable interface: later versions add keys, none removes or renames one.

    Parameters
    ----------
    model_name : str
    result : Result
        A completed or partial result.
    metrics : mapping, optional
        Analysis metrics to include under ``"metrics"``.

    Notes
    -----
    ``"trace"`` holds the trace statistics of every component that changes mode
    (:func:`hybridrill.analysis.trace_statistics` over the whole run).
    """
    from ..analysis.document import analyze_document

    summary = result.summary()
    document = {
        "model": model_name,
        "parameters": {k: float(v) for k, v in result.parameters.items()},
        **summary,
        "metrics": dict(metrics or {}),
    }
    document["trace"] = analyze_document(document)["components"] if document["segments"] else {}
    return _finite(document)


def _finite(value):
    """The document with every non-finite float replaced by ``None`` (JSON has no inf/NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


def write_csv(
    path: str | os.PathLike,
    result: Result,
    dt: float,
    names: Sequence[str] | None = None,
    aliases: Mapping[str, str] | None = None,
) -> int:
    """Write the run sampled every ``dt``: columns ``t``, the signals, ``mode``.

    The signals are ``names`` (states, outputs or ``aliases``), by default the states. The mode
    column gives the modes of the components that have more than one (``pid=high;bit=stick``).
    The file is written under a unique temporary name in its folder and renamed into place
    (:func:`~hybridrill.io.files.replace_atomically`), so that a reader never sees half a file
    and two runs writing the same file never mix their rows: the last to finish wins.

    Returns
    -------
    int
        The number of rows written.
    """
    times, _, modes = result.sample(dt)
    names = list(names) if names else list(result.states)
    values = signals(result, names, times, aliases)
    label = result.automaton.mode_label
    with replace_atomically(path, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t", *names, "mode"])
        for i, time in enumerate(times):
            row = [repr(float(values[n][i])) for n in names]
            writer.writerow([repr(float(time)), *row, mode_text(label(modes[i]))])
    return len(times)

"""Writing results: the ``--json`` document and sampled CSV files."""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping

from ..result import Result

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
    """
    summary = result.summary()
    return {
        "model": model_name,
        "parameters": {k: float(v) for k, v in result.parameters.items()},
        **summary,
        "metrics": dict(metrics or {}),
    }


def mode_text(label: Mapping[str, str]) -> str:
    """A mode label as text: ``stick``, or ``bit=stick;pid=linear`` for several components."""
    if len(label) == 1:
        return next(iter(label.values()))
    return ";".join(f"{c}={m}" for c, m in label.items())


def write_csv(path: str | os.PathLike, result: Result, dt: float) -> int:
    """Write the run sampled every ``dt``: columns ``t``, each state, ``mode``.

    The file is written to a temporary name and renamed into place, so that a reader never sees
    half a file.

    Returns
    -------
    int
        The number of rows written.
    """
    times, states, modes = result.sample(dt)
    target = os.fspath(path)
    partial = target + ".partial"
    with open(partial, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t", *result.states, "mode"])
        label = result.automaton.mode_label
        for i, time in enumerate(times):
            writer.writerow(
                [
                    repr(float(time)),
                    *(repr(float(v)) for v in states[:, i]),
                    mode_text(label(modes[i])),
                ]
            )
    os.replace(partial, target)
    return len(times)

"""Analysis of saved runs: the ``--json`` documents of ``hybridrill run``."""

from __future__ import annotations

import json
import os

from ..errors import ModelFileError
from .compare import first_divergence, metric_differences
from .phases import Phase, phases_from_segments, trace_statistics

__all__ = ["load_run_document", "analyze_document", "compare_documents"]


def load_run_document(path: str | os.PathLike) -> dict:
    """Read a ``hybridrill run --json`` document.

    Raises
    ------
    ModelFileError
        If the file cannot be read or is not such a document.
    """
    name = os.fspath(path)
    try:
        with open(name) as handle:
            document = json.load(handle)
    except OSError as exc:
        raise ModelFileError(f"cannot read the result: {exc.strerror}", (), name) from None
    except json.JSONDecodeError as exc:
        raise ModelFileError(f"not a JSON document: {exc}", (), name) from None
    if not isinstance(document, dict) or not isinstance(document.get("segments"), list):
        raise ModelFileError("not a result of `hybridrill run --json` (no segments)", (), name)
    for i, segment in enumerate(document["segments"]):
        if not (
            isinstance(segment, dict)
            and isinstance(segment.get("mode"), dict)
            and isinstance(segment.get("t_start"), (int, float))
            and isinstance(segment.get("t_end"), (int, float))
        ):
            raise ModelFileError("expected t_start, t_end and mode", (f"segments[{i}]",), name)
    return document


def _phases(document: dict, component: str) -> list[Phase]:
    triples = ((s["mode"], float(s["t_start"]), float(s["t_end"])) for s in document["segments"])
    return phases_from_segments(triples, component)


def _components(document: dict) -> list[str]:
    """The components that change mode in the run (all of them for a raw automaton)."""
    segments = document["segments"]
    names = list(segments[0]["mode"]) if segments else []
    moving = [c for c in names if len({s["mode"][c] for s in segments}) > 1]
    return moving or names


def analyze_document(document: dict, window: tuple[float, float] | None = None) -> dict:
    """Trace statistics of every component that changes mode, and the run's metrics."""
    return {
        "model": document.get("model"),
        "status": document.get("status"),
        "components": {
            c: trace_statistics(_phases(document, c), window) for c in _components(document)
        },
        "metrics": document.get("metrics", {}),
    }


def compare_documents(a: dict, b: dict, component: str = "bit") -> dict:
    """Two saved runs side by side: their metrics, ``b - a``, and where ``component``'s mode
    traces part (``first_divergence``; needs the component in both)."""
    divergence = None
    if component in _components(a) and component in _components(b):
        divergence = first_divergence(_phases(a, component), _phases(b, component))
    return {
        "a": a.get("metrics", {}),
        "b": b.get("metrics", {}),
        "difference": metric_differences(a.get("metrics", {}), b.get("metrics", {})),
        "first_divergence": divergence,
    }

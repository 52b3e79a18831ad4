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
    """Trace statistics of every component that changes mode, and the run's metrics.

    ``window`` is clipped to the run.
    """
    segments = document["segments"]
    if window is not None and segments:
        start, end = float(segments[0]["t_start"]), float(segments[-1]["t_end"])
        window = (max(window[0], start), min(window[1], end))
        if not window[1] > window[0]:
            raise ModelFileError(f"the window holds no part of the run [{start:g}, {end:g}]")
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
    traces part (``first_divergence``). Without ``component`` in both runs, the first component
    that changes mode in both is compared; ``component`` in the report says which (``None``:
    none)."""
    common = [c for c in _components(a) if c in _components(b)]
    compared: str | None = component
    if compared not in common:
        compared = common[0] if common else None
    divergence = None
    if compared is not None:
        divergence = first_divergence(_phases(a, compared), _phases(b, compared))
    return {
        "component": compared,
        "a": a.get("metrics", {}),
        "b": b.get("metrics", {}),
        "difference": metric_differences(a.get("metrics", {}), b.get("metrics", {})),
        "first_divergence": divergence,
    }

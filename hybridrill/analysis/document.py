"""Analysis of saved runs: the ``--json`` documents of ``hybridrill run``."""

from __future__ import annotations

import json
import math
import os

from ..errors import ModelFileError
from ..reading import MAX_DOCUMENT_BYTES, read_limited
from .compare import DIVERGENCE_RTOL, first_divergence, metric_differences
from .phases import Phase, phases_from_segments, trace_statistics

__all__ = ["load_run_document", "analyze_document", "compare_documents"]


def load_run_document(path: str | os.PathLike) -> dict:
    """Read a ``hybridrill run --json`` document.

    The document must be a JSON object with ``segments``, a non-empty array of objects each with
    ``t_start`` and ``t_end`` (finite numbers, ``t_start <= t_end``; ``true`` is not a number)
    and ``mode`` (an object of component names to mode names, the same components in every
    segment); ``model`` and ``status``, where present, are strings or ``null``, and ``metrics``
    an object.

    Raises
    ------
    ModelFileError
        If the file cannot be read, is not a regular file, is larger than
        :data:`~hybridrill.reading.MAX_DOCUMENT_BYTES` (256 MiB), is not UTF-8 JSON (or is
        nested too deeply to read), or is not such a document; the message names the file and
        the key at fault.
    """
    name = os.fspath(path)
    raw = read_limited(name, MAX_DOCUMENT_BYTES, "the result")
    try:
        document = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ModelFileError(
            f"not a JSON document: byte {exc.start} is not UTF-8 text", (), name
        ) from None
    except RecursionError:
        raise ModelFileError("not a JSON document: nested too deeply to read", (), name) from None
    except ValueError as exc:  # json.JSONDecodeError, or an integer of too many digits
        raise ModelFileError(f"not a JSON document: {exc}", (), name) from None
    _check_document(document, name)
    return document


def _kind(value: object) -> str:
    """What a JSON value is, for a message."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    kinds = {dict: "an object", list: "an array", str: "a string", int: "a number"}
    return kinds.get(type(value), "a number")


def _number(value: object) -> bool:
    """A finite JSON number (not ``true`` or ``false``)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_document(document: object, name: str) -> None:
    """Raise a :class:`ModelFileError` naming the key at fault unless ``document`` is a run
    document (:func:`load_run_document`)."""

    def fault(message: str, *key: str) -> ModelFileError:
        return ModelFileError(message, key, name)

    if not isinstance(document, dict) or "segments" not in document:
        raise fault("not a result of `hybridrill run --json` (no segments)")
    segments = document["segments"]
    if not isinstance(segments, list) or not segments:
        got = "an empty array" if segments == [] else _kind(segments)
        raise fault(f"expected an array of at least one segment, got {got}", "segments")
    for key in ("model", "status"):
        if document.get(key) is not None and not isinstance(document[key], str):
            raise fault(f"expected a string, got {_kind(document[key])}", key)
    if not isinstance(document.get("metrics", {}), dict):
        raise fault(f"expected an object, got {_kind(document['metrics'])}", "metrics")
    components: list[str] | None = None
    for i, segment in enumerate(segments):
        where = f"segments[{i}]"
        if not isinstance(segment, dict) or not {"t_start", "t_end", "mode"} <= set(segment):
            raise fault("expected t_start, t_end and mode", where)
        for key in ("t_start", "t_end"):
            if not _number(segment[key]):
                raise fault(f"expected a finite number, got {_kind(segment[key])}", where, key)
        if segment["t_end"] < segment["t_start"]:
            raise fault("expected t_end >= t_start", where, "t_end")
        mode = segment["mode"]
        if not isinstance(mode, dict) or not mode:
            raise fault(f"expected an object of component modes, got {_kind(mode)}", where, "mode")
        for component, value in mode.items():
            if not isinstance(value, str):
                raise fault(f"expected a mode name, got {_kind(value)}", where, "mode", component)
        if components is None:
            components = list(mode)
        elif sorted(mode) != sorted(components):
            raise fault(
                f"expected the components of segments[0] ({', '.join(components)}), got "
                f"{', '.join(mode)}",
                where,
                "mode",
            )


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


def compare_documents(
    a: dict, b: dict, component: str = "bit", rtol: float = DIVERGENCE_RTOL
) -> dict:
    """Two saved runs side by side: their metrics, ``b - a``, and where ``component``'s mode
    traces part (``first_divergence``). Without ``component`` in both runs, the first component
    that changes mode in both is compared; ``component`` in the report says which (``None``:
    none). Event times closer than ``rtol`` times the runs' span are the same
    (:func:`~hybridrill.analysis.first_divergence`); ``rtol`` in the report says which."""
    common = [c for c in _components(a) if c in _components(b)]
    compared: str | None = component
    if compared not in common:
        compared = common[0] if common else None
    divergence = None
    if compared is not None:
        divergence = first_divergence(_phases(a, compared), _phases(b, compared), rtol)
    return {
        "component": compared,
        "a": a.get("metrics", {}),
        "b": b.get("metrics", {}),
        "difference": metric_differences(a.get("metrics", {}), b.get("metrics", {})),
        "first_divergence": divergence,
        "rtol": rtol,
    }

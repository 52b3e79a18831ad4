"""Parameter sweeps: many runs of one model over a grid, on local processes or a Dask cluster.

Each grid point is one run from the model's initial state; its row (the parameters, the status,
the classification and every drillstring metric) is appended to a CSV file as soon as the point
finishes. Running the same sweep again resumes it: the points already in the file are skipped;
the sweep's settings and the SHA-256 of the model file (of a SpaceEx model: and of its
configuration, with the initial point chosen) are kept beside it (``OUT.sweep.json``) so that a
sweep with other settings, or of an edited model, does not mix its rows in. The file is
read as CSV (a quoted field may hold line breaks), and a sweep holds its lock (``OUT.lock``)
while it writes it, so that two sweeps never write one file.
A point whose run fails is recorded with its error and does not stop the sweep.

Executors:

* ``jobs=1``: in this process;
* ``jobs=N``: ``N`` local processes (:class:`concurrent.futures.ProcessPoolExecutor`), each of
  which loads and compiles the model once, sent batches of points (:func:`run_points`);
* ``scheduler=ADDRESS``: a :mod:`dask.distributed` cluster (the workers must be able to read the
  model file and import hybridrill).
"""

from __future__ import annotations

import contextlib
import csv
import ctypes
import hashlib
import io
import itertools
import json
import math
import os
import signal
import sys
import threading
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .analysis import classify, measure_points, model_metrics, stick_modes
from .analysis.field import STRING_METRICS
from .errors import Interrupted, ModelError, SimulationStopped, did_you_mean
from .interrupts import cancelled_when
from .io.files import naming, replace_atomically

if TYPE_CHECKING:
    from .model import Model

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: sweeps are not locked
    fcntl = None  # type: ignore[assignment]

__all__ = ["MAX_GRID_POINTS", "Grid", "parse_grid", "Sweep", "run_point", "run_points", "read_rows"]

MAX_GRID_POINTS = 1_000_000
"""The most points of a sweep (the product of its grids' sizes): a larger grid is refused
before its points are built."""

FIXED_COLUMNS = ("status", "classification", "message", "t_final", "n_events", "wall_s")
METRIC_COLUMNS = (
    "window_start",
    "window_end",
    "stick_slip",
    "stick_fraction",
    "n_stick_phases",
    "period",
    "period_cv",
    "bit_speed_max",
    "bit_speed_min",
    "bit_speed_mean",
    "severity",
    "speed_ratio",
    "torque_fluctuation_T_b",
    "torque_fluctuation_u",
    "return_map_converged",
)
STRING_METRIC_COLUMNS = ("window_start", "window_end", *STRING_METRICS)
"""The metric columns of a model with a ``[string]``
(:func:`hybridrill.analysis.string_metrics`)."""


@dataclass(frozen=True)
class Grid:
    """One axis of a sweep: a parameter and its values."""

    name: str
    values: tuple[float, ...]


def parse_grid(text: str) -> Grid:
    """Parse ``NAME=A:B:N`` (``N`` evenly spaced values from ``A`` to ``B``) or ``NAME=V``.

    Raises
    ------
    ModelError
        If the text is not of that form, ``N`` is not a positive integer, or ``N`` is above
        :data:`MAX_GRID_POINTS` (before the values are built).
    """
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ModelError(f"--grid {text!r}: expected NAME=A:B:N")
    parts = spec.split(":")
    values: tuple[float, ...]
    try:
        if len(parts) == 1:
            values = (float(parts[0]),)
        elif len(parts) == 3:
            low, high, count = float(parts[0]), float(parts[1]), int(parts[2])
            if count < 1 or not (math.isfinite(low) and math.isfinite(high)):
                raise ValueError
            if count > MAX_GRID_POINTS:  # before the values are built
                raise OverflowError
            values = tuple(float(v) for v in np.linspace(low, high, count))
        else:
            raise ValueError
    except OverflowError:
        raise ModelError(_too_many(repr(text), int(parts[2]))) from None
    except ValueError:
        raise ModelError(
            f"--grid {text!r}: expected NAME=A:B:N (N evenly spaced values from finite A to "
            "finite B, N >= 1) or NAME=V"
        ) from None
    if not all(math.isfinite(v) for v in values):
        raise ModelError(f"--grid {text!r}: the values must be finite")
    return Grid(name, values)


def _too_many(what: str, count: int) -> str:
    return (
        f"--grid {what}: {count:,} points, more than {MAX_GRID_POINTS:,} "
        "(hybridrill.sweep.MAX_GRID_POINTS); sweep fewer values"
    )


def point_key(values: Iterable[float | str]) -> tuple[str, ...]:
    """How a point is recognised in a results file (its parameter values, exactly: numbers, or
    their text as the file has it)."""
    return tuple(repr(float(v)) for v in values)


# -- one point ---------------------------------------------------------------------------------
_MODELS: dict[str, Any] = {}


def _model(
    path: str,
    parameters: Mapping[str, float] | None = None,
    cfg: str | None = None,
    point: str = "centre",
):
    """The model of ``path`` (a SpaceEx model: with its configuration ``cfg`` and the initial
    point ``point``, as :func:`~hybridrill.io.modelfile.load_model` takes them), loaded (and,
    through its runs, compiled) once per process; built anew for new values of its structural
    parameters among ``parameters``."""
    from .io.modelfile import load_model

    base = path if cfg is None and point == "centre" else f"{path}?cfg={cfg}&point={point}"
    if base not in _MODELS:
        _MODELS[base] = load_model(path, cfg=cfg, point=point)
    model = _MODELS[base]
    shape = {
        k: float(v)
        for k, v in (parameters or {}).items()
        if k in model.structural and v != model.parameters[k]
    }
    if not shape:
        return model
    key = f"{base}?{sorted(shape.items())}"
    if key not in _MODELS:
        _MODELS[key] = load_model(path, parameters=shape, cfg=cfg, point=point)
    return _MODELS[key]


def run_point(
    path: str,
    parameters: Mapping[str, float],
    t_end: float | None = None,
    window: tuple[float, float] | None = None,
    settings: Mapping[str, object] | None = None,
    cfg: str | None = None,
    point: str = "centre",
) -> dict:
    """Run one point of a sweep and return its row (never raises for a failed run).

    Parameters
    ----------
    path : str
        The model file.
    parameters : mapping
        The point's parameter values (and any fixed ``--set`` values).
    t_end, window, settings : optional
        End time, metrics window and simulation settings.
    cfg, point : optional
        A SpaceEx model's configuration file and initial point (``--cfg``, ``--initial``).

    A run that stops early (a SpaceEx run blocked at an invariant's boundary, a Zeno run, ...)
    is recorded with its status (``blocked``, ``zeno``, ...), its message and the metrics of
    what it computed.
    """
    start = time.perf_counter()
    try:
        model = _model(path, parameters, cfg, point)
        try:
            result = model.simulate(
                parameters=dict(parameters), t_end=t_end, notes=False, **(settings or {})
            )
        except Interrupted:
            raise
        except SimulationStopped as stop:
            result = stop.result
        row = _row(model, result, window)
    except Interrupted:  # Ctrl-C: the sweep stops, the point is not recorded
        raise
    except Exception as exc:  # noqa: BLE001 - a failed point is recorded, the sweep goes on
        row = _failed(exc)
    row["wall_s"] = time.perf_counter() - start
    return row


def run_points(
    path: str,
    points: Sequence[Mapping[str, float]],
    t_end: float | None = None,
    window: tuple[float, float] | None = None,
    settings: Mapping[str, object] | None = None,
    cfg: str | None = None,
    point: str = "centre",
) -> list[dict]:
    """Run a batch of points in this process and return their rows: the unit of work a sweep
    sends to a worker, so that the model is loaded and compiled (with ``backend="compiled"``:
    its numba kernels loaded) once per process and the cost of sending work is paid once per
    batch.

    On the compiled backend, for a model with stuck modes, the batch is run and measured in
    compiled calls (:func:`hybridrill.analysis.measure_points`): only the metrics come back,
    and ``wall_s`` is a point's share of the batch; a point whose run stops early is run again
    on its own (:func:`run_point`) for its diagnosis. Otherwise, or if a point of the batch is
    invalid, each point is :func:`run_point`. ``cfg`` and ``point`` are a SpaceEx model's
    configuration and initial point, as for :func:`run_point`.
    """
    settings = dict(settings or {})
    try:
        model = _model(path, None, cfg, point)
        batch = _batched(model, points, settings)
    except Exception:  # noqa: BLE001 - recorded per point below
        batch = False
    if batch:
        try:
            metrics, runs = measure_points(model, [dict(p) for p in points], t_end, window,
                                           **settings)  # fmt: skip
        except (Interrupted, KeyboardInterrupt):
            raise
        except Exception:  # noqa: BLE001 - a bad point: each on its own, so only it fails
            batch = False
    if not batch:
        return [run_point(path, p, t_end, window, settings, cfg, point) for p in points]
    share = runs.seconds / max(len(points), 1)
    rows = []
    for k, (values, measured) in enumerate(zip(points, metrics)):
        if measured is None:  # stopped early: its diagnosis and partial metrics, on its own
            rows.append(run_point(path, values, t_end, window, settings, cfg, point))
            continue
        row: dict[str, object] = {"message": ""}
        row.update(_flatten(measured))
        row.update(
            status="completed",
            classification=measured["classification"],
            t_final=float(runs.t_final[k]),
            n_events=int(runs.n_events[k]),
            wall_s=share,
        )
        rows.append(row)
    return rows


def _batched(model, points: Sequence[Mapping[str, float]], settings: Mapping[str, object]) -> bool:
    """Whether the points can run as a compiled batch (:func:`run_points`)."""
    options = model.options(**settings)
    return (
        len(points) >= 1
        and options.backend == "compiled"
        and options.solver == "events"
        and not math.isfinite(options.max_wall_s)
        and stick_modes(model) is not None
        and not any(k in model.structural for p in points for k in p)
    )


def warm(
    path: str,
    settings: Mapping[str, object] | None = None,
    cfg: str | None = None,
    point: str = "centre",
) -> None:
    """Load the model of ``path`` (``cfg``, ``point``: as for :func:`run_point`) and
    everything its compiled batches run (the engine, its kernels and evaluator) into this
    process: a sweep's processes then start warm (the pool's are forked after it; each Dask
    worker runs it before its first batch). It never raises: what cannot be loaded now fails,
    and is recorded, in the points."""
    try:
        model = _model(path, None, cfg, point)
        if _batched(model, [{}], dict(settings or {})):
            span = max(1e-3, 1e-6 * abs(model.t_start))
            measure_points(model, [{}], model.t_start + span, None, **dict(settings or {}))
    except Exception:  # noqa: BLE001 - a point's own run says what is wrong
        pass


def _row(model, result, window) -> dict:
    """The row of a finished (or stopped) run."""
    metrics = model_metrics(model, result, window)
    row: dict[str, object] = {"message": result.message}
    row.update(_flatten(metrics))
    row.update(
        status=result.status,
        classification=metrics.get("classification") or classify(result, metrics),
        t_final=result.t_final,
        n_events=result.counters.n_events,
    )
    return row


def _failed(exc: Exception) -> dict:
    return {
        "status": "error",
        "classification": "unfinished",
        "message": f"{type(exc).__name__}: {exc}",
    }


def _flatten(metrics: Mapping) -> dict:
    flat = {k: v for k, v in metrics.items() if k not in ("window", "return_map", "classification")}
    if "window" in metrics:
        flat["window_start"], flat["window_end"] = metrics["window"]
    if metrics.get("return_map"):
        flat["return_map_converged"] = metrics["return_map"]["converged"]
    return flat


# -- the results file --------------------------------------------------------------------------
@dataclass(frozen=True)
class _Records:
    """A results file read as CSV: its header, its complete rows with the line each starts on,
    where its complete records end (``end``, in bytes) and whether a record cut short follows
    (``cut``)."""

    header: list[str]
    rows: list[tuple[int, dict[str, str]]]
    end: int
    cut: bool


def _records(path: str) -> _Records:
    """Read a results file as CSV (a quoted field may hold line breaks; blank lines are skipped).

    Raises
    ------
    ModelError
        If the file is not UTF-8 text, a record is not valid CSV, a row has another number of
        fields than the header or repeats the header: anything but a last record cut short.
    """
    with naming(path), open(path, encoding="utf-8", newline="") as handle:
        try:
            text = handle.read()
        except UnicodeDecodeError as exc:
            raise ModelError(
                f"not a results file: byte {exc.start} is not UTF-8 text", (), path
            ) from None
    lines = io.StringIO(text, newline="")
    consumed = 0

    def counted() -> Iterator[str]:
        nonlocal consumed
        for line in lines:
            consumed += len(line)
            yield line

    reader = csv.reader(counted(), strict=True)
    header: list[str] = []
    rows: list[tuple[int, dict[str, str]]] = []
    end, start = 0, 1

    def records(cut: bool) -> _Records:
        return _Records(header, rows, len(text[:end].encode("utf-8")), cut)

    while True:
        try:
            fields = next(reader)
        except StopIteration:
            return records(cut=False)
        except csv.Error as exc:
            ended = text.endswith(("\n", "\r"))
            if consumed == len(text) and (not ended or "unexpected end of data" in str(exc)):
                return records(cut=True)  # the last record, cut short (in a quoted field)
            raise ModelError(f"line {start}: not valid CSV ({exc})", (), path) from None
        if text[consumed - 1 : consumed] not in ("\n", "\r"):  # the last, with no line end
            return records(cut=True)
        if fields and not header:
            header = fields
        elif fields == header:
            raise ModelError(
                f"line {start} repeats the header (two results files joined?); expected a "
                "row of results: remove that line",
                (),
                path,
            )
        elif fields and len(fields) != len(header):
            raise ModelError(
                f"line {start}: expected a row of {len(header)} fields (the header's), got "
                f"{len(fields)}: remove or repair that row",
                (),
                path,
            )
        elif fields:
            rows.append((start, dict(zip(header, fields))))
        end, start = consumed, reader.line_num + 1


@contextlib.contextmanager
def _lock(out: str) -> Iterator[None]:
    """Hold the lock of the results file ``out`` (``fcntl.flock`` of ``OUT.lock``, taken
    without waiting; the lock file stays).

    Raises
    ------
    ModelError
        If another process holds it: another sweep is writing ``out``.
    """
    if fcntl is None:  # pragma: no cover - not POSIX
        yield
        return
    path = f"{out}.lock"
    with naming(path), open(path, "a") as handle:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ModelError(
                f"another sweep is writing {out} (it holds {path}); wait for it to finish or "
                "give another --out"
            ) from None
        yield


def _read(path: str, repair: bool) -> _Records:
    """:func:`_records`, and with ``repair`` the record cut short moved off the file (appended
    to ``OUT.cut``, so that no byte is lost, then cut off): only while this process holds the
    file's lock (:func:`_lock`)."""
    records = _records(path)
    if repair and records.cut:
        with naming(path), open(path, "r+b") as handle:
            handle.seek(records.end)
            tail = handle.read()
            with naming(f"{path}.cut"), open(f"{path}.cut", "ab") as kept:
                kept.write(tail + b"\n")
                kept.flush()
                os.fsync(kept.fileno())
            handle.truncate(records.end)
    return records


def read_rows(
    path: str | os.PathLike, repair: bool = True
) -> tuple[list[str], list[dict[str, str]]]:
    """The header and complete rows of a results file, read as CSV.

    A field may hold line breaks (it is quoted), blank lines are skipped. A last record cut
    short (a sweep killed while writing it: no line end after it, or a quoted field open at the
    end of the file) is left out, and with ``repair`` moved off the file (to ``OUT.cut``),
    unless a sweep is writing the file (it holds ``OUT.lock``); nothing else is ever removed.

    Raises
    ------
    ModelError
        If the file is not a results file: not UTF-8 text, not valid CSV, a row with another
        number of fields than the header, or a second header line. The message names the file
        and the line.
    """
    name = os.fspath(path)
    records = _records(name)
    if repair and records.cut:
        with contextlib.suppress(ModelError), _lock(name):
            records = _read(name, repair=True)
    return records.header, [row for _, row in records.rows]


def _sha256(path: str) -> str:
    """The SHA-256 of the bytes of the file ``path``, in hex."""
    digest = hashlib.sha256()
    with naming(path), open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


_JSON_KINDS = {list: "array", str: "string", int: "number", float: "number", bool: "boolean"}


def _load_description(path: str, out: str) -> dict:
    """The sweep description kept in ``path`` beside the results ``out``.

    Raises
    ------
    ModelError
        If it is not UTF-8 text holding a JSON object.
    """
    remedy = (
        f"expected the JSON object hybridrill writes beside {out}; remove both files or give "
        "another --out"
    )
    try:
        with naming(path), open(path, encoding="utf-8") as handle:
            description = json.load(handle)
    except UnicodeDecodeError as exc:
        raise ModelError(f"not text (byte {exc.start} is not UTF-8); {remedy}", (), path) from None
    except json.JSONDecodeError as exc:
        raise ModelError(f"not valid JSON ({exc}); {remedy}", (), path) from None
    except RecursionError:
        raise ModelError(f"nested too deeply to read; {remedy}", (), path) from None
    if not isinstance(description, dict):
        kind = _JSON_KINDS.get(type(description), "value")
        raise ModelError(f"holds a JSON {kind}, not an object; {remedy}", (), path)
    return description


@dataclass
class Sweep:
    """A sweep of one model over a grid.

    Parameters
    ----------
    model_path : str
        The model file.
    grids : sequence of Grid
        The axes; the points are their Cartesian product (the first axis varies slowest).
    out : str
        The results CSV (appended to; an existing file of the same sweep is resumed).
    fixed : mapping, optional
        Parameters set for every point (``--set``).
    t_end, window, settings : optional
        As for :func:`run_point`.
    batch_size : int
        Most points per unit of work sent to a process or a Dask worker (:func:`run_points`).
    point_timeout : float, optional
        The wall-clock budget of each point's run in seconds (the setting ``max_wall_s``;
        default: none). A point beyond it is recorded with status ``timeout`` and the sweep
        goes on; it is not part of :attr:`description`, and a resumed sweep keeps the
        ``timeout`` rows (remove them to run those points again).
    cfg : str, optional
        The configuration (``.cfg``) of a SpaceEx model (``--cfg``); its SHA-256 is part of
        :attr:`description`.
    point : str
        The point of a SpaceEx model's initial set (``--initial``: ``centre``, ``corner:K``,
        ``random:SEED``).
    """

    model_path: str
    grids: Sequence[Grid]
    out: str
    fixed: Mapping[str, float] = field(default_factory=dict)
    t_end: float | None = None
    window: tuple[float, float] | None = None
    settings: Mapping[str, object] = field(default_factory=dict)
    batch_size: int = 50
    point_timeout: float | None = None
    cfg: str | None = None
    point: str = "centre"

    model_sha256: str = field(init=False, repr=False, default="")
    """The SHA-256 of the model file's bytes when the sweep was made: a results file is bound
    to it (:attr:`description`)."""
    cfg_sha256: str | None = field(init=False, repr=False, default=None)
    """The SHA-256 of the configuration file's bytes (``None`` without one)."""

    def __post_init__(self) -> None:
        model = self.model()
        self.model_sha256 = _sha256(self.model_path)
        self.cfg_sha256 = None if self.cfg is None else _sha256(self.cfg)
        timeout = self.point_timeout
        if timeout is not None and not (0 < timeout < math.inf):
            raise ModelError(f"--point-timeout {timeout!r}: expected a positive number of seconds")
        names = [g.name for g in self.grids]
        count = math.prod(len(g.values) for g in self.grids)
        if count > MAX_GRID_POINTS:
            sizes = " x ".join(f"{g.name} {len(g.values)}" for g in self.grids)
            raise ModelError(_too_many(sizes, count))
        if len(set(names)) != len(names):
            raise ModelError(f"a parameter appears in two --grid options: {names}")
        for name in (*names, *self.fixed):
            if name not in model.parameters:
                known = ", ".join(model.parameters) or "none"
                hint = did_you_mean(name, model.parameters)
                raise ModelError(
                    f"unknown parameter {name!r} in the sweep{hint}; known: {known}",
                    (),
                    self.model_path,
                )

    def model(self) -> Model:
        """The swept model, as each point's run loads it (:func:`run_point`)."""
        return _model(self.model_path, None, self.cfg, self.point)

    @property
    def columns(self) -> list[str]:
        """The CSV columns: the grid parameters, then the results."""
        metrics = STRING_METRIC_COLUMNS if self.model().string else METRIC_COLUMNS
        return [*(g.name for g in self.grids), *FIXED_COLUMNS, *metrics]

    def points(self) -> list[tuple[float, ...]]:
        """Every point of the grid."""
        return list(itertools.product(*(g.values for g in self.grids)))

    @property
    def description(self) -> dict:
        """What makes two sweeps the same: kept beside the results (``OUT.sweep.json``),
        with the SHA-256 of the model file's bytes (``model_sha256``); of a SpaceEx model also
        its configuration (``cfg``, ``cfg_sha256``) and initial point (``initial``)."""
        description = {
            "model": os.path.abspath(self.model_path),
            "model_sha256": self.model_sha256,
            "grids": {g.name: list(g.values) for g in self.grids},
            "fixed": dict(self.fixed),
            "t_end": self.t_end,
            "window": list(self.window) if self.window else None,
            "settings": {k: repr(v) for k, v in self.settings.items()},
        }
        if self.cfg is not None or self.point != "centre":  # (a TOML sweep's stays as it was)
            description.update(
                cfg=None if self.cfg is None else os.path.abspath(self.cfg),
                cfg_sha256=self.cfg_sha256,
                initial=self.point,
            )
        return description

    @property
    def description_path(self) -> str:
        """Where :attr:`description` is kept: ``OUT.sweep.json``."""
        return f"{self.out}.sweep.json"

    def _check_description(self) -> None:
        path, now = self.description_path, self.description
        if os.path.exists(path):
            before = _load_description(path, self.out)
            self._check_configuration(before, path)
            if (
                before.get("model") == now["model"]
                and before.get("model_sha256") != now["model_sha256"]
            ):
                was = (
                    "has changed since"
                    if "model_sha256" in before
                    else "may have changed (the description has no model_sha256) since"
                )
                raise ModelError(
                    f"the model file {self.model_path} {was} the sweep in {self.out} began "
                    f"(its SHA-256 is not the one in {path}): the rows would mix two models; "
                    f"give another --out, or remove {self.out} and {path} to start again"
                )
            if before != now:
                changed = sorted(k for k in now if before.get(k) != now[k])
                raise ModelError(
                    f"{self.out} holds a sweep with other settings ({', '.join(changed)} "
                    f"differ, see {path}); give another --out or remove both files"
                )
        elif os.path.exists(self.out) and os.path.getsize(self.out) > 0:
            raise ModelError(
                f"{self.out} exists but was not written by this sweep ({path} "
                "is missing); give another --out"
            )

    def statuses(self) -> dict[str, int]:
        """How many rows of the results file have each status (``completed``, ``blocked``,
        ``zeno``, ``error``, ``timeout``, ...), in the order they first appear."""
        if not os.path.exists(self.out):
            return {}
        _, rows = read_rows(self.out, repair=False)
        return dict(Counter(row["status"] for row in rows))

    def _check_configuration(self, before: Mapping[str, Any], path: str) -> None:
        """Refuse to resume, from the description ``before`` kept in ``path``, a sweep of a
        SpaceEx model with another configuration file, an edited one or another initial
        point."""
        was, initial = before.get("cfg"), before.get("initial", "centre")
        now = self.description
        if was != now.get("cfg"):
            given = "no --cfg" if self.cfg is None else f"--cfg {self.cfg}"
            reason = f"began with --cfg {was}" if was else "began without --cfg"
            problem = f"{reason} ({path}); this sweep has {given}"
        elif before.get("cfg_sha256") != now.get("cfg_sha256"):
            problem = (
                f"began with the configuration {self.cfg}, which has changed since (its SHA-256 "
                f"is not the one in {path})"
            )
        elif initial != now.get("initial", "centre"):
            problem = (
                f"began with --initial {initial} ({path}); this sweep has --initial {self.point}"
            )
        else:
            return
        raise ModelError(
            f"the sweep in {self.out} {problem}: the rows would mix two models; give the same "
            f"--cfg and --initial, another --out, or remove {self.out} and {path} to start again"
        )

    def pending(self) -> list[tuple[float, ...]]:
        """The points not yet in the results file (which is read, never changed).

        Raises
        ------
        ModelError
            If the results file or its description belongs to another sweep or another model
            file's content, or is not a results file (:func:`read_rows`).
        """
        return self._pending(repair=False)[0]

    def _pending(self, repair: bool) -> tuple[list[tuple[float, ...]], bool]:
        """The pending points, and whether the results file has its header."""
        self._check_description()
        done: set[tuple[str, ...]] = set()
        header: list[str] = []
        if os.path.exists(self.out):
            records = _read(self.out, repair)
            header = records.header
            if header and header != self.columns:
                raise ModelError(
                    f"{self.out} holds another sweep (its columns: {', '.join(header[:6])}, ...); "
                    "give another --out or remove it"
                )
            for line, row in records.rows:
                try:
                    done.add(point_key(row[g.name] for g in self.grids))
                except ValueError:
                    values = ", ".join(f"{g.name} = {row[g.name]!r}" for g in self.grids)
                    raise ModelError(
                        f"line {line}: expected numbers in the grid columns, got {values}",
                        (),
                        self.out,
                    ) from None
        return [p for p in self.points() if point_key(p) not in done], bool(header)

    def run(
        self,
        jobs: int = 1,
        scheduler: str | None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> tuple[int, int]:
        """Run the pending points; return ``(points run now, points in all)``.

        While it runs, the sweep holds the lock of its results file (``OUT.lock``); the rows are
        appended, and the only bytes ever removed are those of a last row cut short (kept in
        ``OUT.cut``).

        Parameters
        ----------
        jobs : int
            Local processes (1: in this process).
        scheduler : str, optional
            The address of a :mod:`dask.distributed` scheduler; overrides ``jobs``.
        progress : callable, optional
            Called with ``(done, total)`` after each point (the sweep command draws a tqdm bar).

        Raises
        ------
        ModelError
            If another sweep is writing the same results file, the scheduler cannot be reached
            (before anything is written), or as :meth:`pending`.
        """
        with _lock(self.out), contextlib.ExitStack() as stack:
            client = None if scheduler is None else stack.enter_context(_client(scheduler))
            todo, begun = self._pending(repair=True)
            total = len(self.points())
            done = total - len(todo)
            if not begun:
                with replace_atomically(self.description_path) as handle:
                    json.dump(self.description, handle, indent=1)
            with naming(self.out):
                handle = open(self.out, "a", encoding="utf-8", newline="")
            with handle:
                writer = csv.DictWriter(handle, self.columns, extrasaction="ignore")
                if not begun:
                    with naming(self.out):
                        writer.writeheader()
                        handle.flush()
                synced = time.monotonic()
                for point, row in self._results(todo, jobs, client):
                    row.update(zip((g.name for g in self.grids), point))
                    with naming(self.out):
                        writer.writerow({k: _cell(v) for k, v in row.items()})
                        handle.flush()  # a killed sweep keeps every row written
                        if time.monotonic() - synced > 1.0:  # on disk at least every second
                            os.fsync(handle.fileno())
                            synced = time.monotonic()
                    done += 1
                    if progress is not None:
                        progress(done, total)
                with naming(self.out):
                    os.fsync(handle.fileno())
        return len(todo), total

    def _batch(self, points: Sequence[tuple[float, ...]]) -> tuple:
        """The arguments of :func:`run_points` for a batch of points."""
        names = [g.name for g in self.grids]
        parameters = [{**self.fixed, **dict(zip(names, point))} for point in points]
        settings = dict(self.settings)
        if self.point_timeout is not None:
            settings["max_wall_s"] = self.point_timeout
        return (
            self.model_path,
            parameters,
            self.t_end,
            self.window,
            settings,
            self.cfg,
            self.point,
        )

    def batches(self, todo: Sequence[tuple[float, ...]], workers: int) -> list[list]:
        """``todo`` cut into batches: about eight per worker, at most ``batch_size`` points
        each (a killed sweep loses at most the batches that were running)."""
        size = max(1, min(self.batch_size, math.ceil(len(todo) / (8 * workers))))
        return [list(todo[i : i + size]) for i in range(0, len(todo), size)]

    def _results(self, todo, jobs: int, client):
        if client is not None:
            yield from self._dask(todo, client)
        elif jobs <= 1:
            for chunk in self.batches(todo, 1):
                yield from zip(chunk, run_points(*self._batch(chunk)))
        else:
            warm(self.model_path, self.settings, self.cfg, self.point)  # forked warm
            pool = ProcessPoolExecutor(
                max_workers=jobs, initializer=_worker_started, initargs=(os.getpid(),)
            )
            try:
                futures = {
                    pool.submit(run_points, *self._batch(b)): b for b in self.batches(todo, jobs)
                }
                for future in as_completed(futures):
                    yield from zip(futures[future], future.result())
            except BaseException:  # Ctrl-C, an error, the consumer gone: the workers end now
                _terminate(pool)
                raise
            pool.shutdown()

    def _dask(self, todo, client):
        from distributed import as_completed as dask_completed

        workers = max(1, sum(client.nthreads().values()))
        client.run(warm, self.model_path, dict(self.settings), self.cfg, self.point)  # all
        futures = {
            client.submit(_dask_points, *self._batch(b), pure=False): b
            for b in self.batches(todo, workers)
        }
        try:
            for future in dask_completed(futures):
                yield from zip(futures[future], future.result())
        except BaseException:  # Ctrl-C, an error, the consumer gone: the cluster drops the rest
            client.cancel(list(futures), force=True)
            raise


def _dask_points(*batch) -> list[dict]:
    """:func:`run_points` as a task on a Dask worker: its runs stop at their next safe point
    once the sweep has cancelled the task (interrupted, or stopped by an error)."""
    from distributed import get_worker
    from distributed.worker import thread_state

    worker, key = get_worker(), thread_state.key

    def cancelled() -> bool:
        task = worker.state.tasks.get(key)
        return task is None or task.state not in ("executing", "long-running")

    with cancelled_when(cancelled):
        return run_points(*batch)


PARENT_CHECK_S = 1.0
"""How often (s) a sweep's worker process looks whether its parent is still alive, where the
system cannot end it with its parent (not Linux)."""


PR_SET_PDEATHSIG = 1
"""``prctl``'s option of the signal a process gets when its parent dies (linux/prctl.h)."""


def _worker_started(parent: int) -> None:
    """The initializer of a sweep's worker processes: Ctrl-C is the parent's to handle (it ends
    the workers), and a worker ends with its parent, even one killed with ``SIGKILL``: on Linux
    by ``prctl(PR_SET_PDEATHSIG, SIGTERM)``, elsewhere by a daemon thread that looks every
    :data:`PARENT_CHECK_S` seconds whether :func:`os.getppid` is still ``parent``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not a fork's copy of the parent's handler
    if _die_with_parent():
        if os.getppid() != parent:  # the parent died before the request took effect
            os._exit(1)
        return

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_S)
        os._exit(1)

    threading.Thread(target=watch, name="hybridrill-parent-watch", daemon=True).start()


def _die_with_parent() -> bool:
    """Ask Linux to send this process ``SIGTERM`` when its parent dies; whether it could."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _terminate(pool: ProcessPoolExecutor) -> None:
    """End the pool's worker processes now (``SIGTERM``, then ``SIGKILL`` after a second),
    without waiting for the points they are running."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public API
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(1.0)
        if process.is_alive():
            process.kill()
            process.join(1.0)


def _client(scheduler: str):
    """A :class:`distributed.Client` of the scheduler at ``scheduler``.

    Raises
    ------
    ModelError
        If dask.distributed is not installed, or the address is not one or cannot be reached
        (within dask's connect timeout, ``distributed.comm.timeouts.connect``).
    """
    try:
        from distributed import Client
    except ImportError:
        raise ModelError(
            "--scheduler needs dask.distributed: pip install 'hybridrill[dask]'"
        ) from None
    try:
        return Client(scheduler)
    except (OSError, ValueError, TypeError) as exc:
        reason = str(exc) or type(exc).__name__
        raise ModelError(
            f"--scheduler {scheduler!r}: cannot connect to a dask scheduler there ({reason}); "
            "expected the address of a running scheduler, such as tcp://HOST:8786"
        ) from None


def _cell(value: object) -> object:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if value is None:
        return ""
    return value

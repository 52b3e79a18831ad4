"""The compiled backend: numba kernels for the event loop and the segments of a run.

A run on the compiled backend goes through :func:`hybridrill.compiled.loop.run`, the event
loop of :mod:`hybridrill.simulate` (entry, cascades, priorities, conditions, leaving an
invariant, the segment's events, simultaneity, resets, restarts, the event limits) in numba,
calling :func:`~hybridrill.compiled.integrator.segment` (``solve_ivp`` with terminal events,
step for step, with the hidden-crossing check) for each segment. :meth:`Kernel.run` runs it
from a checkpoint and returns a :class:`LoopRecord`, which ``_Run`` keeps as it keeps its own
segments and edges. Whatever the loop does not handle (a sliding motion, a tangent start, a
limit reached, a failure; :data:`hybridrill.compiled.loop.HANDBACK_REASONS`) it hands back at
the last checkpoint, and ``_Run`` handles one event in Python, with :meth:`Kernel.segment`
for its segment where the mode is in the table, then calls the loop again. Both paths follow
the same rules and are held to the same tests (``tests/test_compiled.py``).
:meth:`Kernel.run_many` runs the loops of many parameter points in one call
(:func:`hybridrill.simulate_many`, sweeps).

One :class:`Kernel` is built per compiled automaton, for the modes reachable from its initial
mode (at most :data:`MAX_MODES`). The generated module is written to a cache directory
(``$HYBRIDRILL_CACHE``, default ``~/.cache/hybridrill/kernels``) under the hash of its source,
so numba's on-disk cache makes the kernels of a model free to load in every later process.
Sliding variants of modes, and modes beyond the table, are integrated by scipy.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import pathlib
import sys
import tempfile
import time
import weakref
from collections import deque
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..compile import CompiledAutomaton, CompiledMode
from ..guards.events import SegmentEvent, event_name
from ..options import COMPILED_METHODS
from .dense import SegmentDense
from .source import CALLBACKS, kernel_source, reset_numbers

__all__ = ["METHODS", "MAX_MODES", "Kernel", "CompiledSegment", "LoopRecord", "kernel"]

METHODS = {name: code for code, name in enumerate(COMPILED_METHODS)}
"""The integration methods of the compiled backend and their codes in the kernels (0 RK45,
1 DOP853: the order of :data:`hybridrill.options.COMPILED_METHODS`)."""

MAX_MODES = 256
"""Most modes in one kernel; a run that reaches others integrates them with scipy."""

_MESSAGES = {  # scipy's
    0: "The solver successfully reached the end of the integration interval.",
    1: "A termination event occurred.",
    -1: "Required step size is less than spacing between numbers.",
}


_INTEGRATOR: dict = {}


def _integrator():
    """The compiled :func:`~hybridrill.compiled.integrator.segment`, and how long importing it
    and the event loop (:func:`~hybridrill.compiled.loop.run`) took the first time (numba
    compiles them then, or loads them from its cache), later 0."""
    if not _INTEGRATOR:
        start = time.perf_counter()
        from .integrator import segment
        from .loop import HANDBACK_REASONS, run, run_many

        _INTEGRATOR.update(segment=segment, run=run, run_many=run_many, reasons=HANDBACK_REASONS)
        return segment, time.perf_counter() - start
    return _INTEGRATOR["segment"], 0.0


def _cache_dir() -> pathlib.Path:
    base = os.environ.get("HYBRIDRILL_CACHE")
    path = pathlib.Path(base) if base else pathlib.Path.home() / ".cache" / "hybridrill"
    path = path / "kernels"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".probe"
        probe.write_text("")
        probe.unlink()
    except OSError:  # a read-only home: a private temporary directory (no cache across runs)
        path = pathlib.Path(tempfile.mkdtemp(prefix="hybridrill-kernels-"))
    return path


def _load(source: str):
    """Import the generated module (written once per distinct source)."""
    digest = hashlib.sha256(source.encode()).hexdigest()[:20]
    name = f"hybridrill_kernel_{digest}"
    path = _cache_dir() / f"{name}.py"
    if not path.exists() or path.read_text() != source:
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text(source)
        partial.replace(path)  # atomic: parallel workers never see half a file
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache finds the module by its name
    spec.loader.exec_module(module)
    return module


@dataclass
class CompiledSegment:
    """One segment integrated by the compiled kernel, with the attributes of scipy's
    ``OdeResult`` that :mod:`hybridrill.simulate` reads, ``hidden``: the earliest crossing
    that the end-point test missed, as ``(t, event index)``, found by the kernel as
    :meth:`hybridrill.simulate._Run.hidden` finds it for scipy's segments, ``ends``: the
    events' values at the last two points of the segment as it ends there, and ``located``:
    the event it stopped at, if any."""

    t: np.ndarray
    y: np.ndarray
    sol: SegmentDense
    status: int
    message: str
    nfev: int
    hidden: tuple[float, int] | None
    ends: tuple[np.ndarray, np.ndarray]
    located: list[int]


class Kernel:
    """The compiled kernels of one automaton, for a table of its modes.

    Parameters
    ----------
    compiled : CompiledAutomaton
    roots : iterable of hashable
        Modes to start the search for reachable modes from.

    Attributes
    ----------
    index : dict
        Mode key to kernel index.
    compile_seconds : float
        Time spent generating and compiling the model functions (or loading them from numba's
        cache), and, for the first kernel of a process, the integrator and the event loop;
        also added to the compiled automaton's ``compile_seconds``.
    loops : bool
        Whether runs go through the event loop (its guard bits fit one int64: at most 62
        edges leave a mode); otherwise ``_Run`` calls :meth:`segment` per segment.
    stats : dict
        Calls of the loop, and how many handed back for each reason: for tests and profiling.
    """

    def __init__(self, compiled: CompiledAutomaton, roots: Iterable[Hashable]):
        self._segment, integrator_seconds = _integrator()
        automaton = compiled.automaton
        self.modes = _reachable(compiled, roots)  # (their compile time is counted by compiled)
        start = time.perf_counter()
        self.index = {cm.key: k for k, cm in enumerate(self.modes)}
        source = kernel_source(self.modes, automaton.state_symbols, automaton.parameter_symbols)
        self.module = _load(source)  # numba compiles the model functions (or loads them)
        self.compile_seconds = time.perf_counter() - start + integrator_seconds
        compiled.compile_seconds += self.compile_seconds
        self.model = tuple(getattr(self.module, name).address for name in CALLBACKS)
        self.addresses = self.model[:3]
        self._tables()

    def _tables(self) -> None:
        """The tables of the event loop (see :func:`hybridrill.compiled.loop.run`)."""
        modes = self.modes
        n_guards = max([len(cm.guards) for cm in modes] + [1])
        n_surfaces = max([len(cm.surfaces) for cm in modes] + [1])
        self.mode_table = np.array(
            [(len(cm.guards), len(cm.surfaces), cm.invariant is not None) for cm in modes],
            dtype=np.int64,
        )
        self.guard_table = np.full((len(modes), n_guards, 4), -1, dtype=np.int64)
        self.dynamic = np.zeros((len(modes), n_surfaces), dtype=np.int64)
        resets = {edge: e for e, edge in enumerate(reset_numbers(modes))}
        for k, cm in enumerate(modes):
            for j, g in enumerate(cm.guards):
                target = self.index.get(g.target, -1)
                self.guard_table[k, j] = (target, g.direction, g.priority, resets.get((k, j), -1))
            self.dynamic[k, : len(cm.surfaces)] = cm.dynamic
        self.tables = (self.model, self.module.N_RAW, self.mode_table, self.guard_table)
        self.tables += (self.dynamic,)
        # the guards not to fire at entry are the bits of one int64
        self.loops = n_guards < 63
        self.stats = {"calls": 0, **{reason: 0 for reason in _INTEGRATOR["reasons"]}}

    def supports(self, cm: CompiledMode) -> bool:
        """Whether ``cm`` is in the table (sliding variants are not)."""
        return not cm.sliding and self.index.get(cm.key) is not None

    def segment(
        self,
        cm: CompiledMode,
        t0: float,
        x0: np.ndarray,
        t_bound: float,
        p: np.ndarray,
        sigma: Sequence[float],
        events: Sequence[SegmentEvent],
        rtol: float,
        atol: float,
        max_step: float,
        method: str,
    ) -> CompiledSegment:
        """Integrate a segment of ``cm`` (see :func:`hybridrill.compiled.integrator.segment`)."""
        out = self._call(cm, t0, x0, t_bound, p, sigma, events, rtol, atol, max_step, method)
        status, located, nfev, ts, ys, t_old, h, y_old, coef, hidden_t, hidden_k, ends = out
        return CompiledSegment(
            t=ts,
            y=ys.T,
            sol=SegmentDense(t_old, h, y_old, coef, method),
            status=int(status),
            message=_MESSAGES[int(status)],
            nfev=int(nfev),
            hidden=None if hidden_k < 0 else (float(hidden_t), int(hidden_k)),
            ends=ends,
            located=[located] if located >= 0 else [],
        )

    def _call(self, cm, t0, x0, t_bound, p, sigma, events, rtol, atol, max_step, method):
        return self._segment(
            *self.addresses,
            self.module.N_RAW,
            self.index[cm.key],
            float(t0),
            np.ascontiguousarray(x0, dtype=float),
            float(t_bound),
            p,
            np.array(sigma, dtype=float),
            float(rtol),
            float(atol),
            float(max_step),
            METHODS[method],
            np.array(
                [(e.raw, e.shift, e.direction, e.width, e.shown, e.delta) for e in events],
                dtype=float,
            ).reshape(len(events), 6),
        )

    def run(self, mode: Hashable, t: float, x, skip, forced, t_end, p, options, n_events, recent):
        """Run the event loop (:func:`hybridrill.compiled.loop.run`) from the checkpoint
        ``(mode, t, x, skip, forced)`` (as for :meth:`hybridrill.simulate._Run.enter`) to the
        end or a hand-back.

        ``p``: the parameters (an array); ``options``: the run's
        :class:`~hybridrill.options.SimulationOptions`; ``n_events``: the events so far;
        ``recent``: the times of the last events in the rate window.

        Returns
        -------
        LoopRecord
        """
        forced_branches = np.full(self.dynamic.shape[1], np.nan)
        for i, side in (forced or {}).items():
            forced_branches[i] = side
        settings, limits = _settings(options, t_end)
        x = np.ascontiguousarray(x, dtype=float)
        checkpoint = (float(t), x, self.index[mode], sum(1 << j for j in skip), forced_branches)
        recent = np.array(recent, dtype=float)
        out = _INTEGRATOR["run"](
            self.tables, p, *checkpoint, settings, limits, int(n_events), recent
        )
        return self._record(out, options.method)

    def run_many(self, mode: Hashable, t: float, X, P, t_end, options) -> list[LoopRecord]:
        """The event loops of many parameter points in one compiled call
        (:func:`hybridrill.compiled.loop.run_many`): point ``i`` starts in ``mode`` at
        ``(t, X[i])`` with parameters ``P[i]``; one :class:`LoopRecord` per point."""
        settings, limits = _settings(options, t_end)
        P, X = np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(X, dtype=float)
        records = _INTEGRATOR["run_many"](
            self.tables, P, float(t), X, self.index[mode], settings, limits
        )
        return [self._record(out, options.method) for out in records]

    def _record(self, out, method: str) -> LoopRecord:
        record = LoopRecord(self.modes, out, method)
        self.stats["calls"] += 1
        if record.reason is not None:
            self.stats[record.reason] += 1
        return record


def _settings(options, t_end: float) -> tuple[tuple, tuple]:
    """The run's settings and event limits as the event loop takes them."""
    settings = (
        float(t_end),
        float(options.rtol),
        float(options.atol),
        float(options.max_step),
        METHODS[options.method],
        float(options.guard_tol),
        int(options.max_cascade),
        bool(options.check_invariants),
    )
    limits = (int(options.max_events), float(options.max_event_rate), int(options.rate_window))
    return settings, limits


class LoopRecord:
    """What one call of the compiled event loop did, in the terms of
    :mod:`hybridrill.simulate`.

    Attributes
    ----------
    finished, paused : bool
        Whether the run reached its end, or the loop paused after
        :data:`hybridrill.compiled.loop.CHUNK` steps; else it handed back at the checkpoint
        ``(mode, t, x, skip, forced)``, for ``reason`` (one of
        :data:`hybridrill.compiled.loop.HANDBACK_REASONS`).
    mode, t, x, skip, forced
        Where the run ended, or the checkpoint.
    pieces : list of tuple
        ``(mode, t, y, dense, nfev)`` per segment integrated, in time order.
    edges : list of tuple
        ``(t, guard, x_before, x_after)`` per edge taken (``guard`` a
        :class:`~hybridrill.compile.CompiledGuard`).
    n_transitions, n_crossings : int
        Edges taken and surface crossings.
    """

    def __init__(self, modes: Sequence[CompiledMode], out, method: str):
        code, m, t, x, skip, forced, n_transitions, n_crossings = out[:8]
        pt_t, pt_y, iv_t, iv_h, iv_y, iv_c, pieces, tr_t, tr_i, tr_xb, tr_xa = out[8:19]
        self._log, self._modes = out[19:], modes
        self.finished, self.paused = code == -1, code == -2
        self.reason = None if code < 0 else _INTEGRATOR["reasons"][code]
        self.mode, self.t, self.x = modes[m].key, float(t), x
        self.skip = frozenset(j for j in range(63) if skip >> j & 1)
        self.forced = {i: float(v) for i, v in enumerate(forced) if not np.isnan(v)} or None
        self.n_transitions, self.n_crossings = int(n_transitions), int(n_crossings)
        self.pieces = [
            (
                modes[k].key,
                pt_t[a:b],
                pt_y[a:b].T,
                SegmentDense(iv_t[c:d], iv_h[c:d], iv_y[c:d], iv_c[c:d], method),
                nfev,
            )
            for k, a, b, c, d, nfev in pieces.tolist()
        ]
        self.edges = [
            (when, modes[k].guards[j], before, after)
            for when, (k, j, _), before, after in zip(tr_t.tolist(), tr_i.tolist(), tr_xb, tr_xa)
        ]

    def __iter__(self):
        return iter((self.mode, self.t, self.x, self.skip, self.forced))

    def window_events(self, last: int) -> list[tuple[float, object]]:
        """The last ``last`` events counted in the rate window, as ``(t, what)``; ``what``
        names the event when called (for :class:`~hybridrill.guards.zeno.EventLimits`)."""
        times, table, _ = self._log
        rows = np.flatnonzero(table[:, 4])[-last:].tolist() if last > 0 else []
        return [(float(times[i]), partial(self._name, *table[i, :4].tolist())) for i in rows]

    def _name(self, kind: int, m: int, a: int, b: int) -> str:
        cm = self._modes[m]
        if kind == 0:
            return cm.guards[a].edge.label
        crossings = self._log[2][a:b].tolist()
        return ", ".join(event_name(cm, code // 2, bool(code % 2)) for code in crossings)


def _reachable(compiled: CompiledAutomaton, roots: Iterable[Hashable]) -> list[CompiledMode]:
    """The modes reachable along edges from ``roots``, breadth first, at most MAX_MODES."""
    order: list[CompiledMode] = []
    seen: set[Hashable] = set()
    queue = deque(roots)
    while queue and len(order) < MAX_MODES:
        key = queue.popleft()
        if key in seen:
            continue
        seen.add(key)
        cm = compiled.mode(key)
        order.append(cm)
        queue.extend(g.target for g in cm.guards)
    return order


_KERNELS: weakref.WeakKeyDictionary[CompiledAutomaton, Kernel] = weakref.WeakKeyDictionary()


def kernel(compiled: CompiledAutomaton, mode: Hashable) -> Kernel:
    """The kernel of ``compiled`` whose table holds ``mode`` (built on first use, cached)."""
    found = _KERNELS.get(compiled)
    if found is None or (mode not in found.index and len(found.index) < MAX_MODES):
        roots = [compiled.automaton.initial_mode, mode]
        if found is not None:
            roots += list(found.index)
        found = _KERNELS[compiled] = Kernel(compiled, roots)
    return found

"""The compiled backend: numba kernels for the segments of a run.

The discrete semantics (entry, cascades, resets, simultaneity, hidden crossings) stay those of
:mod:`hybridrill.simulate`, shared by both backends; what the compiled backend replaces is
:func:`scipy.integrate.solve_ivp` for one segment, by :func:`segment` of
:mod:`hybridrill.compiled.integrator` running on kernels generated from the automaton
(:mod:`hybridrill.compiled.source`). The kernel also runs the hidden-crossing check on the
segment's steps and returns the events' values where the segment ends (for the simultaneity
test), so that no Python function is called per step.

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

import numpy as np

from ..compile import CompiledAutomaton, CompiledMode
from ..guards.events import SegmentEvent
from ..options import COMPILED_METHODS
from .dense import SegmentDense
from .source import kernel_source

__all__ = ["METHODS", "MAX_MODES", "Kernel", "CompiledSegment", "kernel"]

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
    took the first time (numba compiles it then, or loads it from its cache), later 0."""
    if not _INTEGRATOR:
        start = time.perf_counter()
        from .integrator import segment

        _INTEGRATOR["segment"] = segment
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
        cache), and, for the first kernel of a process, the integrator; also added to the
        compiled automaton's ``compile_seconds``.
    """

    def __init__(self, compiled: CompiledAutomaton, roots: Iterable[Hashable]):
        self._segment, integrator_seconds = _integrator()
        start = time.perf_counter()
        automaton = compiled.automaton
        self.modes = _reachable(compiled, roots)
        self.index = {cm.key: k for k, cm in enumerate(self.modes)}
        source = kernel_source(self.modes, automaton.state_symbols, automaton.parameter_symbols)
        self.module = _load(source)  # numba compiles the model functions (or loads them)
        self.compile_seconds = time.perf_counter() - start + integrator_seconds
        compiled.compile_seconds += self.compile_seconds
        module = self.module
        self.addresses = (
            module.flow.address,
            module.event_values.address,
            module.event_rates.address,
        )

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
            sol=SegmentDense(ts, t_old, h, y_old, coef, method),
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

"""The engine: the event loop, its rules and the native integrator, compiled once by numba.

:mod:`~hybridrill.engine.layout` lays a model out as tables; :mod:`~hybridrill.engine.model`
evaluates it through its kernels; :mod:`~hybridrill.engine.rules` are the event rules;
:mod:`~hybridrill.engine.stepper` the native integrator; :mod:`~hybridrill.engine.loop` the
event loop that runs them, with the contract of a segment integrator;
:mod:`~hybridrill.engine.stepping` the time-stepping solver on the same rules. Everything jitted is
compiled once per environment and kept in the cache of :mod:`~hybridrill.engine.jit`.
"""

from __future__ import annotations

import contextlib
import time

from .jit import engine_cache_dir

__all__ = ["ready", "first_compile", "COMPILE_ESTIMATE"]

COMPILE_ESTIMATE = "usually 1 to 2 minutes on 2 cores, longer under load"
"""How long the first compile of the event loop in a new environment takes (measured: 51 s on
2 idle cores, 289 s on 2 cores shared with other work), as the notice on stderr says."""

_ENTRIES = {
    "compiled": ("loop.advance",),
    "scipy": ("loop.advance", "loop.step_events", "loop.flow_at"),
    "stepping": ("stepping.advance_stepping",),
}
"""The functions each way of running calls first: the compiled and the scipy backend of the
event loop, and the time-stepping solver."""
_READY: set[str] = set()


def first_compile(kind: str) -> bool:
    """Whether the functions a way of running calls first (a key of :data:`_ENTRIES`) are not
    in the engine's cache yet, so that their first call compiles them."""
    if kind in _READY:
        return False
    folder = engine_cache_dir() / "engine"
    return not all(any(folder.glob(f"{name}-*.nbi")) for name in _ENTRIES[kind])


@contextlib.contextmanager
def ready(kind: str):
    """Around the first call of the loop in this process (``kind``: a key of
    :data:`_ENTRIES`): if the engine is to be compiled, say so on stderr (it happens once per
    environment) and measure it; yields a list that receives the seconds it took (0 when it was
    cached)."""
    from ..kernels.cache import notice

    seconds = [0.0]
    needed = first_compile(kind)
    start = time.perf_counter()
    with notice("the event loop for this environment", needed, COMPILE_ESTIMATE):
        yield seconds
    _READY.add(kind)
    if needed:
        seconds[0] = time.perf_counter() - start

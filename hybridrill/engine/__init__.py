"""The engine: the event loop, its rules and the native integrator, compiled once by numba.

:mod:`~hybridrill.engine.layout` lays a model out as tables; :mod:`~hybridrill.engine.model`
evaluates it through its kernels; :mod:`~hybridrill.engine.rules` are the event rules;
:mod:`~hybridrill.engine.stepper` the native integrator; :mod:`~hybridrill.engine.loop` the
event loop that runs them, with the contract of a segment integrator. Everything jitted is
compiled once per environment and kept in the cache of :mod:`~hybridrill.engine.jit`.
"""

from __future__ import annotations

import contextlib
import time

from .jit import engine_cache_dir

__all__ = ["ready", "first_compile"]

_ENTRIES = {True: ("loop.advance",), False: ("loop.advance", "loop.step_events", "loop.flow_at")}
_READY: set[bool] = set()


def first_compile(native: bool) -> bool:
    """Whether the functions a backend calls first (``native``: the compiled backend) are not
    in the engine's cache yet, so that their first call compiles them."""
    if native in _READY:
        return False
    folder = engine_cache_dir() / "engine"
    return not all(any(folder.glob(f"{name}-*.nbi")) for name in _ENTRIES[native])


@contextlib.contextmanager
def ready(native: bool):
    """Around the first call of the loop in this process: if the engine is to be compiled,
    say so on stderr (it happens once per environment) and measure it; yields a list that
    receives the seconds it took (0 when it was cached)."""
    from ..kernels.cache import notice

    seconds = [0.0]
    needed = first_compile(native)
    start = time.perf_counter()
    with notice("the event loop for this environment", needed):
        yield seconds
    _READY.add(native)
    if needed:
        seconds[0] = time.perf_counter() - start

"""How the engine is compiled: numba, with a disk cache keyed by the engine's own source.

Every jitted function of hybridrill (in :mod:`hybridrill.engine` and :mod:`hybridrill.guards`)
is decorated with :data:`jit`. numba's own cache is keyed per source file, by the file's path
and content: a function compiled against an older version of a function it calls from another
file would be loaded stale, and a copy of the package elsewhere would compile everything again.
:class:`EngineLocator` keys the cache by :data:`SOURCE_HASH`, the hash of all the jitted
sources together, in a directory of its own (``$HYBRIDRILL_CACHE/engine``, default
``~/.cache/hybridrill/engine``): a change anywhere in them compiles the engine again, and an
unchanged engine is loaded from the cache wherever the package lies.

The first run in a new environment compiles the engine once (see
:func:`hybridrill.kernels.cache.notice`); later processes load it from the cache.
"""

from __future__ import annotations

import hashlib
import os
import pathlib

import numba
from numba.core import caching

from ..reading import trusted_cache

__all__ = ["jit", "hot", "SOURCE_HASH", "cache_root", "engine_cache_dir", "EngineLocator"]

PACKAGE = pathlib.Path(__file__).resolve().parent.parent
"""The ``hybridrill`` package directory this engine belongs to."""
JITTED = ("engine", "guards")
"""The subpackages whose modules hold jitted functions."""


def _source_hash() -> str:
    digest = hashlib.sha256(numba.__version__.encode())
    for folder in JITTED:
        for path in sorted((PACKAGE / folder).glob("*.py")):
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:20]


SOURCE_HASH = _source_hash()
"""The hash of the jitted sources and of numba's version: the key of the engine's cache."""


def cache_root() -> pathlib.Path:
    """``$HYBRIDRILL_CACHE``, or ``~/.cache/hybridrill``; a private temporary directory if it
    is not this user's own (:func:`hybridrill.reading.trusted_cache`)."""
    base = os.environ.get("HYBRIDRILL_CACHE")
    return trusted_cache(
        pathlib.Path(base) if base else pathlib.Path.home() / ".cache" / "hybridrill"
    )


def engine_cache_dir() -> pathlib.Path:
    """Where the compiled engine of this source is kept."""
    return cache_root() / "engine" / SOURCE_HASH


class EngineLocator(caching._CacheLocator):
    """numba's cache locator for the jitted functions of this package (see the module
    docstring); other functions are left to numba's own locators."""

    def __init__(self, py_func, py_file: str, relative: pathlib.PurePath):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(engine_cache_dir() / relative.parent)

    def get_cache_path(self) -> str:
        return self._cache_path

    def get_source_stamp(self) -> str:
        return SOURCE_HASH

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            relative = pathlib.Path(py_file).resolve().relative_to(PACKAGE)
        except (ValueError, OSError):
            return None
        if relative.parts[0] not in JITTED:
            return None
        locator = cls(py_func, py_file, relative)
        try:
            locator.ensure_cache_path()
        except OSError:  # not writable: numba's own locators decide
            return None
        return locator


_IMPL = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # type: ignore[attr-defined]
if not any(c.__name__ == "EngineLocator" for c in _IMPL._locator_classes):
    _IMPL._locator_classes.insert(0, EngineLocator)

jit = numba.njit(cache=True, error_model="numpy")
"""The decorator of every jitted function of the engine."""

hot = numba.njit(cache=True, error_model="numpy", inline="always")
"""The decorator of the small functions of the hot path (a flow evaluation, an event's value),
inlined into their callers by numba: a call of a jitted function that is not inlined counts a
reference to every vector it is given, twice, atomically (some 5 ns each), which costs more
than the work of these functions."""

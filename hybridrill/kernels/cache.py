"""Kernels by content: generated once per distinct definition, compiled once, kept on disk.

:func:`kernel_of` gives the :class:`Kernel` of a definition (a component type's automaton). The
kernel's module (:func:`hybridrill.kernels.source.kernel_source`) is written to the kernel
cache, ``$HYBRIDRILL_CACHE/kernels`` (default ``~/.cache/hybridrill/kernels``), under the
definition's content key (:func:`hybridrill.kernels.definition.content_key`) and the hash of the
generator itself, and numba keeps its machine code beside it. So a definition is prepared and
compiled once per machine, whatever model it appears in and however many instances it has;
every later use, in any process, loads it. :func:`evaluator_of` does the same for the fused
evaluator of a model (:mod:`hybridrill.kernels.fused`), keyed by its definitions and the groups
of its plan. When something has to be compiled, a line on stderr says so (:func:`notice`).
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
from contextlib import contextmanager

import numpy as np

from ..automaton import HybridAutomaton

__all__ = [
    "Kernel",
    "kernel_of",
    "evaluator_of",
    "kernel_dir",
    "notice",
    "compile_seconds",
    "GENERATOR",
]

_SOURCES: tuple[str, ...] = ("kernels/abi.py", "kernels/definition.py", "kernels/source.py")
_SOURCES += ("symbolic/codegen.py",)
_SOURCES += ("guards/surfaces.py", "symbolic/__init__.py", "kernels/fused.py")


def _generator_hash() -> str:
    root = pathlib.Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for name in _SOURCES:
        digest.update((root / name).read_bytes())
    return digest.hexdigest()[:8]


GENERATOR = _generator_hash()
"""The hash of the code that writes kernels: part of every kernel's file name, so that a new
generator never loads an old kernel."""


def kernel_dir() -> pathlib.Path:
    """The kernel cache directory (a private temporary one if the usual one is not
    writable)."""
    base = os.environ.get("HYBRIDRILL_CACHE")
    path = pathlib.Path(base) if base else pathlib.Path.home() / ".cache" / "hybridrill"
    path = path / "kernels"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".probe{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError:
        path = pathlib.Path(tempfile.mkdtemp(prefix="hybridrill-kernels-"))
    return path


@contextmanager
def notice(what: str, needed: bool = True, estimate: str = ""):
    """Say on stderr that ``what`` is being compiled (once; ``estimate``: how long that
    usually takes), and how long it took."""
    if not needed or os.environ.get("HYBRIDRILL_QUIET"):
        yield
        return
    usually = f", {estimate}" if estimate else ""
    print(
        f"hybridrill: compiling {what} (once{usually}; kept in {kernel_dir().parent}) ...",
        end="",
        file=sys.stderr,
        flush=True,
    )
    start = time.perf_counter()
    try:
        yield
    finally:
        print(f" {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)


class Kernel:
    """The kernel of one definition: its C function and its tables.

    Attributes
    ----------
    key : str
        The definition's content key.
    name : str
        The definition's name (its automaton's), for messages.
    address : int
        The address of its C function (:data:`hybridrill.kernels.abi.KERNEL_SIGNATURE`).
    ir : (str, str)
        The LLVM IR of that function and its name, for the fused evaluator of a model
        (:mod:`hybridrill.kernels.fused`).
    states, parameters, inputs, outputs, mode_names : tuple of str
    modes : numpy.ndarray, shape (n_modes, 3)
        Per mode: its number of edges, of surfaces, and whether it has an invariant.
    edges : numpy.ndarray, shape (n_modes, max_edges, 8)
        Per mode and edge (-1 beyond the mode's edges): target mode, direction, priority,
        has a reset, has a condition, has a guard, synchronisation label (index in
        :attr:`sync`, -1 for none), index among the automaton's edges.
    surfaces : numpy.ndarray, shape (n_modes, max_surfaces, 4)
        Per mode and surface: dynamic, affine, coupled, local (see
        :class:`~hybridrill.kernels.definition.SurfaceInfo`).
    origins : tuple of tuple of str
        Per mode, the discontinuous term of each surface.
    sync : tuple of str
        The synchronisation labels of the definition's edges.
    compile_seconds : float
        Time spent preparing and compiling it in this process (0 when loaded from the cache).
    """

    def __init__(self, module, compile_seconds: float, ir: tuple[str, str]):
        self.module = module
        self.ir = ir
        self.key = module.KEY
        self.address = module.kernel.address
        self.states, self.parameters = module.STATES, module.PARAMETERS
        self.inputs, self.outputs = module.INPUTS, module.OUTPUTS
        self.mode_names, self.sync = module.MODE_NAMES, module.SYNC
        self.copies: tuple[int, ...] = tuple(module.COPIES)
        n_modes = len(module.MODES)
        self.modes = np.array(module.MODES, dtype=np.int64).reshape(n_modes, 3)
        max_edges = max([len(e) for e in module.EDGES] + [1])
        self.edges = np.full((n_modes, max_edges, 8), -1, dtype=np.int64)
        for m, edges in enumerate(module.EDGES):
            for j, row in enumerate(edges):
                self.edges[m, j] = row
        max_surfaces = max([len(s) for s in module.SURFACES] + [1])
        self.surfaces = np.zeros((n_modes, max_surfaces, 4), dtype=np.int64)
        for m, surfaces in enumerate(module.SURFACES):
            for i, (_, dynamic, affine, coupled, local) in enumerate(surfaces):
                self.surfaces[m, i] = (dynamic, affine, coupled, local)
        self.origins = tuple(tuple(s[0] for s in surfaces) for surfaces in module.SURFACES)
        self.compile_seconds = compile_seconds
        self.name = ""

    @property
    def max_raw(self) -> int:
        """The most raw event functions of a mode: its edges and surfaces."""
        return int(max((self.modes[:, 0] + self.modes[:, 1]).max(), 1))

    def __repr__(self) -> str:
        return f"Kernel({self.name or self.key!r}: {len(self.mode_names)} modes)"


_LOADED: dict[str, Kernel] = {}
_CLOCK = [0.0]


def compile_seconds() -> float:
    """The time this process has spent preparing and compiling kernels (not loading them)."""
    return _CLOCK[0]


_BY_AUTOMATON: weakref.WeakKeyDictionary[HybridAutomaton, Kernel] = weakref.WeakKeyDictionary()


def _import(name: str, path: pathlib.Path):
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - a .py path always has both
        raise ImportError(f"cannot load the kernel module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache finds the module by its name
    spec.loader.exec_module(module)
    return module


def kernel_of(automaton: HybridAutomaton) -> Kernel:
    """The kernel of the definition ``automaton``: from this process's memory, else from the
    kernel cache, else prepared, written and compiled now (saying so on stderr).

    Parameters
    ----------
    automaton : HybridAutomaton
        A validated automaton (a subsystem's, or a raw one).

    Returns
    -------
    Kernel
        The same object for every automaton with the same content.

    Raises
    ------
    ExpressionError
        If an expression is nested too deeply for sympy's work on it
        (:func:`~hybridrill.kernels.definition.too_deep`).
    """
    found = _BY_AUTOMATON.get(automaton)
    if found is not None:
        return found
    from .definition import content_key, too_deep

    try:  # sympy recurses over the expressions: one nested too deeply exhausts the stack
        key = content_key(automaton)
        found = _LOADED.get(key)
        if found is None:
            found = _LOADED[key] = _load(automaton, key)
    except RecursionError:
        raise too_deep(automaton) from None
    found.name = found.name or automaton.name
    _BY_AUTOMATON[automaton] = found
    return found


def _write(path: pathlib.Path, source: str) -> None:
    """Write ``source`` to ``path`` at once (parallel workers never see half a file)."""
    partial = path.with_suffix(f".{os.getpid()}.tmp")
    partial.write_text(source)
    partial.replace(path)


def _cached(folder: pathlib.Path, name: str, function: str) -> bool:
    """Whether numba's cache of module ``name`` holds ``function``: beside the module, or
    under ``NUMBA_CACHE_DIR`` where numba keeps it if that is set."""
    from numba.core import caching, config

    where = folder / "__pycache__"
    user = getattr(config, "CACHE_DIR", "")
    if user:
        subpath = caching._CacheLocator.get_suitable_cache_subpath(str(folder / f"{name}.py"))
        where = pathlib.Path(user) / subpath
    return any(where.glob(f"{name}.{function}-*.nbi"))


def _load(automaton: HybridAutomaton, key: str) -> Kernel:
    name = f"hybridrill_kernel_{GENERATOR}_{key}"
    folder = kernel_dir()
    path = folder / f"{name}.py"
    start = time.perf_counter()
    compiled = not _cached(folder, name, "kernel")
    with notice(f"the kernel of {automaton.name!r}", compiled):
        if not path.exists():
            from .definition import Definition
            from .source import kernel_source

            _write(path, kernel_source(Definition(automaton)))
        module = _import(name, path)  # numba compiles it (or loads it) here
        ir = _ir(module, folder / f"{name}.ll.json", compiled)
    seconds = time.perf_counter() - start if compiled else 0.0
    _CLOCK[0] += seconds
    return Kernel(module, seconds, ir)


def _ir(module, path: pathlib.Path, compiled: bool) -> tuple[str, str]:
    """The LLVM IR and name of a kernel module's C function: saved beside it when numba
    compiled it (numba's cache keeps machine code only); if it was loaded from numba's cache
    and the file is missing, compiled again to get it."""
    import json

    if path.exists():
        text, native = json.loads(path.read_text())
        return text, native
    function = module.kernel
    if compiled:
        data = (function._library.get_llvm_str(), function.native_name)
    else:  # loaded from numba's cache, which keeps machine code only: compile it again
        result = function._compile_uncached()
        data = (result.library.get_llvm_str(), result.fndesc.llvm_cfunc_wrapper_name)
    _write(path, json.dumps(data))
    return data


def evaluator_of(plan, kernels: list[Kernel], name: str) -> int:
    """The address of the fused evaluator of a model of ``kernels`` with ``plan``
    (:func:`hybridrill.kernels.fused.evaluator`), saying so on stderr if it is compiled now
    (``name``: the model's, for the notice)."""
    from . import fused

    folder = kernel_dir()
    key = plan.key([f"{GENERATOR}_{k.key}" for k in kernels])  # a new generator: anew
    cached = any(folder.glob(f"hybridrill_evaluator_{key}-*.o"))
    start = time.perf_counter()
    with notice(f"the evaluator of {name!r}", not cached):
        address, compiled = fused.evaluator(plan, kernels, folder, key)
    if compiled:
        _CLOCK[0] += time.perf_counter() - start
    return address

"""The compiled backend (``backend="compiled"``): numba kernels for the event loop of a run.

An optional extra: ``pip install "hybridrill[fast]"``. See :mod:`hybridrill.compiled.backend`.
"""

from .backend import METHODS, CompiledSegment, Kernel, LoopRecord, kernel

__all__ = ["METHODS", "CompiledSegment", "Kernel", "LoopRecord", "kernel"]

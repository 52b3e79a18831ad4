"""The compiled backend (``backend="compiled"``): numba kernels for the segments of a run.

An optional extra: ``pip install "hybridrill[fast]"``. See :mod:`hybridrill.compiled.backend`.
"""

from .backend import METHODS, CompiledSegment, Kernel, kernel

__all__ = ["METHODS", "CompiledSegment", "Kernel", "kernel"]

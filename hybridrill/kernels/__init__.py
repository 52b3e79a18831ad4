"""Kernels: the compiled numeric code of each component definition, made once and cached.

:mod:`~hybridrill.kernels.definition` prepares a definition's expressions (frozen
discontinuities, derivatives, tolerances), :mod:`~hybridrill.kernels.source` writes its
kernel, :mod:`~hybridrill.kernels.abi` is how the engine calls it, and
:mod:`~hybridrill.kernels.cache` keeps kernels by content, in memory and on disk.
"""

from .cache import Kernel, compile_seconds, kernel_of

__all__ = ["Kernel", "kernel_of", "compile_seconds"]

"""Ahead-of-time compiled forms of the numba kernels: build, check and load.

The kernels of :mod:`delaystab.spectrum` and :mod:`delaystab.design` are numba
functions, compiled on first use and cached. Loading them costs every process
about half a second (numba's import and its typing registries), more than the
computation of a whole 300 × 300 chart. :mod:`.aot` compiles the same functions
once, for this machine's CPU, into plain extension modules that need neither numba
nor llvm to run (``python -m delaystab kernels --build``; ``make setup`` does it),
and loads them where they match the sources they were built from; elsewhere the
numba kernels run as before. See :class:`~delaystab.native.aot.KernelSet`.
"""

from .aot import ENV, Export, KernelSet, KernelStatus

__all__ = ["ENV", "Export", "KernelSet", "KernelStatus"]

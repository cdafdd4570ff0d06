"""numba's ``njit`` and ``prange`` for walker's kernels, imported from here so that the cache is ready.

Every walker module that defines a kernel with ``cache=True`` imports ``njit`` from this module: its
first import runs :func:`walker._cache_guard.prepare_kernel_cache` (a writable cache directory is
chosen and stale kernels are dropped) before any kernel is defined, and numba is loaded only by the
modules that need it -- ``import walker`` loads none of them.
"""

from __future__ import annotations

from ._cache_guard import prepare_kernel_cache

prepare_kernel_cache()

from numba import njit, prange  # noqa: E402 - after the cache is prepared

__all__ = ["njit", "prange"]

"""The one place where Numba options live.

Environment switches (read once, at import):

``PULPH_JIT_CACHE=0``
    do not cache compiled kernels on disk (default: cache; point
    ``NUMBA_CACHE_DIR`` at node-local storage on a cluster).
``PULPH_JIT_PARALLEL=0``
    compile loops without threading; ``prange`` then behaves as ``range``.

Kernels are compiled with ``fastmath=False`` so that results do not depend on
the vectoriser's reassociation, which keeps 1-, 2- and 3-rank runs comparable.
Under MPI, :func:`pulph.warmup.warm_up` compiles on rank 0 first, behind a
barrier, so that two ranks never write the same cache entry at once
(numba issues #4807, #10128).
"""

from __future__ import annotations

import os

import numba

CACHE = os.environ.get("PULPH_JIT_CACHE", "1") != "0"
PARALLEL = os.environ.get("PULPH_JIT_PARALLEL", "1") != "0"

prange = numba.prange


def kernel(fn):
    """Compile a scalar helper (called from loops; inlined by LLVM)."""
    return numba.njit(cache=CACHE, fastmath=False, nogil=True)(fn)


def loop(fn):
    """Compile an array loop; ``prange`` loops are threaded unless disabled."""
    return numba.njit(cache=CACHE, fastmath=False, parallel=PARALLEL, nogil=True)(fn)


def serial(fn):
    """Compile an array routine that must run on one thread (e.g. counting sorts)."""
    return numba.njit(cache=CACHE, fastmath=False, nogil=True)(fn)


def set_threads(n: int) -> int:
    """Set the number of Numba threads (clipped to what Numba was started with)."""
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n

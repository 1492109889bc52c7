"""The one place where Numba options live.

Environment switches (read once, at import):

``PULPH_JIT_CACHE=0``
    do not cache compiled kernels on disk (default: cache; point
    ``NUMBA_CACHE_DIR`` at node-local storage on a cluster).

``PULPH_JIT_PARALLEL=0``
    compile loops without threading; ``prange`` then behaves as ``range``.

The cache lives in ``pulph-<key>`` under ``NUMBA_CACHE_DIR`` (default: pulph's own
``__pycache__``, or ``~/.cache/pulph`` where that is not writable), with ``key`` a digest
of every pulph module that holds compiled code. Numba checks a cached function against
its own file only: a loop whose file is unchanged would load its cached machine code,
with the old versions of the kernels it calls from other files inlined in it (a change
of the kernel module alone left the free-surface detection on the old kernel). A new key
starts an empty cache whenever any of those modules changes.

Kernels are compiled with ``fastmath=False`` so that results do not depend on
the vectoriser's reassociation, which keeps 1-, 2- and 3-rank runs comparable.
Under MPI, :func:`pulph.warmup.warm_up` compiles on rank 0 first, behind a
barrier, so that two ranks never write the same cache entry at once
(numba issues #4807, #10128).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

CACHE = os.environ.get("PULPH_JIT_CACHE", "1") != "0"
PARALLEL = os.environ.get("PULPH_JIT_PARALLEL", "1") != "0"
PACKAGE = Path(__file__).resolve().parent


def source_key(package: Path = PACKAGE) -> str:
    """A digest of the modules of ``package`` with compiled code (those that import
    pulph.jit, and this one): 12 hex digits."""
    h = hashlib.blake2b(digest_size=6)
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if path.name == "jit.py" or b"from pulph.jit import" in text:
            h.update(str(path.relative_to(package)).encode() + b"\0" + text)
    return h.hexdigest()


def _cache_dir() -> str:
    """Where this version's compiled loops are cached (the module docstring says why a
    directory of its own)."""
    base = os.environ.get("NUMBA_CACHE_DIR") or str(PACKAGE / "__pycache__")
    if not os.environ.get("NUMBA_CACHE_DIR") and not os.access(PACKAGE, os.W_OK):
        base = str(Path.home() / ".cache" / "pulph")
    return os.path.join(base, f"pulph-{source_key()}")


if CACHE:  # read by Numba when each function below is decorated
    numba.config.CACHE_DIR = _cache_dir()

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

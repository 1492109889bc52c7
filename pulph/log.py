"""Rank-aware logging: rank 0 at INFO, the others at WARNING, 'rank/size' in each line."""

from __future__ import annotations

import logging
import sys


def setup(rank: int, size: int, verbose: bool = False) -> None:
    """Rank 0 logs at INFO (pulph's own loggers at DEBUG when ``verbose``; the libraries'
    debug lines, h5py's among them, stay out), the other ranks at WARNING."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(f"%(asctime)s [{rank}/{size}] %(message)s",
                                           "%H:%M:%S"))
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(logging.INFO if rank == 0 else logging.WARNING)
    own = logging.getLogger("pulph")
    own.setLevel(logging.DEBUG if verbose and rank == 0 else logging.NOTSET)

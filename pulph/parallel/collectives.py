"""The reductions and gathers of a run, each one collective call (mpi4py)."""

from __future__ import annotations

import numpy as np
from mpi4py import MPI


def max_over_ranks(comm, values) -> np.ndarray:
    """Element-wise maximum of float64[k] over the ranks (one Allreduce)."""
    local = np.asarray(values, dtype=np.float64)
    out = np.empty_like(local)
    comm.Allreduce(local, out, op=MPI.MAX)
    return out


def sum_over_ranks(comm, values) -> np.ndarray:
    """Element-wise sum of an array over the ranks (one Allreduce, its dtype kept)."""
    local = np.ascontiguousarray(values)
    out = np.empty_like(local)
    comm.Allreduce(local, out, op=MPI.SUM)
    return out


def total(comm, value):
    """Sum of a Python number over the ranks."""
    return comm.allreduce(value)


def gather_by_id(comm, ids, **fields) -> dict:
    """Every rank's rows on every rank, sorted by id: {"id": ..., name: ...} (tests,
    small runs)."""
    parts = comm.allgather((ids, fields))
    all_ids = np.concatenate([p[0] for p in parts])
    order = np.argsort(all_ids)
    out = {"id": all_ids[order]}
    for name in fields:
        out[name] = np.concatenate([p[1][name] for p in parts])[order]
    return out


def gather_counts(comm, local) -> np.ndarray:
    """The ranks' int arrays concatenated in rank order, int64."""
    return np.concatenate(comm.allgather(np.asarray(local))).astype(np.int64)


def broadcast(comm, value, root=0):
    return comm.bcast(value, root=root)

"""Collective snapshots: round trip with an empty rank, readable on any rank count."""

import numpy as np
import pytest
from mpi4py import MPI

h5py = pytest.importorskip("h5py")
pytestmark = pytest.mark.skipif(not h5py.get_config().mpi, reason="h5py without MPI")

from pulph.io.snapshot import read_snapshot, write_snapshot  # noqa: E402


def _local(rank, size):
    n = 0 if rank == size - 1 else 3 + 2 * rank  # the last rank owns nothing
    first = MPI.COMM_WORLD.exscan(n) or 0
    ids = np.arange(first, first + n, dtype=np.int64)[::-1].copy()
    pos = np.column_stack([ids * 0.5, ids * -0.25]).astype(float)
    return {"id": ids, "position": pos, "velocity": pos * 2, "density": 1000.0 + ids,
            "mass": 0.1 + ids, "pressure": ids * 10.0, "class": (ids % 3).astype(np.int8)}


@pytest.mark.mpi(min_size=2)
def test_roundtrip_with_an_empty_rank(mpi_tmp_path):
    comm = MPI.COMM_WORLD
    local = _local(comm.rank, comm.size)
    path = mpi_tmp_path / "snap.h5"
    write_snapshot(path, comm, local, {"time": 0.5, "step": 7})
    back = read_snapshot(path, comm)
    ids = np.concatenate(comm.allgather(back["id"]))
    dens = np.concatenate(comm.allgather(back["density"]))
    cls = np.concatenate(comm.allgather(back["class"]))
    ok = back["attrs"]["step"] == 7 and np.array_equal(np.sort(ids), np.arange(len(ids)))
    ok = ok and np.array_equal(dens, 1000.0 + ids) and np.array_equal(cls, ids % 3)
    ok = ok and len(ids) == comm.allreduce(len(local["id"]))
    comm.Barrier()
    assert comm.allreduce(int(not ok)) == 0
    # a single process reads the same file without knowing the writer's rank count
    if comm.rank == 0:
        one = read_snapshot(path, MPI.COMM_SELF)
        assert np.array_equal(np.sort(one["id"]), np.sort(ids))
    comm.Barrier()

"""Particle migration (counts, then payload) and halo exchange between slabs.

One code path for every rank count: with one periodic rank, the left and right
neighbours are the rank itself, and the periodic wrap is a halo exchange with a
shift of +-L. Walls at the ends of the domain have ``MPI.PROC_NULL`` neighbours.
Distinct tags per direction keep two-rank periodic runs (left == right) apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from pulph.geometry import wrap_periodic
from pulph.parallel.slabs import owner_of

TAG_TO_RIGHT = 11
TAG_TO_LEFT = 12


@dataclass
class HaloPlan:
    """Which owned rows go to which neighbour, fixed for one time step.

    Rows received from the left neighbour come first, then those from the right.
    """

    send_right: np.ndarray  # int64 indices of owned rows near my right face
    send_left: np.ndarray  # int64 indices of owned rows near my left face
    n_from_left: int
    n_from_right: int
    shift_right: float  # x shift applied to rows sent to the right (-L across the seam)
    shift_left: float  # x shift applied to rows sent to the left (+L across the seam)

    @property
    def n_recv(self) -> int:
        return self.n_from_left + self.n_from_right


class Slabs:
    """The slab decomposition of [lo, hi) along x on a communicator.

    Parameters
    ----------
    comm : MPI communicator; lo, hi : x extent [m]; periodic : x periodic or walled;
    bounds : float64[size + 1] slab bounds [m]; radius : halo radius [m].
    """

    def __init__(self, comm, lo, hi, periodic, bounds, radius):
        self.comm = comm
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        self.lo, self.hi, self.periodic = float(lo), float(hi), bool(periodic)
        self.length = self.hi - self.lo
        self.bounds = np.asarray(bounds, dtype=np.float64)
        self.radius = float(radius)
        r, p = self.rank, self.size
        if periodic:
            self.left, self.right = (r - 1) % p, (r + 1) % p
        else:
            self.left = r - 1 if r > 0 else MPI.PROC_NULL
            self.right = r + 1 if r < p - 1 else MPI.PROC_NULL

    @property
    def my_bounds(self):
        return self.bounds[self.rank], self.bounds[self.rank + 1]

    def wrap(self, pos):
        """Wrap x into [lo, hi) in place when periodic."""
        if self.periodic:
            wrap_periodic(pos[:, 0], self.lo, self.length)

    def migrate(self, ids, floats):
        """Send each owned particle to the rank whose slab holds it. Collective.

        Parameters
        ----------
        ids : int64[n]; floats : float64[n, k] with x in column 0 (already wrapped).

        Returns (ids, floats) of the particles this rank now owns, sorted by id.
        """
        dest = owner_of(floats[:, 0], self.bounds)
        order = np.argsort(dest, kind="stable")
        send_counts = np.bincount(dest, minlength=self.size).astype(np.int64)
        recv_counts = np.empty(self.size, np.int64)
        self.comm.Alltoall(send_counts, recv_counts)
        k = floats.shape[1]
        sdis = np.concatenate([[0], np.cumsum(send_counts)[:-1]])
        rdis = np.concatenate([[0], np.cumsum(recv_counts)[:-1]])
        n_new = int(recv_counts.sum())
        new_ids = np.empty(n_new, np.int64)
        new_f = np.empty((n_new, k), np.float64)
        s_ids = np.ascontiguousarray(ids[order])
        s_f = np.ascontiguousarray(floats[order])
        self.comm.Alltoallv([s_ids, (send_counts, sdis), MPI.INT64_T],
                            [new_ids, (recv_counts, rdis), MPI.INT64_T])
        self.comm.Alltoallv([s_f, (send_counts * k, sdis * k), MPI.DOUBLE],
                            [new_f, (recv_counts * k, rdis * k), MPI.DOUBLE])
        srt = np.argsort(new_ids, kind="stable")
        return new_ids[srt], new_f[srt]

    def plan(self, x):
        """Build the halo plan from owned x [m] within ``radius`` of each face. Collective."""
        blo, bhi = self.my_bounds
        send_right = np.flatnonzero(x >= bhi - self.radius).astype(np.int64)
        send_left = np.flatnonzero(x < blo + self.radius).astype(np.int64)
        shift_right = -self.length if (self.periodic and self.rank == self.size - 1) else 0.0
        shift_left = self.length if (self.periodic and self.rank == 0) else 0.0
        n_from_left = self._swap_count(len(send_right), self.right, self.left, TAG_TO_RIGHT)
        n_from_right = self._swap_count(len(send_left), self.left, self.right, TAG_TO_LEFT)
        return HaloPlan(send_right, send_left, n_from_left, n_from_right,
                        shift_right, shift_left)

    def _swap_count(self, n_send, dest, source, tag):
        sbuf = np.array([n_send], np.int64)
        rbuf = np.zeros(1, np.int64)
        self.comm.Sendrecv(sbuf, dest=dest, sendtag=tag, recvbuf=rbuf, source=source,
                           recvtag=tag)
        return int(rbuf[0])

    def exchange(self, plan: HaloPlan, arr, shift_col0=False):
        """Halo rows of ``arr`` (owned rows first) from both neighbours. Collective.

        Parameters
        ----------
        arr : array[n_owned, ...] (any dtype); shift_col0 : add the periodic x shift to
        column 0 (positions).

        Returns an array[n_from_left + n_from_right, ...] of the same dtype.
        """
        tail = arr.shape[1:]
        out = np.empty((plan.n_recv, *tail), arr.dtype)
        for idx, shift, dest, source, n_in, lo, tag in (
            (plan.send_right, plan.shift_right, self.right, self.left, plan.n_from_left, 0,
             TAG_TO_RIGHT),
            (plan.send_left, plan.shift_left, self.left, self.right, plan.n_from_right,
             plan.n_from_left, TAG_TO_LEFT),
        ):
            sbuf = np.ascontiguousarray(arr[idx])
            if shift_col0 and shift != 0.0 and len(idx):
                sbuf[:, 0] += shift
            rbuf = out[lo:lo + n_in]
            self.comm.Sendrecv(sbuf, dest=dest, sendtag=tag, recvbuf=rbuf, source=source,
                               recvtag=tag)
        return out

    def counts(self, n_owned):
        """Collective: particles per rank, int64[size]."""
        return np.array(self.comm.allgather(int(n_owned)), np.int64)

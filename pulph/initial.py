"""The initial particles: slab bounds balanced on the lattice, and each rank's own rows.

No rank builds the whole lattice: each counts the fluid points of a share of its columns,
the counts are gathered, and each rank then makes the columns its slab holds.
"""

from __future__ import annotations

import numpy as np

from pulph.parallel.collectives import gather_counts
from pulph.parallel.slabs import balanced_bounds
from pulph.physics.eos import density


def balanced_slab_bounds(case, comm, min_width) -> np.ndarray:
    """Slab bounds float64[size + 1] [m] that split the case's fluid points evenly.
    Collective. min_width : the halo radius [m] (TooManyRanks if the box is too short)."""
    size, rank = comm.Get_size(), comm.Get_rank()
    nx, ny = case.lattice_shape()
    ax, _ = case.lattice_spacing()
    chunk = np.array_split(np.arange(nx), size)[rank]
    ids, _, _ = case.columns(chunk)
    local = np.bincount(ids // ny - (chunk[0] if len(chunk) else 0),
                        minlength=len(chunk))[: len(chunk)]
    counts = gather_counts(comm, local)
    edges = case.lo[0] + np.arange(nx + 1) * ax
    return balanced_bounds(edges, counts, size, case.lo[0], case.hi[0], min_width)


def own_particles(case, bounds, rank):
    """The fluid points of the columns whose centres lie in slab ``rank``:
    (ids int64[n], pos float64[n, 2] [m], vel float64[n, 2] [m/s], rho float64[n]
    [kg/m^3], mass float64[n] [kg/m]); each particle's volume is its lattice cell."""
    nx, _ = case.lattice_shape()
    ax, ay = case.lattice_spacing()
    xc = case.lo[0] + (np.arange(nx) + 0.5) * ax
    blo, bhi = bounds[rank], bounds[rank + 1]
    last = rank == len(bounds) - 2
    mine = np.flatnonzero((xc >= blo) & ((xc < bhi) | last))
    ids, x, y = case.columns(mine)
    pos = np.column_stack([x, y]).astype(np.float64)
    u, v = case.velocity(x, y)
    vel = np.column_stack([np.broadcast_to(u, x.shape),
                           np.broadcast_to(v, x.shape)]).astype(np.float64)
    p = np.broadcast_to(np.asarray(case.pressure(x, y), dtype=np.float64), x.shape)
    rho = density(p, case.c0, case.rho0)
    return ids, pos, vel, rho, rho * ax * ay

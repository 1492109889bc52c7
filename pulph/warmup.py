"""Compile every Numba kernel once on a tiny problem, rank 0 first.

Rank 0 compiles (and writes the on-disk cache) while the others wait at a barrier;
then the others load from the cache. Two ranks therefore never write the same cache
entry at once (numba issues #4807, #10128). The arrays here have exactly the dtypes
and layouts that the step uses, so no compilation happens later inside the timed loop.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from pulph.neighbours.cells import neighbour_lists
from pulph.physics import deltaplus, freesurface, ulph

log = logging.getLogger(__name__)


def _compile_all() -> None:
    g = np.arange(5) * 0.1
    x, y = np.meshgrid(g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel()]).astype(np.float64)
    n = len(pos)
    key = np.arange(n, dtype=np.int64)
    h = 0.1
    start, index = neighbour_lists(n, pos, 2.1 * h, key)
    rho = np.full(n, 1000.0)
    mass = np.full(n, 10.0)
    lam, normal, is_free = np.zeros(n), np.zeros((n, 2)), np.zeros(n, np.int8)
    freesurface.detect_free_surface(n, pos, rho, mass, start, index, h, lam, normal, is_free)
    cls, dist = np.zeros(n, np.int8), np.zeros(n)
    freesurface.classify(n, pos, start, index, is_free, h, 1, cls, dist, normal)
    gradrho, du = np.zeros((n, 2)), np.zeros((n, 2))
    deltaplus.prepare(n, pos, rho, mass, start, index, h, 0.1, 1.0, 0.2, 4.0, cls, normal,
                      0.0, gradrho, du)
    vel = np.zeros((n, 2))
    drho, acc = np.zeros(n), np.zeros((n, 2))
    deltaplus.rates(n, pos, vel, rho, mass, du, gradrho, start, index, h, 10.0, 1000.0, 0.1,
                    1.0, 1, 1, drho, acc)
    minv, minv_full, mdiag = np.zeros((n, 3)), np.zeros((n, 3)), np.ones(n)
    ulph.moments(n, pos, rho, mass, start, index, h, cls, 0.01, 1, 0.5, minv, minv_full,
                 mdiag)
    esdt_row = np.zeros(n, np.int8)
    ulph.esdt_rows(n, pos, start, index, h, cls, 1, esdt_row)
    gradu = np.zeros((n, 4))
    ulph.prepare(n, pos, vel, rho, mass, start, index, h, ulph.chi_table(h, 0.1, 0.2, 0.4),
                 1.0, 1, cls, dist, minv, minv_full, minv_full, 1, 0.0, esdt_row, normal, 1,
                 gradrho, du, gradu)
    ulph.rates(n, pos, vel, rho, mass, du, gradrho, minv, mdiag, cls, start, index, h, 10.0,
               1000.0, 0.1, 1.0, 0, 1, 1, 1, 1, 1, 0, 0, 0.1, 1, gradu, 1, rho, drho,
               acc, np.zeros(n))


def warm_up(comm) -> float:
    """Compile all kernels, rank 0 first. Collective. Returns seconds spent here."""
    t0 = time.perf_counter()
    if comm.Get_rank() == 0:
        _compile_all()
    comm.Barrier()
    if comm.Get_rank() != 0:
        _compile_all()
    comm.Barrier()
    dt = time.perf_counter() - t0
    log.info("kernels ready in %.1f s (compiled or loaded from cache)", dt)
    return dt

"""Local particle arrays for one time step: owned rows, then halo rows, then ghosts.

Owned rows (0..n_own) are integrated; halo rows are copies of neighbours' owned
particles (within the halo radius of a slab face, x-shifted across the periodic
seam); ghost rows are mirror images across walls, derived from any earlier row.
Halo and ghost rows are read-only for the kernels (gather form).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class GhostLayer:
    """Ghosts of rows ``src`` mirrored across the wall x_axis = ``wall``."""

    axis: int
    wall: float
    no_slip: bool
    src: np.ndarray  # int64 source rows (owned, halo or earlier ghosts)
    first: int  # first ghost row


@dataclass
class Local:
    """Structure of arrays over all local rows (n = n_own + n_halo + n_ghost)."""

    n_own: int
    n_halo: int
    n_ghost: int
    ids: np.ndarray  # int64[n]
    key: np.ndarray  # int64[n], id * 4 + mirror kind: sort key for neighbour lists
    pos: np.ndarray  # float64[n, 2] [m]
    vel: np.ndarray  # float64[n, 2] [m/s]
    rho: np.ndarray  # float64[n] [kg/m^3]
    mass: np.ndarray  # float64[n] [kg]
    du: np.ndarray  # float64[n, 2] shifting velocity [m/s]
    gradrho: np.ndarray  # float64[n, 2] [kg/m^4]
    normal: np.ndarray  # float64[n, 2]
    lam: np.ndarray  # float64[n]
    is_free: np.ndarray  # int8[n]
    cls: np.ndarray  # int8[n]
    dist_free: np.ndarray  # float64[n] [m]
    minv: np.ndarray  # float64[n, 3] ULPH inverse moment matrix (xx, xy, yy) [1/m^2]
    minv_full: np.ndarray  # float64[n, 3] full M^-1 (no M' substitution) [1/m^2]
    mdiag: np.ndarray  # float64[n] mean diagonal of M [m^2]
    gradu: np.ndarray  # float64[n, 4] ULPH velocity gradient (du/dx, du/dy, dv/dx, dv/dy) [1/s]
    esdt_row: np.ndarray  # int8[n] 1 where the ESDT (inner) branch of Eq. 6 applies
    # float64[n] [kg/m^3] density of the particle a row stands for: rho on owned and halo
    # rows, the source's rho (without the hydrostatic correction) on ghosts; read by the
    # mass flux, whose pair through a mirror wall is then exactly antisymmetric
    rho_src: np.ndarray
    layers: list[GhostLayer] = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.n_own + self.n_halo + self.n_ghost

    @classmethod
    def allocate(cls, n_own, n_halo, n_ghost):
        n = n_own + n_halo + n_ghost
        z2 = lambda: np.zeros((n, 2))  # noqa: E731
        return cls(n_own, n_halo, n_ghost, np.zeros(n, np.int64), np.zeros(n, np.int64),
                   z2(), z2(), np.ones(n), np.zeros(n), z2(), z2(), z2(), np.zeros(n),
                   np.zeros(n, np.int8), np.zeros(n, np.int8), np.full(n, np.inf),
                   np.zeros((n, 3)), np.zeros((n, 3)), np.ones(n), np.zeros((n, 4)),
                   np.zeros(n, np.int8), np.ones(n))

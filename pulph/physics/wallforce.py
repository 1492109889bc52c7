"""A short-range wall repulsion that keeps fluid particles out of the walls.

docs/method.md §6. Between an owned fluid row i and a wall row w (a mirror ghost)
closer than r0 = RANGE_DX dx, a spring pushes i away from w:

    a_i += omega^2 (r0 - r_iw) (r_i - r_w) / r_iw      for r_iw < r0,   omega = c0 / (2h)

It is zero for a fluid at rest beside a wall (its lowest row is about dx from its own
image), derives from the potential omega^2 (r0 - r)^2 / 2 per unit mass (so it creates no
energy), and is soft enough for the time step (omega dt = 0.75 cfl / 1.5 per pair).
It is what stops the slow, pressure-free drift of a thinning free-surface film into the
floor, which the continuity equation does not see: such a film spreads as it thins, its
density stays at rho0, and no pressure builds to hold its lowest particles up.
"""

from __future__ import annotations

import math

from pulph.jit import loop, prange

# the range r0 / dx: below the spacing of a compressed lattice at rest (a 1 % denser fluid
# at the bottom of a tank has its lowest row 0.995 dx from its mirror image), so that a
# fluid at rest feels nothing; and the stiffness omega h / c0
RANGE_DX = 0.9
OMEGA_H_C0 = 0.5


def spring(dx: float, h: float, c0: float) -> tuple[float, float]:
    """(r0 [m], omega^2 [1/s^2]) of the repulsion for spacing dx, smoothing length h [m]
    and sound speed c0 [m/s]."""
    return RANGE_DX * dx, (OMEGA_H_C0 * c0 / h) ** 2


@loop
def wall_repulsion(pairs, pos, solid, r0, omega2, acc):
    """Add the repulsion of the wall rows to ``acc`` float64[n_own, 2] [m/s^2].

    pairs : groups.Pairs; pos float64[n, 2] [m]; solid int8[n], 1 on wall (ghost) rows;
    r0 [m] the range (the lattice spacing); omega2 [1/s^2] the spring constant per mass.
    """
    start, index = pairs.start, pairs.index
    for i in prange(pairs.n_own):
        ax = 0.0
        ay = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if not solid[j]:
                continue
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            r = math.sqrt(dx * dx + dy * dy)
            if r >= r0 or r == 0.0:
                continue
            f = omega2 * (r0 - r) / r
            ax += f * dx
            ay += f * dy
        acc[i, 0] += ax
        acc[i, 1] += ay

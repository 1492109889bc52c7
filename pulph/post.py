"""Derived fields of a snapshot, for pictures: speed and vorticity.

The vorticity ω = ∂v/∂x − ∂u/∂y [1/s] is taken from the particles' own velocities on
their Delaunay triangulation (matplotlib.tri, which bundles Qhull): in each triangle the
velocity is the linear interpolant of its three vertices, whose gradient is constant;
each particle gets the area-weighted mean of its triangles' ω. It is exact for a
linear velocity field (a solid-body rotation gives 2Ω everywhere), first order
otherwise, and needs no smoothing length, so a picture shows the flow as the particles
carry it, not as a kernel smooths it.

Triangles with an edge longer than ``max_edge`` (default 2.5 lattice spacings) are
dropped: they bridge a free surface, a splash or a solid, not the fluid. A particle left
with no triangle (an isolated droplet) gets NaN. Across a periodic side the particles
are not joined, so the field there is one-sided. No MPI, no HDF5.
"""

from __future__ import annotations

import numpy as np


def speed(vel: np.ndarray) -> np.ndarray:
    """|u| [m/s] float64[n] of velocities float64[n, 2] [m/s]."""
    return np.hypot(vel[:, 0], vel[:, 1])


def triangles(pos: np.ndarray, max_edge: float) -> np.ndarray:
    """int64[t, 3]: the Delaunay triangles of ``pos`` float64[n, 2] [m] whose three edges
    are all at most ``max_edge`` [m] long."""
    from matplotlib.tri import Triangulation

    if len(pos) < 3:
        return np.zeros((0, 3), dtype=np.int64)
    tri = Triangulation(pos[:, 0], pos[:, 1]).triangles.astype(np.int64)
    p = pos[tri]  # [t, 3, 2]
    edge = np.max(np.hypot(*(p - np.roll(p, -1, axis=1)).transpose(2, 0, 1)), axis=1)
    return tri[edge <= max_edge]


def vorticity(pos: np.ndarray, vel: np.ndarray, spacing: float,
              max_edge: float | None = None) -> np.ndarray:
    """ω = ∂v/∂x − ∂u/∂y [1/s] float64[n] at each particle (module docstring).

    pos, vel : float64[n, 2] [m], [m/s]; spacing : the lattice spacing dx [m], which sets
    ``max_edge`` = 2.5 dx unless given."""
    n = len(pos)
    tri = triangles(pos, 2.5 * spacing if max_edge is None else max_edge)
    out = np.full(n, np.nan)
    if len(tri) == 0:
        return out
    x, y = pos[tri, 0], pos[tri, 1]  # [t, 3]
    u, v = vel[tri, 0], vel[tri, 1]
    x1, x2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    y1, y2 = y[:, 1] - y[:, 0], y[:, 2] - y[:, 0]
    det = x1 * y2 - x2 * y1  # twice the signed area
    ok = np.abs(det) > 1e-12 * spacing**2  # collinear points: no gradient
    x1, x2, y1, y2, det = x1[ok], x2[ok], y1[ok], y2[ok], det[ok]
    tri, u, v = tri[ok], u[ok], v[ok]
    u1, u2 = u[:, 1] - u[:, 0], u[:, 2] - u[:, 0]
    v1, v2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    dv_dx = (v1 * y2 - v2 * y1) / det  # the linear interpolant's gradient
    du_dy = (u2 * x1 - u1 * x2) / det
    w = 0.5 * np.abs(det)  # area [m^2]
    omega_area = np.repeat((dv_dx - du_dy) * w, 3)
    area = np.bincount(tri.ravel(), weights=np.repeat(w, 3), minlength=n)
    num = np.bincount(tri.ravel(), weights=omega_area, minlength=n)
    has = area > 0
    out[has] = num[has] / area[has]
    return out

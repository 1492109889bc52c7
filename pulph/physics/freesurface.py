"""Free-surface detection (Marrone et al. 2010) and particle classes (Wang et al. 2019).

docs/method.md §4.1 (two-step test) and §4.2 (classes):

* screening: lambda_i = lambda_min(B_i), B_i = sum_j r_ji (x) grad_i W_ij V_j;
  lambda <= 0.2 is free surface, lambda > 0.75 is interior, in between the
  scan-region ("umbrella") test decides, with the normal n_i = -B_i^-1 sum_j grad_i W_ij V_j;
* classes: FREE (2) from the test, VICINITY (1) = not free but with a free-surface
  neighbour within 2h, INNER (0) otherwise; l_i is the distance to the nearest
  free-surface particle (0 for free-surface particles, inf when none is within 2h).

Wall ghosts count as neighbours. Gather form: only owned rows are written. The loops are
compiled per dimension (:func:`detect_loop`, :func:`classify_loop`); in 3-D B is 3x3 and
the scan region is the 2-D one turned about the normal (:func:`surface_test3`).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from pulph.jit import kernel, loop, prange
from pulph.physics.kernel import kernels
from pulph.physics.linalg import sym3_det, sym3_inverse, sym3_min_eig

INNER = 0
VICINITY = 1
FREE = 2

LAMBDA_FREE = 0.2
LAMBDA_INNER = 0.75


@kernel
def sym2_min_eig(axx, axy, ayy):
    """Smallest eigenvalue of the symmetric 2x2 matrix [[axx, axy], [axy, ayy]]."""
    half_tr = 0.5 * (axx + ayy)
    d = 0.5 * (axx - ayy)
    return half_tr - math.sqrt(d * d + axy * axy)


@kernel
def surface_pair(bxx, bxy, byy, gx, gy, fv, dx, dy):
    """The sums of Marrone's test with one more pair: B += F V r (x) r and
    sum grad W V += F V r, for fv = F(r) V_j and r = (dx, dy) = r_j - r_i."""
    return (bxx + fv * dx * dx, bxy + fv * dx * dy, byy + fv * dy * dy, gx + fv * dx,
            gy + fv * dy)


@kernel
def surface_test(i, start, index, pos, h, bxx, bxy, byy, gx, gy, lam, normal, is_free):
    """Marrone's verdict for row i from its sums B_i = (bxx, bxy, byy) and
    sum_j grad_i W_ij V_j = (gx, gy) (docs/method.md §4.1): writes lam[i], normal[i]
    and is_free[i]. start, index : the CSR lists; pos float64[n, 2] [m]; h [m]. Shared by
    detect_free_surface and loops that make the sums in a pass of their own (ULPH's
    moments)."""
    scan2 = 2.0 * h * h  # (sqrt(2) h)^2
    lm = sym2_min_eig(bxx, bxy, byy)
    det = bxx * byy - bxy * bxy
    if abs(det) > 1e-12:
        nx = -(byy * gx - bxy * gy) / det
        ny = -(-bxy * gx + bxx * gy) / det
    else:
        nx = -gx
        ny = -gy
    nn = math.sqrt(nx * nx + ny * ny)
    if nn > 0.0:
        nx /= nn
        ny /= nn
    lam[i] = lm
    normal[i, 0] = nx
    normal[i, 1] = ny
    if lm <= LAMBDA_FREE:
        is_free[i] = 1
        return
    if lm > LAMBDA_INNER or nn == 0.0:
        is_free[i] = 0
        return
    # scan region: a cone-like umbrella of height h above i along n
    tx = pos[i, 0] + h * nx
    ty = pos[i, 1] + h * ny
    free = 1
    for k in range(start[i], start[i + 1]):
        j = index[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        r2 = dx * dx + dy * dy
        ex = pos[j, 0] - tx
        ey = pos[j, 1] - ty
        if r2 >= scan2:
            if ex * ex + ey * ey < h * h:
                free = 0
                break
        elif abs(nx * ex + ny * ey) + abs(-ny * ex + nx * ey) < h:
            free = 0
            break
    is_free[i] = free


@kernel
def surface_test3(i, start, index, pos, h, b, g, lam, normal, is_free):
    """The 3-D verdict of :func:`surface_test` for row i, from B_i = b (xx, xy, xz, yy, yz,
    zz) and sum_j grad_i W_ij V_j = g (x, y, z). The scan region is the 2-D one turned
    about the normal: within sqrt(2) h of i, the double cone |e.n| + |e - (e.n) n| < h
    about T = r_i + h n (e = r_j - T); beyond it, the ball of radius h about T."""
    bxx, bxy, bxz, byy, byz, bzz = b
    gx, gy, gz = g
    scan2 = 2.0 * h * h
    lm = sym3_min_eig(bxx, bxy, bxz, byy, byz, bzz)
    det = sym3_det(bxx, bxy, bxz, byy, byz, bzz)
    if abs(det) > 1e-12:
        ixx, ixy, ixz, iyy, iyz, izz = sym3_inverse(bxx, bxy, bxz, byy, byz, bzz, 0.0)
        nx = -(ixx * gx + ixy * gy + ixz * gz)
        ny = -(ixy * gx + iyy * gy + iyz * gz)
        nz = -(ixz * gx + iyz * gy + izz * gz)
    else:
        nx = -gx
        ny = -gy
        nz = -gz
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nn > 0.0:
        nx /= nn
        ny /= nn
        nz /= nn
    lam[i] = lm
    normal[i, 0] = nx
    normal[i, 1] = ny
    normal[i, 2] = nz
    if lm <= LAMBDA_FREE:
        is_free[i] = 1
        return
    if lm > LAMBDA_INNER or nn == 0.0:
        is_free[i] = 0
        return
    tx = pos[i, 0] + h * nx
    ty = pos[i, 1] + h * ny
    tz = pos[i, 2] + h * nz
    free = 1
    for k in range(start[i], start[i + 1]):
        j = index[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        dz = pos[j, 2] - pos[i, 2]
        ex = pos[j, 0] - tx
        ey = pos[j, 1] - ty
        ez = pos[j, 2] - tz
        e2 = ex * ex + ey * ey + ez * ez
        if dx * dx + dy * dy + dz * dz >= scan2:
            if e2 < h * h:
                free = 0
                break
        else:
            en = nx * ex + ny * ey + nz * ez
            if abs(en) + math.sqrt(max(e2 - en * en, 0.0)) < h:
                free = 0
                break
    is_free[i] = free


@functools.cache
def detect_loop(dim: int):
    """Marrone's two-step test compiled for dimension ``dim`` (2 or 3)."""
    D3 = dim == 3
    f_dim = kernels(dim)[1]

    @loop
    def detect_free_surface(pairs, st, lam, normal, is_free):
        """Marrone's two-step test for the owned rows (docs/method.md §4.1).

        Parameters
        ----------
        pairs : groups.Pairs; st : groups.Particles (pos, rho, mass read).
        lam : float64[n] out, lambda_min(B_i) (about 1 inside the fluid) [-].
        normal : float64[n, dim] out, unit outward normal estimate (0 when undefined).
        is_free : int8[n] out, 1 for free-surface particles.
        """
        start, index, h = pairs.start, pairs.index, pairs.h
        pos, rho, mass = st.pos, st.rho, st.mass
        rad2 = 2.0 * h
        for i in prange(pairs.n_own):
            bxx = 0.0
            bxy = 0.0
            byy = 0.0
            gx = 0.0
            gy = 0.0
            bxz = 0.0
            byz = 0.0
            bzz = 0.0
            gz = 0.0
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                if D3:
                    dz = pos[j, 2] - pos[i, 2]
                    r = math.sqrt(dx * dx + dy * dy + dz * dz)
                    if r >= rad2:
                        continue
                    fv = f_dim(r, h) * mass[j] / rho[j]
                    bxx, bxy, byy, gx, gy = surface_pair(bxx, bxy, byy, gx, gy, fv, dx, dy)
                    bxz += fv * dx * dz
                    byz += fv * dy * dz
                    bzz += fv * dz * dz
                    gz += fv * dz
                else:
                    r = math.sqrt(dx * dx + dy * dy)
                    if r >= rad2:
                        continue
                    bxx, bxy, byy, gx, gy = surface_pair(bxx, bxy, byy, gx, gy,
                                                         f_dim(r, h) * mass[j] / rho[j],
                                                         dx, dy)
            if D3:
                surface_test3(i, start, index, pos, h, (bxx, bxy, bxz, byy, byz, bzz),
                              (gx, gy, gz), lam, normal, is_free)
            else:
                surface_test(i, start, index, pos, h, bxx, bxy, byy, gx, gy, lam, normal,
                             is_free)

    return detect_free_surface


@functools.cache
def classify_loop(dim: int, surface_normals: bool = False):
    """The classes compiled for dimension ``dim`` (2 or 3); with ``surface_normals`` a
    VICINITY row also takes the normal of its nearest FREE neighbour."""
    D3 = dim == 3
    NORMALS = bool(surface_normals)

    @loop
    def classify(pairs, pos, is_free, cls, dist_free, normal):
        """Classes INNER / VICINITY / FREE and l_i for the owned rows (docs/method.md
        §4.2).

        pairs : groups.Pairs; pos : float64[n, dim] [m]; ``is_free`` int8[n] must be valid
        on every row (owned, halo and ghost).
        cls : int8[n] out; dist_free : float64[n] out, l_i [m] (inf if no FREE within 2h).
        normal : float64[n, dim]; with ``surface_normals`` valid on every row, and a
        VICINITY row's is replaced by its nearest FREE neighbour's (the first in key
        order among equally near ones). A FREE row's normal is only read, so the rows
        can be done in any order. Not touched without.
        """
        start, index, h = pairs.start, pairs.index, pairs.h
        rad2 = 2.0 * h
        for i in prange(pairs.n_own):
            if is_free[i]:
                cls[i] = FREE
                dist_free[i] = 0.0
                continue
            best = np.inf
            nearest = -1
            for k in range(start[i], start[i + 1]):
                j = index[k]
                if is_free[j]:
                    dx = pos[j, 0] - pos[i, 0]
                    dy = pos[j, 1] - pos[i, 1]
                    r2 = dx * dx + dy * dy
                    if D3:
                        dz = pos[j, 2] - pos[i, 2]
                        r2 += dz * dz
                    r = math.sqrt(r2)
                    if r < rad2:
                        if NORMALS and r < best:
                            nearest = j
                        best = min(best, r)
            dist_free[i] = best
            cls[i] = VICINITY if best < np.inf else INNER
            if NORMALS and nearest >= 0:
                for a in range(normal.shape[1]):
                    normal[i, a] = normal[nearest, a]

    return classify


# the 2-D loops under their names of before (the schemes, the tests and the study call them)
detect_free_surface = detect_loop(2)
classify = classify_loop(2)

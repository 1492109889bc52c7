"""Closed forms for small symmetric matrices in the pair loops' rows.

A symmetric 3x3 matrix is passed as its six entries (xx, xy, xz, yy, yz, zz); the 2x2
forms live beside the loops that use them (freesurface.sym2_min_eig, ulph.inverse_sym2).
"""

from __future__ import annotations

import math

import numpy as np

from pulph.jit import kernel


@kernel
def sym3_det(axx, axy, axz, ayy, ayz, azz):
    """Determinant of the symmetric 3x3 matrix."""
    return (axx * (ayy * azz - ayz * ayz) - axy * (axy * azz - ayz * axz)
            + axz * (axy * ayz - ayy * axz))


@kernel
def sym3_min_eig(axx, axy, axz, ayy, ayz, azz):
    """Smallest eigenvalue of the symmetric 3x3 matrix (the trigonometric closed form of
    the characteristic cubic; exact for a diagonal matrix)."""
    off = axy * axy + axz * axz + ayz * ayz
    if off == 0.0:
        return min(axx, ayy, azz)
    q = (axx + ayy + azz) / 3.0
    bxx = axx - q
    byy = ayy - q
    bzz = azz - q
    p = math.sqrt((bxx * bxx + byy * byy + bzz * bzz + 2.0 * off) / 6.0)
    r = 0.5 * sym3_det(bxx, axy, axz, byy, ayz, bzz) / (p * p * p)
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@kernel
def sym3_inverse(axx, axy, axz, ayy, ayz, azz, floor):
    """Inverse of the symmetric 3x3 matrix as its six entries; where it is singular
    (det <= 1e-6 of the cube of its mean eigenvalue) the inverse of its diagonal, each
    entry clipped to at least ``floor``, as inverse_sym2 does in 2-D."""
    cxx = ayy * azz - ayz * ayz
    cxy = axz * ayz - axy * azz
    cxz = axy * ayz - axz * ayy
    det = axx * cxx + axy * cxy + axz * cxz
    m = (axx + ayy + azz) / 3.0
    if not (det > 1e-6 * m * m * m):
        return (1.0 / max(axx, floor), 0.0, 0.0, 1.0 / max(ayy, floor), 0.0,
                1.0 / max(azz, floor))
    inv = 1.0 / det
    return (cxx * inv, cxy * inv, cxz * inv, (axx * azz - axz * axz) * inv,
            (axy * axz - axx * ayz) * inv, (axx * ayy - axy * axy) * inv)


@kernel
def sym3_clamp_eigenvalues(axx, axy, axz, ayy, ayz, azz, lam_min):
    """The symmetric 3x3 matrix with every eigenvalue raised to at least ``lam_min``
    (the 3-D form of ulph.clamp_eigenvalues), its eigenvectors kept.

    The eigenvectors come from cyclic Jacobi rotations (at most 12 sweeps; a sweep
    squares the off-diagonal part once it is small, so 4 or 5 reach round-off): the
    closed form of sym3_min_eig gives the eigenvalues, but its eigenvectors are unstable
    where two eigenvalues are close, which a thin film's M has (two in-plane moments
    alike, one small). A matrix whose eigenvalues are all >= lam_min is returned as it is.
    """
    if not (sym3_min_eig(axx, axy, axz, ayy, ayz, azz) < lam_min):
        return axx, axy, axz, ayy, ayz, azz
    a = np.empty((3, 3))
    a[0, 0] = axx
    a[0, 1] = axy
    a[0, 2] = axz
    a[1, 0] = axy
    a[1, 1] = ayy
    a[1, 2] = ayz
    a[2, 0] = axz
    a[2, 1] = ayz
    a[2, 2] = azz
    v = np.eye(3)
    scale = abs(axx) + abs(ayy) + abs(azz)
    for _ in range(12):
        off = a[0, 1] * a[0, 1] + a[0, 2] * a[0, 2] + a[1, 2] * a[1, 2]
        if not (off > 1e-30 * scale * scale):
            break
        for p in range(2):
            for q in range(p + 1, 3):
                if a[p, q] == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * a[p, q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(3):  # A <- A J (columns p, q)
                    akp = a[k, p]
                    akq = a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(3):  # A <- J^T A (rows p, q)
                    apk = a[p, k]
                    aqk = a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(3):  # V <- V J
                    vkp = v[k, p]
                    vkq = v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    out = np.zeros(6)
    for e in range(3):
        lam = max(a[e, e], lam_min)
        x, y, z = v[0, e], v[1, e], v[2, e]
        out[0] += lam * x * x
        out[1] += lam * x * y
        out[2] += lam * x * z
        out[3] += lam * y * y
        out[4] += lam * y * z
        out[5] += lam * z * z
    return out[0], out[1], out[2], out[3], out[4], out[5]

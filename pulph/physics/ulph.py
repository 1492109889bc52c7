"""Updated Lagrangian particle hydrodynamics with the extended support domain technique.

The paper's Eqs. 2-9 as docs/method.md §2 writes them out. With
W_ij the Wendland C2 kernel, V_j = m_j / rho_j and r_ji = r_j - r_i:

    M_i       = sum_j W_ij r_ji (x) r_ji V_j                                     (Eq. 3)
    M'_i      = diag(M_i) for free-surface and vicinity particles                (Eq. 5)
    <grad f>  = sum_j W_ij (f_j - f_i) M_i^-1 r_ji V_j                           (Eq. 2)
    <grad p>  = sum_j W_ij (p_i M_i^-1 + p_j M_j^-1) r_ji V_j                    (Eq. 4)
    <div u>   = sum_j W_ij (u_j - u_i) . A_i r_ji V_j,  A_i = M_i^-1, or 2/tr(M_i) I
                with the diagonal average (diag_div, the paper's suggestion)     (Eq. 4)
    Mbar_ij   = (M_i^-1 + M_j^-1) / 2   (ESDT; M_i^-1 for the plain 'ulph' scheme)
    <div(rho du)>   = sum_j W_ij (rho_j du_j + rho_i du_i) . Mbar_ij r_ji V_j     (Eq. 9)
    <div(u (x) du)> = sum_j W_ij (u_j (x) du_j + u_i (x) du_i) . Mbar_ij r_ji V_j (Eq. 9)
    Phi_i     = delta h c0 sum_j psi_ij (r_ji . Mbar_ij r_ji) / |r_ji|^2 W_ij V_j (§2.7)
    du_i      = -U 2h sum_j W_ij (1 + chi_ij) Mbar_ij r_ji V_j   (inner)          (Eq. 6)
              = 0                                                 (free surface)
              = -U 2h sum_{|r_ji| < l_i} W_ij chi_ij M_i^-1 r_ji V_j (vicinity)
    chi_ij    = R (W_ij / W(dx))^n                                               (Eq. 7)

    drho/dt = -rho_i <div u> - rho_i <div du> + <div(rho du)> + Phi_i           (Eq. 8)
    du/dt   = -<grad p>/rho_i + <div(u (x) du)> [- u_i <div du>] + F_v/rho_i + g (Eq. 8)

Viscous forms (docs/method.md §2.6): 0 = Monaghan-Cleary with the ULPH weight,
K mu/rho_i sum pi_ij W Mbar r V (K = 8, momentum-conserving); 1 = ULPH Laplacian
nu (2d / tr M_i) sum W (u_j - u_i) V_j (exact for quadratic fields, not conserving).

In the pressure gradient, the divergences, Mbar and the shifting, "M^-1" is the operator
matrix A = (1 - m_iso) M^-1 + m_iso (2 / tr M) I (moments; m_iso = 0 is the seed as
printed), or (1 - m_iso) M^-1 + m_iso Mbar^-1 toward the neighbours' mean M
(smooth_blend, after moments); <grad rho> and <grad u> keep the full M^-1 (exact for
linear fields), and so does the pressure gradient with ``grad_full`` (docs/method.md
§2.3: the blend there turns the hydrostatic gradient of a strained lattice into a
spurious force).
Inverse matrices are stored as (xx, xy, yy) rows: minv float64[n, 3].

The loops are made per set of terms (``MomentTerms``, ``PrepareTerms``, ``RatesTerms``)
when a run starts: a term that is off is not in the compiled loop (no runtime branch), and
each variant is cached on disk.
"""

from __future__ import annotations

import functools
import math
from collections import namedtuple

import numpy as np

from pulph.jit import kernel, loop, prange
from pulph.physics.deltaplus import K_VISC_2D, K_VISC_3D, limit, limit3
from pulph.physics.freesurface import FREE, INNER, VICINITY, surface_pair, surface_test
from pulph.physics.kernel import f_c2, kernels, w_c2, w_c2_r
from pulph.physics.linalg import sym3_clamp_eigenvalues, sym3_inverse

M_FLOOR = 1e-3  # splashed-particle guard: diagonal entries >= M_FLOOR * M_ref


def full_support_moment(h, dim):
    """m_ref = int W r_x^2 dV [m^2], a full support's second moment along any direction:
    (5/18) h^2 in 2-D, (4/15) h^2 in 3-D (Wendland C2; docs/method.md §2.2, §9), the unit
    of M's bounds and floor."""
    return (5.0 / 18.0 if dim == 2 else 4.0 / 15.0) * h ** 2


@kernel
def inverse_sym2(axx, axy, ayy, floor):
    """Inverse of a symmetric 2x2 matrix; falls back to the clipped diagonal if singular."""
    det = axx * ayy - axy * axy
    half = 0.5 * (axx + ayy)
    if not (det > 1e-6 * half * half):
        axy = 0.0
        axx = max(axx, floor)
        ayy = max(ayy, floor)
        det = axx * ayy
    return ayy / det, -axy / det, axx / det


@kernel
def clamp_eigenvalues(axx, axy, ayy, lam_min):
    """A symmetric 2x2 matrix with its eigenvalues raised to at least ``lam_min``.

    M_i's eigenvalues are its second moments along the principal directions. A particle
    whose neighbours are nearly collinear (a film one or two particles thick, the front
    of a jet) has one of them far below a full support's, and M_i^-1 amplifies every
    gradient along that direction by their ratio. Raising it to lam_min bounds the
    amplification at m_full / lam_min and leaves every other matrix unchanged.
    """
    half = 0.5 * (axx + ayy)
    dif = 0.5 * (axx - ayy)
    rad = math.sqrt(dif * dif + axy * axy)
    l2 = half - rad
    if not (l2 < lam_min):
        return axx, axy, ayy
    l1 = max(half + rad, lam_min)
    l2 = lam_min
    if rad > 0.0:
        c2 = 0.5 + 0.5 * dif / rad  # cos^2 of the angle of the first eigenvector
        cs = 0.5 * axy / rad
    else:
        c2 = 1.0
        cs = 0.0
    s2 = 1.0 - c2
    return c2 * l1 + s2 * l2, cs * (l1 - l2), s2 * l1 + c2 * l2


# operator matrices of the owned rows: minv = A_i (the operator matrix of Eq. 4, with M'
# near the surface when m_prime), minv_full = the full M_i^-1, mdiag = (M_xx + M_yy)/2 [m^2]
Matrices = namedtuple("Matrices", "minv minv_full mdiag")
# m_prime : Eq. 5's diagonal M' on free-surface and vicinity rows; iso : m_iso > 0;
# detect : the free-surface detection's sums in the same pass (needs m_prime off: M' reads
# the classes the detection leads to)
MomentTerms = namedtuple("MomentTerms", "m_prime iso detect dim", defaults=(False, 2))
# the detection's outputs (freesurface.detect_free_surface): lam float64[n],
# normal float64[n, 2], is_free int8[n]
SurfaceOut = namedtuple("SurfaceOut", "lam normal is_free")
NO_SURFACE = SurfaceOut(np.zeros(1), np.zeros((1, 2)), np.zeros(1, np.int8))  # unused


@functools.cache
def moments_loop(terms: MomentTerms):
    """The moments loop compiled for ``terms``."""
    M_PRIME = bool(terms.m_prime)
    ISO = bool(terms.iso)
    DETECT = bool(terms.detect)
    D3 = terms.dim == 3
    if DETECT and M_PRIME:
        raise ValueError("M' reads the classes: the detection cannot share its pass")
    if DETECT and D3:
        raise ValueError("the detection shares the moments' pass in 2-D only")
    w_r = kernels(terms.dim)[2]
    DIM = float(terms.dim)

    @loop
    def moments(pairs, st, cls, m_ref, m_iso, eig_min, tr_min, out, surf):
        """M_i^-1 (M'_i^-1 for free-surface and vicinity rows with m_prime), the operator
        matrix A_i and the mean diagonal of M_i (docs/method.md §2.2, §2.3, §9).

        pairs : groups.Pairs; st : groups.Particles (pos, rho, mass read); cls int8[n].
        m_ref : a full support's second moment along any direction, (5/18) h^2 in 2-D,
        (4/15) h^2 in 3-D [m^2], the unit of the bounds and of the splashed-particle floor.
        eig_min : lower bound of M_i's eigenvalues as a fraction of m_ref (0 = none;
        clamp_eigenvalues, linalg.sym3_clamp_eigenvalues).
        tr_min : t, the trace bound as a fraction of a full support's d m_ref (0 = none).
        M_i with tr M_i = T < d t m_ref (a particle with few neighbours all round: a jet's
        tip, a droplet) is scaled by (2 d t m_ref - T) / T, to the trace reflected about
        the bound; its shape and so its directions are kept, tr M_i >= d t m_ref after it,
        and the fewer the neighbours the weaker the operator.
        m_iso : theta in [0, 1], the operator matrix is A_i = (1 - theta) M_i^-1
        + theta (d / tr M_i) I. theta = 0 is Eq. 4 as printed; the anisotropic part of
        M_i^-1 makes the pair force non-central, and at h = 1.35dx it lets the
        near-surface lattice disorder grow without a density response; theta = 1 is the
        scalar (CSPM-like) correction, central but not exact for linear fields. Both the
        pressure gradient and the divergence use A, so the pair stays energy-conjugate.
        out : Matrices, float64[n, 3] (xx, xy, yy) or in 3-D float64[n, 6] (xx, xy, xz,
        yy, yz, zz), the same for minv_full, and float64[n], written on owned rows.
        surf : SurfaceOut, written on owned rows with ``detect`` (2-D: Marrone's test of
        freesurface.detect_free_surface from the same pairs: B_i and sum grad W V, and
        bitwise its result); not touched without.
        """
        start, index, h = pairs.start, pairs.index, pairs.h
        pos, rho, mass = st.pos, st.rho, st.mass
        minv, minv_full, mdiag = out.minv, out.minv_full, out.mdiag
        rad2 = 2.0 * h
        inv_h = 1.0 / h
        floor = M_FLOOR * m_ref
        for i in prange(pairs.n_own):
            mxx = 0.0
            mxy = 0.0
            myy = 0.0
            mxz = 0.0
            myz = 0.0
            mzz = 0.0
            bxx = 0.0
            bxy = 0.0
            byy = 0.0
            gx = 0.0
            gy = 0.0
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                if D3:
                    dz = pos[j, 2] - pos[i, 2]
                    r = math.sqrt(dx * dx + dy * dy + dz * dz)
                else:
                    r = math.sqrt(dx * dx + dy * dy)
                if r >= rad2:
                    continue
                wv = w_r(r, h, inv_h) * mass[j] / rho[j]
                mxx += wv * dx * dx
                mxy += wv * dx * dy
                myy += wv * dy * dy
                if D3:
                    mxz += wv * dx * dz
                    myz += wv * dy * dz
                    mzz += wv * dz * dz
                if DETECT:  # the detection's sums, as detect_free_surface makes them
                    bxx, bxy, byy, gx, gy = surface_pair(
                        bxx, bxy, byy, gx, gy, f_c2(r, h) * mass[j] / rho[j], dx, dy)
            if DETECT:
                surface_test(i, start, index, pos, h, bxx, bxy, byy, gx, gy, surf.lam,
                             surf.normal, surf.is_free)
            if eig_min > 0.0:
                if D3:
                    mxx, mxy, mxz, myy, myz, mzz = sym3_clamp_eigenvalues(
                        mxx, mxy, mxz, myy, myz, mzz, eig_min * m_ref)
                else:
                    mxx, mxy, myy = clamp_eigenvalues(mxx, mxy, myy, eig_min * m_ref)
            if tr_min > 0.0:  # a support with too few neighbours all round: scale M up
                tr = mxx + myy + mzz if D3 else mxx + myy
                if tr < DIM * tr_min * m_ref and tr > 0.0:
                    # reflected about the bound: the fewer the neighbours, the more, and
                    # continuous at the bound (docs/method.md §2.2)
                    sc = (2.0 * DIM * tr_min * m_ref - tr) / tr
                    mxx *= sc
                    mxy *= sc
                    myy *= sc
                    if D3:
                        mxz *= sc
                        myz *= sc
                        mzz *= sc
            if D3:
                mdiag[i] = (mxx + myy + mzz) / 3.0
                a, b, c, d, e, f = sym3_inverse(mxx, mxy, mxz, myy, myz, mzz, floor)
                minv_full[i, 0] = a
                minv_full[i, 1] = b
                minv_full[i, 2] = c
                minv_full[i, 3] = d
                minv_full[i, 4] = e
                minv_full[i, 5] = f
                if M_PRIME and cls[i] != INNER:  # Eq. 5 near the surface
                    a, b, c, d, e, f = sym3_inverse(max(mxx, floor), 0.0, 0.0,
                                                    max(myy, floor), 0.0, max(mzz, floor),
                                                    floor)
                if ISO:
                    s_iso = 3.0 / max(mxx + myy + mzz, 3.0 * floor)
                    a = (1.0 - m_iso) * a + m_iso * s_iso
                    b = (1.0 - m_iso) * b
                    c = (1.0 - m_iso) * c
                    d = (1.0 - m_iso) * d + m_iso * s_iso
                    e = (1.0 - m_iso) * e
                    f = (1.0 - m_iso) * f + m_iso * s_iso
                minv[i, 0] = a
                minv[i, 1] = b
                minv[i, 2] = c
                minv[i, 3] = d
                minv[i, 4] = e
                minv[i, 5] = f
            else:
                mdiag[i] = 0.5 * (mxx + myy)
                a, b, c = inverse_sym2(mxx, mxy, myy, floor)
                minv_full[i, 0] = a
                minv_full[i, 1] = b
                minv_full[i, 2] = c
                if M_PRIME and cls[i] != INNER:  # Eq. 5: the diagonal matrix near the surface
                    mxy = 0.0
                    mxx = max(mxx, floor)
                    myy = max(myy, floor)
                    a, b, c = inverse_sym2(mxx, mxy, myy, floor)
                if ISO:
                    s_iso = 2.0 / max(mxx + myy, 2.0 * floor)
                    a = (1.0 - m_iso) * a + m_iso * s_iso
                    b = (1.0 - m_iso) * b
                    c = (1.0 - m_iso) * c + m_iso * s_iso
                minv[i, 0] = a
                minv[i, 1] = b
                minv[i, 2] = c

    return moments


@loop
def smooth_blend(pairs, st, m_iso, floor, mats):
    """The blend toward the neighbourhood's matrix (``m_iso_ref = smooth``, docs/method.md
    §2.3): A_i = (1 - theta) A_i + theta Mbar_i^-1, with

        Mbar_i = (W(0) V_i M_i + sum_j W_ij V_j M_j) / (W(0) V_i + sum_j W_ij V_j),

    the Shepard average of the neighbours' M (after the bounds; M_j = the inverse of their
    minv_full). On an affinely strained lattice M is the same on every row, so Mbar = M and
    A = M^-1 stays exact for linear fields; only M's grid-scale scatter is blended away.

    pairs : groups.Pairs; st : groups.Particles (pos, rho, mass read).
    m_iso : theta in [0, 1]; floor : the splashed-particle floor M_FLOOR m_ref [m^2].
    mats : Matrices; minv_full read on every row, minv (A_i before the blend, i.e. M_i^-1
    or M'_i^-1) updated on owned rows.
    """
    start, index, h = pairs.start, pairs.index, pairs.h
    pos, rho, mass = st.pos, st.rho, st.mass
    minv, full = mats.minv, mats.minv_full
    rad2 = 2.0 * h
    inv_h = 1.0 / h
    w0 = w_c2(0.0, h)
    m = np.empty_like(full)  # M of every row, inverted once rather than once per pair
    for j in prange(full.shape[0]):
        m[j, 0], m[j, 1], m[j, 2] = inverse_sym2(full[j, 0], full[j, 1], full[j, 2], floor)
    for i in prange(pairs.n_own):
        wv = w0 * mass[i] / rho[i]
        sw = wv
        sxx = wv * m[i, 0]
        sxy = wv * m[i, 1]
        syy = wv * m[i, 2]
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            r = math.sqrt(dx * dx + dy * dy)
            if r >= rad2:
                continue
            wv = w_c2_r(r, h, inv_h) * mass[j] / rho[j]
            sw += wv
            sxx += wv * m[j, 0]
            sxy += wv * m[j, 1]
            syy += wv * m[j, 2]
        a, b, c = inverse_sym2(sxx / sw, sxy / sw, syy / sw, floor)
        minv[i, 0] = (1.0 - m_iso) * minv[i, 0] + m_iso * a
        minv[i, 1] = (1.0 - m_iso) * minv[i, 1] + m_iso * b
        minv[i, 2] = (1.0 - m_iso) * minv[i, 2] + m_iso * c


@kernel
def pair_matrix(minv, i, j, esdt):
    """ESDT pair matrix (M_i^-1 + M_j^-1)/2 as (xx, xy, yy), or M_i^-1 when esdt == 0."""
    if esdt:
        return (0.5 * (minv[i, 0] + minv[j, 0]), 0.5 * (minv[i, 1] + minv[j, 1]),
                0.5 * (minv[i, 2] + minv[j, 2]))
    return minv[i, 0], minv[i, 1], minv[i, 2]


@kernel
def sym3_row(m, i):
    """Row i of a 3-D symmetric-matrix array: (xx, xy, xz, yy, yz, zz)."""
    return m[i, 0], m[i, 1], m[i, 2], m[i, 3], m[i, 4], m[i, 5]


@kernel
def pair_matrix3(minv, i, j, esdt):
    """pair_matrix in 3-D: (xx, xy, xz, yy, yz, zz)."""
    if esdt:
        return (0.5 * (minv[i, 0] + minv[j, 0]), 0.5 * (minv[i, 1] + minv[j, 1]),
                0.5 * (minv[i, 2] + minv[j, 2]), 0.5 * (minv[i, 3] + minv[j, 3]),
                0.5 * (minv[i, 4] + minv[j, 4]), 0.5 * (minv[i, 5] + minv[j, 5]))
    return sym3_row(minv, i)


@functools.cache
def esdt_rows_loop(dim: int):
    """The ESDT rows' loop compiled for ``dim`` (2 or 3)."""
    D3 = dim == 3

    @loop
    def esdt_rows(pairs, pos, cls, esdt_row):
        """Rows that take the inner (ESDT) branch of Eq. 6, once per step (docs/method.md
        §2.5): i and all its neighbours within 2h INNER (cls valid on every row).

        esdt_row : int8[n_own] out, 1 for the ESDT branch. An inner row next to the vicinity
        layer gets 0: its neighbours' truncated supports bias the ESDT sum, so it takes the
        short-range branch (with l_i = inf).
        """
        start, index, h = pairs.start, pairs.index, pairs.h
        rad2sq = 4.0 * h * h
        for i in prange(pairs.n_own):
            ok = 1 if cls[i] == INNER else 0
            if ok:
                for k in range(start[i], start[i + 1]):
                    j = index[k]
                    if cls[j] != INNER:
                        ddx = pos[j, 0] - pos[i, 0]
                        ddy = pos[j, 1] - pos[i, 1]
                        d2 = ddx * ddx + ddy * ddy
                        if D3:
                            ddz = pos[j, 2] - pos[i, 2]
                            d2 += ddz * ddz
                        if d2 < rad2sq:
                            ok = 0
                            break
            esdt_row[i] = ok

    return esdt_rows


esdt_rows = esdt_rows_loop(2)


CHI_TABLE = 4096  # intervals of q = r/h in [0, 2] for the tabulated chi of Eq. 7


def chi_table(h, dx0, r_shift, n_shift, size=CHI_TABLE):
    """chi(q) = R (W(qh) / W(dx0))^n of Eq. 7 at q_k = 2k/size, float64[size + 2].

    The anti-clumping factor depends on r alone, but x**n with the seed's non-integer
    n = 0.4 is a libm pow per pair, which made prepare the costliest ULPH loop (6.5 against
    2.7 ms per call at n = 4 on 10 044 particles). Linear interpolation in this table is
    within 1e-6 of the largest value of chi (tested); the last entry pads the lookup at q -> 2.
    """
    q = np.linspace(0.0, 2.0, size + 1)
    w = np.array([w_c2(x * h, h) for x in q])  # once per run, so a Python loop is fine
    out = np.zeros(size + 2)
    out[:-1] = r_shift * (w / w_c2(dx0, h)) ** n_shift
    return out


@kernel
def chi_lookup(tab, r, h):
    """Linear interpolation of chi_table at r < 2h."""
    x = r * (1.0 / h) * (0.5 * (tab.shape[0] - 2))  # 1/h: made once per loop
    k = int(x)
    f = x - k
    return tab[k] + f * (tab[k + 1] - tab[k])


# what prepare reads besides the state: cls int8[n], dist_free float64[n] (l_i [m]),
# esdt_row int8[n_own] (esdt_rows)
Surface = namedtuple("Surface", "cls dist_free esdt_row")
# esdt : the ESDT pair matrix; gradrho : <grad rho> (the density diffusion reads it);
# gradu : <grad u> (the velocity diffusion reads it); shifting : du of Eq. 6;
# vicinity_chi : vicinity rows shifted by Eq. 6's short-range formula (else not at all)
PrepareTerms = namedtuple("PrepareTerms", "esdt gradrho gradu shifting vicinity_chi dim",
                          defaults=(2,))
# umax : shifting velocity scale U [m/s]; cap : |du| <= cap * umax when cap > 0
PrepareCoefs = namedtuple("PrepareCoefs", "umax cap")
# gradrho float64[n, 2] [kg/m^4], du float64[n, 2] [m/s], gradu float64[n, 4]
# (du/dx, du/dy, dv/dx, dv/dy) [1/s]: written on owned rows where the variant has them
PrepareOut = namedtuple("PrepareOut", "gradrho du gradu")


@functools.cache
def prepare_loop(terms: PrepareTerms):
    """The prepare loop compiled for ``terms``."""
    ESDT = 1 if terms.esdt else 0
    GRADRHO = bool(terms.gradrho)
    GRADU = bool(terms.gradu)
    SHIFTING = bool(terms.shifting)
    VICINITY_CHI = bool(terms.vicinity_chi)
    D3 = terms.dim == 3
    w_r = kernels(terms.dim)[2]

    @loop
    def prepare(pairs, st, mats, surf, chi_tab, c, out):
        """ULPH density gradient, shifting velocity (Eq. 6-7) and velocity gradient (Eq. 2,
        for the velocity diffusion) of the owned rows, in one pass over the pairs
        (docs/method.md §2.4, §2.5).

        mats : Matrices (minv valid on every row; minv_full on owned rows, the matrix of
        <grad rho> and <grad u>, exact for linear fields). surf : Surface. chi_tab :
        chi_table(h, dx, R, n). c : PrepareCoefs. out : PrepareOut (in 3-D gradrho and du
        float64[n, 3], gradu float64[n, 9], du_a/dx_b at 3a + b).
        An INNER row with esdt_row 0 takes the short-range branch of Eq. 6.
        """
        start, index, h = pairs.start, pairs.index, pairs.h
        pos, vel, rho, mass = st.pos, st.vel, st.rho, st.mass
        minv, minv_full = mats.minv, mats.minv_full
        cls, dist_free, esdt_row = surf.cls, surf.dist_free, surf.esdt_row
        gradrho, du, gradu = out.gradrho, out.du, out.gradu
        umax = c.umax
        rad2 = 2.0 * h
        inv_h = 1.0 / h
        for i in prange(pairs.n_own):
            if D3:  # (xx, xy, xz, yy, yz, zz)
                axx, axy, axz, ayy, ayz, azz = sym3_row(minv, i)
                fxx, fxy, fxz, fyy, fyz, fzz = sym3_row(minv_full, i)
            else:
                axx = minv[i, 0]
                axy = minv[i, 1]
                ayy = minv[i, 2]
                fxx = minv_full[i, 0]
                fxy = minv_full[i, 1]
                fyy = minv_full[i, 2]
            sx = 0.0
            sy = 0.0
            shx = 0.0
            shy = 0.0
            g0 = 0.0
            g1 = 0.0
            g2 = 0.0
            g3 = 0.0
            sz = 0.0
            shz = 0.0
            g4 = 0.0
            g5 = 0.0
            g6 = 0.0
            g7 = 0.0
            g8 = 0.0
            ci = cls[i]
            li = dist_free[i]
            if ci == INNER and esdt_row[i] == 0:
                ci = VICINITY
            # Eq. 6's short-range branch: vicinity rows (unless they are not shifted) and
            # the inner rows next to the vicinity layer (l_i = inf there)
            short = ci == VICINITY and (VICINITY_CHI or cls[i] == INNER)
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                if D3:
                    dz = pos[j, 2] - pos[i, 2]
                    r = math.sqrt(dx * dx + dy * dy + dz * dz)
                else:
                    r = math.sqrt(dx * dx + dy * dy)
                if r >= rad2:
                    continue
                w = w_r(r, h, inv_h)
                wv = w * mass[j] / rho[j]
                if D3:  # the full and the operator matrix times r_ji
                    ex = wv * (fxx * dx + fxy * dy + fxz * dz)
                    ey = wv * (fxy * dx + fyy * dy + fyz * dz)
                    ez = wv * (fxz * dx + fyz * dy + fzz * dz)
                    if GRADRHO:
                        drho = rho[j] - rho[i]
                        sx += drho * ex
                        sy += drho * ey
                        sz += drho * ez
                    if GRADU:
                        dux = vel[j, 0] - vel[i, 0]
                        duy = vel[j, 1] - vel[i, 1]
                        duz = vel[j, 2] - vel[i, 2]
                        g0 += dux * ex
                        g1 += dux * ey
                        g2 += dux * ez
                        g3 += duy * ex
                        g4 += duy * ey
                        g5 += duy * ez
                        g6 += duz * ex
                        g7 += duz * ey
                        g8 += duz * ez
                    if SHIFTING:
                        chi = chi_lookup(chi_tab, r, h)
                        if ci == INNER:
                            bxx, bxy, bxz, byy, byz, bzz = pair_matrix3(minv, i, j, ESDT)
                            q = wv * (1.0 + chi)
                            shx += q * (bxx * dx + bxy * dy + bxz * dz)
                            shy += q * (bxy * dx + byy * dy + byz * dz)
                            shz += q * (bxz * dx + byz * dy + bzz * dz)
                        elif short and r < li:
                            q = wv * chi
                            shx += q * (axx * dx + axy * dy + axz * dz)
                            shy += q * (axy * dx + ayy * dy + ayz * dz)
                            shz += q * (axz * dx + ayz * dy + azz * dz)
                    continue
                if GRADRHO:
                    drho = rho[j] - rho[i]
                    sx += wv * drho * (fxx * dx + fxy * dy)
                    sy += wv * drho * (fxy * dx + fyy * dy)
                if GRADU:
                    ex = wv * (fxx * dx + fxy * dy)
                    ey = wv * (fxy * dx + fyy * dy)
                    dux = vel[j, 0] - vel[i, 0]
                    duy = vel[j, 1] - vel[i, 1]
                    g0 += dux * ex
                    g1 += dux * ey
                    g2 += duy * ex
                    g3 += duy * ey
                if SHIFTING:
                    chi = chi_lookup(chi_tab, r, h)
                    if ci == INNER:
                        bxx, bxy, byy = pair_matrix(minv, i, j, ESDT)
                        shx += wv * (1.0 + chi) * (bxx * dx + bxy * dy)
                        shy += wv * (1.0 + chi) * (bxy * dx + byy * dy)
                    elif short and r < li:
                        shx += wv * chi * (axx * dx + axy * dy)
                        shy += wv * chi * (axy * dx + ayy * dy)
            if GRADRHO:
                gradrho[i, 0] = sx
                gradrho[i, 1] = sy
                if D3:
                    gradrho[i, 2] = sz
            if GRADU:
                if D3:
                    gradu[i, 0] = g0
                    gradu[i, 1] = g1
                    gradu[i, 2] = g2
                    gradu[i, 3] = g3
                    gradu[i, 4] = g4
                    gradu[i, 5] = g5
                    gradu[i, 6] = g6
                    gradu[i, 7] = g7
                    gradu[i, 8] = g8
                else:
                    gradu[i, 0] = g0
                    gradu[i, 1] = g1
                    gradu[i, 2] = g2
                    gradu[i, 3] = g3
            if SHIFTING:
                if ci == FREE or (not VICINITY_CHI and cls[i] == VICINITY):
                    du[i, 0] = 0.0
                    du[i, 1] = 0.0
                    if D3:
                        du[i, 2] = 0.0
                elif D3:
                    ux, uy, uz = limit3(-umax * 2.0 * h * shx, -umax * 2.0 * h * shy,
                                        -umax * 2.0 * h * shz, c.cap * umax)
                    du[i, 0] = ux
                    du[i, 1] = uy
                    du[i, 2] = uz
                else:
                    ux, uy = limit(-umax * 2.0 * h * shx, -umax * 2.0 * h * shy,
                                   c.cap * umax)
                    du[i, 0] = ux
                    du[i, 1] = uy

    return prepare


@kernel
def volume_limiter(f_ij, a_i, a_j, bound):
    """Factor in [0, 1] of a pair's mass flux f_ij (into i, from j; f_ji = -f_ij).

    a_i, a_j : the particles' volumes m/rho over dx0^2; bound b > 1. The receiver's volume
    may grow to b and the giver's shrink to 1/b. The factor is 1 while the receiver is below
    b - (b - 1)/3 and the giver above 1/b + (1 - 1/b)/3, and falls linearly to 0 at the
    bounds. It depends on the pair alone, so f_ji is scaled by the same factor and the pair
    still exchanges equal and opposite mass.
    """
    if f_ij > 0.0:
        recv = a_i
        give = a_j
    else:
        recv = a_j
        give = a_i
    hi = bound
    lo = 1.0 / bound
    # linear ramps over the last third of each band: 1 inside, 0 at the bound (the
    # slopes are the same for every pair, so a loop computes them once)
    fr = min(1.0, max(0.0, (hi - recv) * (3.0 / (hi - 1.0))))
    fg = min(1.0, max(0.0, (give - lo) * (3.0 / (1.0 - lo))))
    return fr * fg


# what rates reads besides the state and the matrices: du, gradrho float64[n, 2],
# gradu float64[n, 4], cls int8[n], rho_src float64[n] [kg/m^3] (the density of the
# particle a row stands for: on a ghost its source's, without the hydrostatic correction;
# read by the mass flux, whose pair through a mirror wall is then exactly antisymmetric)
RatesIn = namedtuple("RatesIn", "du gradrho gradu cls rho_src")
# viscous : "none", "mc" (Monaghan-Cleary with the ULPH weight) or "laplacian" (ULPH);
# diffusion : density diffusion (delta > 0); shifting : the shift terms of Eq. 8;
# u_div_du : -u_i <div du>_i; sum_form : Eq. 9's fluxes in the printed sum form (else the
# difference form); diag_div : 2/tr(M) I in div u and div du; esdt : the ESDT pair matrix;
# velocity_diffusion : delta_u > 0; mass_flux : dm/dt of the shifting
# grad_full : the pressure gradient takes the full M^-1 (exact for linear fields), the blend
# A acts in the divergences only; part : "all", or the half of the rates one Stormer-Verlet
# evaluation uses, "momentum" (acc) or "continuity" (drho_dt, dm_dt); the other outputs
# are left as they are
RatesTerms = namedtuple("RatesTerms", "viscous diffusion shifting u_div_du sum_form diag_div "
                        "esdt velocity_diffusion mass_flux grad_full part dim",
                        defaults=(False, "all", 2))
# c0 [m/s], rho0 [kg/m^3], delta [-], mu [Pa s], delta_u [-]
# vol_bound : the mass flux's volume bound b (volume_limiter; 0 = none); v0 = dx0^2 [m^2]
RatesCoefs = namedtuple("RatesCoefs", "c0 rho0 delta mu delta_u vol_bound v0")
# drho_dt float64[n_own] [kg/m^3/s]; acc float64[n_own, 2] [m/s^2] without gravity;
# dm_dt float64[n_own] [kg/m/s] (written with the mass flux only)
RatesOut = namedtuple("RatesOut", "drho_dt acc dm_dt")


@functools.cache
def rates_loop(terms: RatesTerms):
    """The rates loop compiled for ``terms``."""
    if terms.viscous not in ("none", "mc", "laplacian"):
        raise ValueError(f"unknown viscous form {terms.viscous!r}")
    if terms.part not in ("all", "momentum", "continuity"):
        raise ValueError(f"unknown part {terms.part!r}")
    MOM = terms.part != "continuity"  # the statements of each part are those of "all"
    CONT = terms.part != "momentum"
    VISC_MC = terms.viscous == "mc" and MOM
    VISC_LAP = terms.viscous == "laplacian" and MOM
    DIFFUSION = bool(terms.diffusion) and CONT
    SHIFTING = bool(terms.shifting)
    U_DIV_DU = bool(terms.u_div_du) and MOM
    SGN = 1.0 if terms.sum_form else -1.0
    DIAG_DIV = bool(terms.diag_div)
    GRAD_FULL = bool(terms.grad_full)
    ESDT = 1 if terms.esdt else 0
    VEL_DIFF = bool(terms.velocity_diffusion) and MOM
    MASS_FLUX = bool(terms.mass_flux) and SHIFTING and CONT
    D3 = terms.dim == 3
    w_r = kernels(terms.dim)[2]
    K_VISC = K_VISC_3D if D3 else K_VISC_2D

    @loop
    def rates(pairs, st, mats, f, c, out):
        """Continuity and momentum right-hand sides (Eq. 8) of the owned rows, and the mass
        flux (docs/method.md §2.6-§2.9).

        mats : Matrices (minv valid on every row, mdiag on owned rows); f : RatesIn, valid
        on every row where the variant reads it; c : RatesCoefs; out : RatesOut. In 3-D
        the matrices have six columns (xx, xy, xz, yy, yz, zz), gradu nine, and the
        vectors three (module docstring; the same statements with a z term).

        Eq. 9's fluxes <div(rho du)>, <div(u (x) du)>: the sum form as printed, or the
        difference form (j - i): the sum form's 2 rho_i du_i . sum_j W Mbar r_ji V_j is a
        density sink of order rho |du|^2 / (U h) wherever the lattice is disordered.
        Velocity diffusion (not in the paper), the density diffusion's form applied to u,
        a_i += delta_u h c0 sum_j [2 (u_j - u_i) - (G_i + G_j) r_ji] (r.Mbar r)/r^2 W_ij V_j,
        zero for linear velocity fields (G = <grad u>), left out on pairs with a
        free-surface particle (there <grad u> is only first-order).
        Mass flux (not in the paper), dm_i/dt = V_i sum_j W_ij (rho_j du_j + rho_i du_i)
        . Mbar_ij r_ji V_j, always with the pair average Mbar = (A_i + A_j)/2 and rho_src,
        so that every pair, also through a mirror wall, exchanges equal and opposite mass.
        """
        start, index, h = pairs.start, pairs.index, pairs.h
        pos, vel, rho, mass = st.pos, st.vel, st.rho, st.mass
        minv, mdiag = mats.minv, mats.mdiag
        pmat = mats.minv_full if GRAD_FULL else mats.minv  # the pressure gradient's matrix
        du, gradrho, gradu, cls, rho_src = f.du, f.gradrho, f.gradu, f.cls, f.rho_src
        drho_dt, acc, dm_dt = out.drho_dt, out.acc, out.dm_dt
        c0, rho0, mu = c.c0, c.rho0, c.mu
        vol_bound = c.vol_bound
        inv_v0 = 1.0 / c.v0
        rad2 = 2.0 * h
        inv_h = 1.0 / h
        c2 = c0 * c0
        dcoef = c.delta * h * c0
        ucoef = c.delta_u * h * c0
        nu = mu / rho0
        for i in prange(pairs.n_own):
            rhoi = rho[i]
            pi_ = c2 * (rhoi - rho0)
            vol_i = mass[i] / rhoi * inv_v0  # row i's volume over dx0^2 (volume_limiter)
            inv_rhoi = 1.0 / rhoi  # multiplied per pair: a division costs several multiplies
            kmu_i = K_VISC * mu * inv_rhoi
            uix = vel[i, 0]
            uiy = vel[i, 1]
            dix = du[i, 0]
            diy = du[i, 1]
            uiz = 0.0
            diz = 0.0
            dxz = 0.0
            dyz = 0.0
            dzz = 0.0
            if D3:
                uiz = vel[i, 2]
                diz = du[i, 2]
            if DIAG_DIV:
                dxx = 1.0 / mdiag[i]
                dxy = 0.0
                dyy = dxx
                dzz = dxx
            elif D3:
                dxx, dxy, dxz, dyy, dyz, dzz = sym3_row(minv, i)
            else:
                dxx = minv[i, 0]
                dxy = minv[i, 1]
                dyy = minv[i, 2]
            div_u = 0.0
            div_du = 0.0
            div_rdu = 0.0
            mflux = 0.0
            phi = 0.0
            ax = 0.0
            ay = 0.0
            lap_x = 0.0
            lap_y = 0.0
            az = 0.0
            lap_z = 0.0
            for k in range(start[i], start[i + 1]):
                j = index[k]
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                if D3:
                    dz = pos[j, 2] - pos[i, 2]
                    r2 = dx * dx + dy * dy + dz * dz
                    r = math.sqrt(r2)
                    if r >= rad2 or r2 == 0.0:
                        continue
                    inv_r2 = 1.0 / r2
                    vol_j = mass[j] / rho[j]
                    wv = w_r(r, h, inv_h) * vol_j
                    ujx = vel[j, 0]
                    ujy = vel[j, 1]
                    ujz = vel[j, 2]
                    ex = dxx * dx + dxy * dy + dxz * dz
                    ey = dxy * dx + dyy * dy + dyz * dz
                    ez = dxz * dx + dyz * dy + dzz * dz
                    if CONT:
                        div_u += wv * ((ujx - uix) * ex + (ujy - uiy) * ey + (ujz - uiz) * ez)
                    if MOM:
                        pj = c2 * (rho[j] - rho0)
                        px = (pi_ * (pmat[i, 0] * dx + pmat[i, 1] * dy + pmat[i, 2] * dz)
                              + pj * (pmat[j, 0] * dx + pmat[j, 1] * dy + pmat[j, 2] * dz))
                        py = (pi_ * (pmat[i, 1] * dx + pmat[i, 3] * dy + pmat[i, 4] * dz)
                              + pj * (pmat[j, 1] * dx + pmat[j, 3] * dy + pmat[j, 4] * dz))
                        pz = (pi_ * (pmat[i, 2] * dx + pmat[i, 4] * dy + pmat[i, 5] * dz)
                              + pj * (pmat[j, 2] * dx + pmat[j, 4] * dy + pmat[j, 5] * dz))
                        ax -= wv * px * inv_rhoi
                        ay -= wv * py * inv_rhoi
                        az -= wv * pz * inv_rhoi
                    bxx, bxy, bxz, byy, byz, bzz = pair_matrix3(minv, i, j, ESDT)
                    gx = wv * (bxx * dx + bxy * dy + bxz * dz)
                    gy = wv * (bxy * dx + byy * dy + byz * dz)
                    gz = wv * (bxz * dx + byz * dy + bzz * dz)
                    wphi = (dx * gx + dy * gy + dz * gz) * inv_r2
                    if DIFFUSION:
                        psi = 2.0 * (rho[j] - rhoi) - (
                            (gradrho[i, 0] + gradrho[j, 0]) * dx
                            + (gradrho[i, 1] + gradrho[j, 1]) * dy
                            + (gradrho[i, 2] + gradrho[j, 2]) * dz)
                        phi += psi * wphi
                    if VEL_DIFF and not (cls[i] == FREE or cls[j] == FREE):
                        qx = 2.0 * (ujx - uix) - ((gradu[i, 0] + gradu[j, 0]) * dx
                                                  + (gradu[i, 1] + gradu[j, 1]) * dy
                                                  + (gradu[i, 2] + gradu[j, 2]) * dz)
                        qy = 2.0 * (ujy - uiy) - ((gradu[i, 3] + gradu[j, 3]) * dx
                                                  + (gradu[i, 4] + gradu[j, 4]) * dy
                                                  + (gradu[i, 5] + gradu[j, 5]) * dz)
                        qz = 2.0 * (ujz - uiz) - ((gradu[i, 6] + gradu[j, 6]) * dx
                                                  + (gradu[i, 7] + gradu[j, 7]) * dy
                                                  + (gradu[i, 8] + gradu[j, 8]) * dz)
                        ax += ucoef * qx * wphi
                        ay += ucoef * qy * wphi
                        az += ucoef * qz * wphi
                    if VISC_MC:
                        pij = ((ujx - uix) * dx + (ujy - uiy) * dy + (ujz - uiz) * dz) * inv_r2
                        ax += kmu_i * pij * gx
                        ay += kmu_i * pij * gy
                        az += kmu_i * pij * gz
                    if VISC_LAP:
                        lap_x += wv * (ujx - uix)
                        lap_y += wv * (ujy - uiy)
                        lap_z += wv * (ujz - uiz)
                    if SHIFTING:
                        djx = du[j, 0]
                        djy = du[j, 1]
                        djz = du[j, 2]
                        if CONT or U_DIV_DU:
                            div_du += wv * ((djx - dix) * ex + (djy - diy) * ey
                                            + (djz - diz) * ez)
                        dg_i = dix * gx + diy * gy + diz * gz
                        dg_j = djx * gx + djy * gy + djz * gz
                        if CONT:
                            div_rdu += rho[j] * dg_j + SGN * rhoi * dg_i
                        if MOM:
                            ax += ujx * dg_j + SGN * uix * dg_i
                            ay += ujy * dg_j + SGN * uiy * dg_i
                            az += ujz * dg_j + SGN * uiz * dg_i
                        if MASS_FLUX:
                            if not ESDT:  # the flux needs the symmetric pair matrix
                                bxx, bxy, bxz, byy, byz, bzz = pair_matrix3(minv, i, j, 1)
                                gx = wv * (bxx * dx + bxy * dy + bxz * dz)
                                gy = wv * (bxy * dx + byy * dy + byz * dz)
                                gz = wv * (bxz * dx + byz * dy + bzz * dz)
                            fij = (rho_src[j] * (djx * gx + djy * gy + djz * gz)
                                   + rho_src[i] * (dix * gx + diy * gy + diz * gz))
                            if vol_bound > 0.0:
                                fij *= volume_limiter(fij, vol_i, vol_j * inv_v0,
                                                      vol_bound)
                            mflux += fij
                    continue
                r2 = dx * dx + dy * dy
                r = math.sqrt(r2)
                if r >= rad2 or r2 == 0.0:
                    continue
                inv_r2 = 1.0 / r2
                vol_j = mass[j] / rho[j]
                wv = w_r(r, h, inv_h) * vol_j
                ujx = vel[j, 0]
                ujy = vel[j, 1]
                # divergences with A_i (Eq. 4 and text below Eq. 9)
                ex = dxx * dx + dxy * dy
                ey = dxy * dx + dyy * dy
                if CONT:
                    div_u += wv * ((ujx - uix) * ex + (ujy - uiy) * ey)
                if MOM:  # pressure gradient (Eq. 4)
                    pj = c2 * (rho[j] - rho0)
                    px = (pi_ * (pmat[i, 0] * dx + pmat[i, 1] * dy)
                          + pj * (pmat[j, 0] * dx + pmat[j, 1] * dy))
                    py = (pi_ * (pmat[i, 1] * dx + pmat[i, 2] * dy)
                          + pj * (pmat[j, 1] * dx + pmat[j, 2] * dy))
                    ax -= wv * px * inv_rhoi
                    ay -= wv * py * inv_rhoi
                # pair-matrix weight g = W Mbar r V (ESDT)
                bxx, bxy, byy = pair_matrix(minv, i, j, ESDT)
                gx = wv * (bxx * dx + bxy * dy)
                gy = wv * (bxy * dx + byy * dy)
                wphi = (dx * gx + dy * gy) * inv_r2
                if DIFFUSION:
                    psi = 2.0 * (rho[j] - rhoi) - (
                        (gradrho[i, 0] + gradrho[j, 0]) * dx
                        + (gradrho[i, 1] + gradrho[j, 1]) * dy)
                    phi += psi * wphi
                if VEL_DIFF and not (cls[i] == FREE or cls[j] == FREE):
                    qx = 2.0 * (ujx - uix) - ((gradu[i, 0] + gradu[j, 0]) * dx
                                              + (gradu[i, 1] + gradu[j, 1]) * dy)
                    qy = 2.0 * (ujy - uiy) - ((gradu[i, 2] + gradu[j, 2]) * dx
                                              + (gradu[i, 3] + gradu[j, 3]) * dy)
                    ax += ucoef * qx * wphi
                    ay += ucoef * qy * wphi
                if VISC_MC:
                    pij = ((ujx - uix) * dx + (ujy - uiy) * dy) * inv_r2
                    ax += kmu_i * pij * gx
                    ay += kmu_i * pij * gy
                if VISC_LAP:
                    lap_x += wv * (ujx - uix)
                    lap_y += wv * (ujy - uiy)
                if SHIFTING:
                    djx = du[j, 0]
                    djy = du[j, 1]
                    if CONT or U_DIV_DU:
                        div_du += wv * ((djx - dix) * ex + (djy - diy) * ey)
                    dg_i = dix * gx + diy * gy
                    dg_j = djx * gx + djy * gy
                    if CONT:
                        div_rdu += rho[j] * dg_j + SGN * rhoi * dg_i
                    if MOM:
                        ax += ujx * dg_j + SGN * uix * dg_i
                        ay += ujy * dg_j + SGN * uiy * dg_i
                    if MASS_FLUX:
                        if not ESDT:  # the flux needs the symmetric pair matrix
                            bxx, bxy, byy = pair_matrix(minv, i, j, 1)
                            gx = wv * (bxx * dx + bxy * dy)
                            gy = wv * (bxy * dx + byy * dy)
                        fij = (rho_src[j] * (djx * gx + djy * gy)
                               + rho_src[i] * (dix * gx + diy * gy))
                        if vol_bound > 0.0:
                            fij *= volume_limiter(fij, vol_i, vol_j * inv_v0,
                                                  vol_bound)
                        mflux += fij
            if VISC_LAP:
                # 2d / tr(M_i) with tr = d mdiag: 2 / mdiag in 2-D and 3-D
                ax += nu * 2.0 / mdiag[i] * lap_x
                ay += nu * 2.0 / mdiag[i] * lap_y
                if D3:
                    az += nu * 2.0 / mdiag[i] * lap_z
            if SHIFTING and U_DIV_DU:
                ax -= uix * div_du
                ay -= uiy * div_du
                if D3:
                    az -= uiz * div_du
            if CONT:
                drho_dt[i] = -rhoi * div_u - rhoi * div_du + div_rdu + dcoef * phi
            if MOM:
                acc[i, 0] = ax
                acc[i, 1] = ay
                if D3:
                    acc[i, 2] = az
            if MASS_FLUX:
                dm_dt[i] = mass[i] / rhoi * mflux

    return rates

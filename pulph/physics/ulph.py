"""Updated Lagrangian particle hydrodynamics with the extended support domain technique.

Seed paper (Wu, Sun & Huang) Eqs. 2-9, written out in numerics.md §2. With
W_ij the Wendland C2 kernel, V_j = m_j / rho_j and r_ji = r_j - r_i:

    M_i       = sum_j W_ij r_ji (x) r_ji V_j                                     (Eq. 3)
    M'_i      = diag(M_i) for free-surface and vicinity particles                (Eq. 5)
    <grad f>  = sum_j W_ij (f_j - f_i) M_i^-1 r_ji V_j                           (Eq. 2)
    <grad p>  = sum_j W_ij (p_i M_i^-1 + p_j M_j^-1) r_ji V_j                    (Eq. 4)
    <div u>   = sum_j W_ij (u_j - u_i) . A_i r_ji V_j,  A_i = M_i^-1, or 2/tr(M_i) I
                with the diagonal average (seed §II.C, numerics §2.3)            (Eq. 4)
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

Viscous forms (numerics §2.6): 0 = Monaghan-Cleary with the ULPH weight,
K mu/rho_i sum pi_ij W Mbar r V (K = 8, momentum-conserving); 1 = ULPH Laplacian
nu (2d / tr M_i) sum W (u_j - u_i) V_j (exact for quadratic fields, not conserving).

In the pressure gradient, the divergences, Mbar and the shifting, "M^-1" is the operator
matrix A = (1 - m_iso) M^-1 + m_iso (2 / tr M) I (moments; m_iso = 0 is the seed as
printed); <grad rho> and <grad u> keep the full M^-1 (exact for linear fields).
Inverse matrices are stored as (xx, xy, yy) rows: minv float64[n, 3].
"""

from __future__ import annotations

import math

import numpy as np

from pulph.jit import kernel, loop, prange
from pulph.physics.deltaplus import K_VISC_2D, limit
from pulph.physics.freesurface import FREE, INNER, VICINITY
from pulph.physics.kernel import f_c2, w_c2

M_FLOOR = 1e-3  # splashed-particle guard: diagonal entries >= M_FLOOR * M_ref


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


@loop
def moments(n_own, pos, rho, mass, start, index, h, cls, m_ref, m_prime, m_iso, minv,
            minv_full, mdiag):
    """M_i^-1 (M'_i^-1 for free-surface and vicinity rows if m_prime) and mean diag of M_i.

    m_ref : reference moment (5/18) h^2 [m^2] for the splashed-particle floor.
    m_iso : theta in [0, 1], the operator matrix is A_i = (1 - theta) M_i^-1
    + theta (2 / tr M_i) I (docs/ulph_study.md Part 4). theta = 0 is Eq. 4 as printed;
    the anisotropic part of M_i^-1 makes the pair force non-central, and at h = 1.35dx it
    lets the near-surface lattice disorder grow without a density response; theta = 1 is
    the scalar (CSPM-like) correction, central but not exact for linear fields.
    Both the pressure gradient and the divergence use A, so the pair stays energy-conjugate.
    minv : float64[n, 3] out [1/m^2], the matrix A of the operators (M' near the surface);
    minv_full : float64[n, 3] out, the full M^-1 (exact gradients of linear fields, used
    for <grad rho> in the diffusion correction); mdiag : float64[n] out, (M_xx+M_yy)/2 [m^2].
    """
    rad2 = 2.0 * h
    floor = M_FLOOR * m_ref
    for i in prange(n_own):
        mxx = 0.0
        mxy = 0.0
        myy = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            r = math.sqrt(dx * dx + dy * dy)
            if r >= rad2:
                continue
            wv = w_c2(r, h) * mass[j] / rho[j]
            mxx += wv * dx * dx
            mxy += wv * dx * dy
            myy += wv * dy * dy
        mdiag[i] = 0.5 * (mxx + myy)
        a, b, c = inverse_sym2(mxx, mxy, myy, floor)
        minv_full[i, 0] = a
        minv_full[i, 1] = b
        minv_full[i, 2] = c
        if m_prime and cls[i] != INNER:  # Eq. 5: the diagonal matrix near the free surface
            mxy = 0.0
            mxx = max(mxx, floor)
            myy = max(myy, floor)
        a, b, c = inverse_sym2(mxx, mxy, myy, floor)
        if m_iso > 0.0:
            s_iso = 2.0 / max(mxx + myy, 2.0 * floor)
            a = (1.0 - m_iso) * a + m_iso * s_iso
            b = (1.0 - m_iso) * b
            c = (1.0 - m_iso) * c + m_iso * s_iso
        minv[i, 0] = a
        minv[i, 1] = b
        minv[i, 2] = c


@kernel
def pair_matrix(minv, i, j, esdt):
    """ESDT pair matrix (M_i^-1 + M_j^-1)/2 as (xx, xy, yy), or M_i^-1 when esdt == 0."""
    if esdt:
        return (0.5 * (minv[i, 0] + minv[j, 0]), 0.5 * (minv[i, 1] + minv[j, 1]),
                0.5 * (minv[i, 2] + minv[j, 2]))
    return minv[i, 0], minv[i, 1], minv[i, 2]


@loop
def esdt_rows(n_own, pos, start, index, h, cls, strict_inner, esdt_row):
    """Rows that take the inner (ESDT) branch of Eq. 6, once per step.

    strict_inner : 1 for the seed's wording, i and all its neighbours within 2h INNER (cls
    must then be valid on every row); 0 for i alone INNER (numerics.md §2.5).
    esdt_row : int8[n_own] out, 1 for the ESDT branch. An inner row next to the vicinity
    layer gets 0: its neighbours' truncated supports bias the ESDT sum, so it takes the
    short-range branch (with l_i = inf).
    """
    rad2sq = 4.0 * h * h
    for i in prange(n_own):
        ok = 1 if cls[i] == INNER else 0
        if ok and strict_inner:
            for k in range(start[i], start[i + 1]):
                j = index[k]
                if cls[j] != INNER:
                    ddx = pos[j, 0] - pos[i, 0]
                    ddy = pos[j, 1] - pos[i, 1]
                    if ddx * ddx + ddy * ddy < rad2sq:
                        ok = 0
                        break
        esdt_row[i] = ok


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
    x = r / h * (0.5 * (tab.shape[0] - 2))
    k = int(x)
    f = x - k
    return tab[k] + f * (tab[k + 1] - tab[k])


@loop
def prepare(n_own, pos, vel, rho, mass, start, index, h, chi_tab, umax, esdt, cls,
            dist_free, minv, minv_grad, minv_u, want_gradu, cap, esdt_row, normal, project,
            gradrho, du, gradu):
    """ULPH density gradient, shifting velocity (Eq. 6-7) and, with want_gradu = 1, the
    velocity gradient (Eq. 2, for the velocity diffusion) of the owned rows, in one pass
    over the pairs.

    chi_tab : chi_table(h, dx, R, n), the anti-clumping factor of Eq. 7.
    minv must be valid on every row; minv_grad (owned rows) is the matrix of <grad rho>.
    esdt_row : int8[n_own] from esdt_rows, 1 where the inner (ESDT) branch of Eq. 6
    applies; an INNER row with 0 takes the short-range branch. normal, project : with
    project = 1 the shift of
    vicinity rows keeps only its tangential part (I - n n) du, as in delta-plus-SPH; with
    project = 2 vicinity rows are not shifted at all; with project = 3 vicinity rows take
    the inner formula (1 + chi, all neighbours), projected on the tangent (the delta-plus
    rule with the ULPH weight).
    cap : if > 0, |du| is limited to cap * umax
    (numerics.md §2.8, optional). gradrho, du : float64[n, 2] out.
    minv_u : float64[n, 3], the matrix of <grad u> (the full M^-1, exact for linear fields);
    gradu : float64[n, 4] out, (du/dx, du/dy, dv/dx, dv/dy) [1/s], written only when
    want_gradu = 1.
    """
    rad2 = 2.0 * h
    for i in prange(n_own):
        axx = minv[i, 0]
        axy = minv[i, 1]
        ayy = minv[i, 2]
        fxx = minv_grad[i, 0]
        fxy = minv_grad[i, 1]
        fyy = minv_grad[i, 2]
        sx = 0.0
        sy = 0.0
        shx = 0.0
        shy = 0.0
        uxx = minv_u[i, 0]
        uxy = minv_u[i, 1]
        uyy = minv_u[i, 2]
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        g3 = 0.0
        c = cls[i]
        li = dist_free[i]
        if c == INNER and esdt_row[i] == 0:
            c = VICINITY
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            r = math.sqrt(dx * dx + dy * dy)
            if r >= rad2:
                continue
            w = w_c2(r, h)
            wv = w * mass[j] / rho[j]
            gx = axx * dx + axy * dy
            gy = axy * dx + ayy * dy
            drho = rho[j] - rho[i]
            sx += wv * drho * (fxx * dx + fxy * dy)
            sy += wv * drho * (fxy * dx + fyy * dy)
            if want_gradu:
                ex = wv * (uxx * dx + uxy * dy)
                ey = wv * (uxy * dx + uyy * dy)
                dux = vel[j, 0] - vel[i, 0]
                duy = vel[j, 1] - vel[i, 1]
                g0 += dux * ex
                g1 += dux * ey
                g2 += duy * ex
                g3 += duy * ey
            chi = chi_lookup(chi_tab, r, h) if umax > 0.0 else 0.0
            if c == INNER or (project == 3 and c == VICINITY):
                bxx, bxy, byy = pair_matrix(minv, i, j, esdt)
                shx += wv * (1.0 + chi) * (bxx * dx + bxy * dy)
                shy += wv * (1.0 + chi) * (bxy * dx + byy * dy)
            elif c == VICINITY and r < li:
                shx += wv * chi * gx
                shy += wv * chi * gy
        gradrho[i, 0] = sx
        gradrho[i, 1] = sy
        if want_gradu:
            gradu[i, 0] = g0
            gradu[i, 1] = g1
            gradu[i, 2] = g2
            gradu[i, 3] = g3
        if c == FREE:
            du[i, 0] = 0.0
            du[i, 1] = 0.0
        else:
            ux, uy = limit(-umax * 2.0 * h * shx, -umax * 2.0 * h * shy, cap * umax)
            if project == 2 and cls[i] == VICINITY:
                ux = 0.0
                uy = 0.0
            elif project >= 1 and cls[i] == VICINITY:
                nx = normal[i, 0]
                ny = normal[i, 1]
                dot = ux * nx + uy * ny
                ux -= dot * nx
                uy -= dot * ny
            du[i, 0] = ux
            du[i, 1] = uy


@loop
def rates(n_own, pos, vel, rho, mass, du, gradrho, minv, mdiag, cls, start, index, h, c0, rho0,
          delta, mu, visc_form, esdt, diag_div, shift_terms, u_div_du, shift_flux, phi_sph,
          freeze_free, delta_u, du_skip, gradu, mass_flux, rho_src, drho_dt, acc, dm_dt):
    """Continuity and momentum right-hand sides (Eq. 8) of the owned rows, and the mass flux.

    vel, du, gradrho, minv valid on every row; mdiag on owned rows.
    visc_form : 0 Monaghan-Cleary with Mbar, 1 ULPH Laplacian. esdt, diag_div,
    shift_terms, u_div_du : 0/1 switches. shift_flux : 0 for <div(rho du)> and
    <div(u (x) du)> in the sum form of Eq. 9; 1 for the difference form (j - i) on
    free-surface and vicinity rows, where the truncated support makes sum_j W Mbar r_ji V_j
    large and the sum form a spurious source; 2 for the difference form on every row (the
    sum form's 2 rho_i du_i . sum_j W Mbar r_ji V_j is a density sink of order
    rho |du|^2 / (U h) wherever the lattice is disordered).
    phi_sph : 1 to weight the density diffusion with the SPH kernel gradient F_ij V_j (as in
    delta-SPH, §3.3) instead of the ULPH pair weight (r.Mbar r)/r^2 W_ij V_j (§2.7).
    freeze_free : 1 to hold the density of free-surface particles (drho/dt = 0), a
    study switch for a Dirichlet-like surface pressure.
    delta_u : coefficient of the velocity diffusion (not in the seed; docs/ulph_study.md
    Part 3), the density diffusion's form applied to u,
    a_i += delta_u h c0 sum_j [2 (u_j - u_i) - (G_i + G_j) r_ji] (r.Mbar r)/r^2 W_ij V_j,
    zero for linear velocity fields (G = <grad u>, gradu float64[n, 4] valid on every row
    when delta_u > 0); it damps the noise that the bare Eq. 4 pair lets grow at h = 1.35dx.
    du_skip : velocity diffusion pairs left out, 0 none, 1 those with a free-surface
    particle, 2 those with a free-surface or vicinity particle (cls valid on every row
    when du_skip > 0): at the truncated surface rows <grad u> is only first-order and the
    term acts on the wave itself.
    mass_flux : 1 to fill dm_dt [kg/m/s] float64[n_own] with the ALE mass flux of the
    shifting (not in the seed; docs/ulph_study.md Part 5),
    dm_i/dt = V_i sum_j W_ij (rho_j du_j + rho_i du_i) . Mbar_ij r_ji V_j,
    always with the pair average Mbar = (A_i + A_j)/2 and with rho = rho_src float64[n]
    (ghosts: their source's density), so that every pair, also through a mirror wall,
    exchanges equal and opposite mass and sum_i m_i is conserved to round-off. With fixed
    masses a shifted particle carries its mass across the fluid (the potential energy
    sum m g y drifts with the shifting); with this flux the fluid's mass stays where the
    fluid is, to first order. dm_dt is not written when mass_flux = 0.
    drho_dt : float64[n_own]; acc : float64[n_own, 2]
    (without gravity).
    """
    rad2 = 2.0 * h
    c2 = c0 * c0
    dcoef = delta * h * c0
    ucoef = delta_u * h * c0
    nu = mu / rho0
    for i in prange(n_own):
        rhoi = rho[i]
        pi_ = c2 * (rhoi - rho0)
        uix = vel[i, 0]
        uiy = vel[i, 1]
        dix = du[i, 0]
        diy = du[i, 1]
        diff_form = shift_flux == 2 or (shift_flux == 1 and cls[i] != INNER)
        sgn = -1.0 if diff_form else 1.0
        if diag_div:
            dxx = 1.0 / mdiag[i]
            dxy = 0.0
            dyy = dxx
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
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            r2 = dx * dx + dy * dy
            r = math.sqrt(r2)
            if r >= rad2 or r2 == 0.0:
                continue
            wv = w_c2(r, h) * mass[j] / rho[j]
            ujx = vel[j, 0]
            ujy = vel[j, 1]
            # divergences with A_i (Eq. 4 and text below Eq. 9)
            ex = dxx * dx + dxy * dy
            ey = dxy * dx + dyy * dy
            div_u += wv * ((ujx - uix) * ex + (ujy - uiy) * ey)
            # pressure gradient (Eq. 4)
            pj = c2 * (rho[j] - rho0)
            px = (pi_ * (minv[i, 0] * dx + minv[i, 1] * dy)
                  + pj * (minv[j, 0] * dx + minv[j, 1] * dy))
            py = (pi_ * (minv[i, 1] * dx + minv[i, 2] * dy)
                  + pj * (minv[j, 1] * dx + minv[j, 2] * dy))
            ax -= wv * px / rhoi
            ay -= wv * py / rhoi
            # pair-matrix weight g = W Mbar r V (ESDT)
            bxx, bxy, byy = pair_matrix(minv, i, j, esdt)
            gx = wv * (bxx * dx + bxy * dy)
            gy = wv * (bxy * dx + byy * dy)
            psi = 2.0 * (rho[j] - rhoi) - (
                (gradrho[i, 0] + gradrho[j, 0]) * dx + (gradrho[i, 1] + gradrho[j, 1]) * dy)
            wphi = (dx * gx + dy * gy) / r2
            if phi_sph:
                phi += psi * f_c2(r, h) * mass[j] / rho[j]
            else:
                phi += psi * wphi
            skip_u = ((du_skip == 1 and (cls[i] == FREE or cls[j] == FREE))
                      or (du_skip == 2 and (cls[i] != INNER or cls[j] != INNER)))
            if delta_u > 0.0 and not skip_u:
                qx = 2.0 * (ujx - uix) - ((gradu[i, 0] + gradu[j, 0]) * dx
                                          + (gradu[i, 1] + gradu[j, 1]) * dy)
                qy = 2.0 * (ujy - uiy) - ((gradu[i, 2] + gradu[j, 2]) * dx
                                          + (gradu[i, 3] + gradu[j, 3]) * dy)
                ax += ucoef * qx * wphi
                ay += ucoef * qy * wphi
            if mu > 0.0:
                if visc_form == 0:
                    pij = ((ujx - uix) * dx + (ujy - uiy) * dy) / r2
                    ax += K_VISC_2D * mu / rhoi * pij * gx
                    ay += K_VISC_2D * mu / rhoi * pij * gy
                else:
                    lap_x += wv * (ujx - uix)
                    lap_y += wv * (ujy - uiy)
            if shift_terms:
                djx = du[j, 0]
                djy = du[j, 1]
                div_du += wv * ((djx - dix) * ex + (djy - diy) * ey)
                dg_i = dix * gx + diy * gy
                dg_j = djx * gx + djy * gy
                div_rdu += rho[j] * dg_j + sgn * rhoi * dg_i
                ax += ujx * dg_j + sgn * uix * dg_i
                ay += ujy * dg_j + sgn * uiy * dg_i
                if mass_flux:
                    if not esdt:  # the flux needs the symmetric pair matrix
                        bxx, bxy, byy = pair_matrix(minv, i, j, 1)
                        gx = wv * (bxx * dx + bxy * dy)
                        gy = wv * (bxy * dx + byy * dy)
                    mflux += (rho_src[j] * (djx * gx + djy * gy)
                              + rho_src[i] * (dix * gx + diy * gy))
        if mu > 0.0 and visc_form == 1:
            # 2d / tr(M_i) with d = 2 and tr = 2 mdiag
            ax += nu * 2.0 / mdiag[i] * lap_x
            ay += nu * 2.0 / mdiag[i] * lap_y
        if shift_terms and u_div_du:
            ax -= uix * div_du
            ay -= uiy * div_du
        drho_dt[i] = -rhoi * div_u - rhoi * div_du + div_rdu + dcoef * phi
        if freeze_free and cls[i] == FREE:
            drho_dt[i] = 0.0
        acc[i, 0] = ax
        acc[i, 1] = ay
        if mass_flux:
            dm_dt[i] = mass[i] / rhoi * mflux


def mirror_minv(axis, minv):
    """Ghost inverse moment matrix S M^-1 S: the off-diagonal entry changes sign."""
    out = minv.copy()
    out[:, 1] = -minv[:, 1]
    return out

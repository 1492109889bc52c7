"""ULPH operators (the paper's Eqs. 2-5, 9; docs/method.md §2) on perturbed lattices with
periodic images and mirror ghosts, built by the real step machinery on one rank."""

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.neighbours.cells import neighbour_lists
from pulph.physics import freesurface, ulph
from pulph.physics.freesurface import INNER
from pulph.simulation import Simulation
from tests.support import lattice, ulph_moments, ulph_prepare, ulph_rates


def _prepared(scheme="ulph-esdt", seed=0, amp=0.2, field=None):
    case = build_case("standing_wave", ["dx=0.05", f"scheme={scheme}", "h_dx=1.35"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    rng = np.random.default_rng(seed)
    sim.pos += rng.uniform(-amp, amp, sim.pos.shape) * case.dx
    sim._begin_step()
    sim.nb.refresh_state(sim.pos, sim.vel, sim.rho)
    sim._classify()
    loc = sim.nb.loc
    if field is not None:  # a density field at every local row (images and ghosts too)
        loc.rho[:] = field(loc.pos)
    p = sim.nb.pairs
    ulph_moments(loc.n_own, loc.pos, loc.rho, loc.mass, p.start, p.index, sim.h, loc.cls,
                 minv=loc.minv, full=loc.minv_full, mdiag=loc.mdiag, m_ref=5 / 18 * sim.h**2)
    sim.nb.refresh([("minv", "matrix")])
    return sim


def test_gradient_of_a_linear_field_is_exact_across_seam_and_wall():
    sim = _prepared(field=lambda p: 1000.0 + 3.0 * p[:, 0] - 5.0 * p[:, 1])
    loc = sim.nb.loc
    n = loc.n_own
    ulph_prepare(n, loc.pos, loc.vel, loc.rho, loc.mass, sim.nb.pairs.start, sim.nb.pairs.index,
                 sim.h, minv=loc.minv, full=loc.minv_full, cls=loc.cls, gradrho=loc.gradrho,
                 du=loc.du, gradu=loc.gradu, dist_free=loc.dist_free, esdt_row=loc.esdt_row)
    inner = loc.cls[:n] == INNER
    x, y = loc.pos[:n, 0], loc.pos[:n, 1]
    near_seam = inner & ((x < 2 * sim.h) | (x > 2.0 - 2 * sim.h))
    near_wall = inner & (y < 2 * sim.h)
    assert near_seam.sum() > 10 and near_wall.sum() > 10
    err = np.abs(loc.gradrho[:n][inner] - [3.0, -5.0]).max()
    assert err < 1e-10


def test_moment_identity_sum_w_minv_r_outer_r_v_is_identity():
    sim = _prepared(seed=1)
    loc = sim.nb.loc
    worst = 0.0
    start, index = sim.nb.pairs.start, sim.nb.pairs.index
    for i in np.flatnonzero(loc.cls[:loc.n_own] == INNER):
        nb = index[start[i]:start[i + 1]]
        d = loc.pos[nb] - loc.pos[i]
        r = np.hypot(*d.T)
        keep = r < 2 * sim.h
        d, nb, r = d[keep], nb[keep], r[keep]
        from tests.support import w_ref

        wv = w_ref(r, sim.h) * loc.mass[nb] / loc.rho[nb]
        a = np.array([[loc.minv[i, 0], loc.minv[i, 1]], [loc.minv[i, 1], loc.minv[i, 2]]])
        s = np.einsum("k,ka,kb->ab", wv, d @ a.T, d)
        worst = max(worst, np.abs(s - np.eye(2)).max())
    assert worst < 1e-12


def test_ghost_matrices_are_s_m_s_of_their_sources():
    sim = _prepared(seed=2)
    loc = sim.nb.loc
    for g in loc.layers:
        rows = slice(g.first, g.first + len(g.src))
        src = loc.minv[g.src]
        assert np.array_equal(loc.minv[rows][:, [0, 2]], src[:, [0, 2]])
        assert np.array_equal(loc.minv[rows][:, 1], -src[:, 1])
    # and S M S is what a mirrored neighbourhood gives: check on an explicit mirror
    rng = np.random.default_rng(4)
    pts = rng.uniform(-3, 3, (80, 2))
    m = _moment(pts, np.zeros(2), 1.35)
    s = np.diag([1.0, -1.0])
    assert np.allclose(_moment(pts * [1, -1], np.zeros(2), 1.35), s @ m @ s, rtol=1e-13)


def _moment(pts, at, h):
    from tests.support import w_ref

    d = pts - at
    w = w_ref(np.hypot(*d.T), h)
    return np.einsum("k,ka,kb->ab", w, d, d)


def test_esdt_pair_matrix_is_symmetric_in_i_and_j():
    rng = np.random.default_rng(5)
    minv = rng.normal(size=(6, 3))
    for i in range(6):
        for j in range(6):
            assert ulph.pair_matrix(minv, i, j, 1) == ulph.pair_matrix(minv, j, i, 1)
    assert ulph.pair_matrix(minv, 1, 2, 0) == tuple(minv[1])


def _periodic_box(seed, amp=0.15):
    """A 16 x 16 lattice (h = 1.35) perturbed by up to amp spacings, with its 8 periodic
    images, the owned rows first: (rng, n, h, allpos, src, start, index)."""
    rng = np.random.default_rng(seed)
    nside, h, box = 16, 1.35, 16.0
    pos = lattice(nside, centred=False) + rng.uniform(-amp, amp, (nside * nside, 2))
    n = len(pos)
    shifts = [(sx, sy) for sx in (-box, 0, box) for sy in (-box, 0, box)]
    shifts.sort(key=lambda s: s != (0, 0))
    allpos = np.concatenate([pos + s for s in shifts])
    src = np.tile(np.arange(n), 9)
    key = (src * 16 + np.repeat(np.arange(9), n)).astype(np.int64)
    start, index = neighbour_lists(n, allpos, 2 * h, key)
    return rng, n, h, allpos, src, start, index


@pytest.mark.parametrize("esdt", [0, 1])
def test_pressure_and_viscous_pair_forces_conserve_momentum(esdt):
    """The pressure pair force is antisymmetric in both schemes; the viscous one only with
    the symmetric ESDT pair matrix (plain ULPH uses M_i^-1 there), so it is on only then."""
    rng, n, h, allpos, src, start, index = _periodic_box(6)
    rho = (1000.0 * (1 + 0.01 * rng.normal(size=n)))[src]
    vel = rng.normal(size=(n, 2))[src]
    mass = np.full(len(allpos), 1000.0)
    cls = np.zeros(len(allpos), np.int8)
    minv, mdiag = np.zeros((len(allpos), 3)), np.zeros(len(allpos))
    full = np.zeros_like(minv)
    ulph_moments(n, allpos, rho, mass, start, index, h, cls, minv=minv, full=full, mdiag=mdiag)
    minv[n:] = minv[src[n:]]
    du, grad = np.zeros((len(allpos), 2)), rng.normal(size=(n, 2))[src]
    kw = dict(minv=minv, mdiag=mdiag, cls=cls, du=du, gradrho=grad, delta=0.1, esdt=esdt,
              diag_div=True, shifting=True, sum_form=True)
    drho, acc, _ = ulph_rates(n, allpos, vel, rho, mass, start, index, h,
                              mu=0.1 if esdt else 0.0, **kw)
    vol = mass[:n] / rho[:n]
    momentum_rate = (mass[:n, None] * acc).sum(axis=0)
    assert np.abs(momentum_rate).max() < 1e-12 * (mass[:n, None] * np.abs(acc)).sum()
    if esdt:  # ESDT makes the diffusion pair term antisymmetric too: sum V_i Phi_i = 0
        drho, acc, _ = ulph_rates(n, allpos, 0 * vel, rho, mass, start, index, h, **kw)
        assert abs((vol * drho).sum()) < 1e-12 * (vol * np.abs(drho)).sum()


@pytest.mark.parametrize("esdt,m_iso", [(0, 0.0), (1, 0.0), (1, 0.5)])
def test_pressure_work_equals_compression_energy_with_the_same_matrix(esdt, m_iso):
    """Energy pairing (docs/ulph_study.md): with <div u> using the M_i^-1 of the Eq. 4
    pressure gradient, sum m u.a_p = sum V p <div u>, i.e. dEk/dt + dEc/dt = 0 to
    round-off in a periodic box, also with M' rows and with the isotropic blend
    (m_iso). The diagonal average breaks it."""
    rng, n, h, allpos, src, start, index = _periodic_box(7)
    rho = (1000.0 * (1 + 0.01 * rng.normal(size=n)))[src]
    vel = rng.normal(size=(n, 2))[src]
    mass = np.full(len(allpos), 1000.0)
    cls = (rng.uniform(size=n) < 0.3).astype(np.int8)[src]  # some rows take M' (Eq. 5)
    minv, full, mdiag = np.zeros((len(allpos), 3)), np.zeros((len(allpos), 3)), np.ones(n)
    ulph_moments(n, allpos, rho, mass, start, index, h, cls, minv=minv, full=full, mdiag=mdiag,
                 m_iso=m_iso)
    minv[n:] = minv[src[n:]]
    c0, rho0 = 20.0, 1000.0
    p = c0**2 * (rho[:n] - rho0)

    def residual(diag_div):
        drho, acc, _ = ulph_rates(n, allpos, vel, rho, mass, start, index, h, minv=minv,
                                  mdiag=mdiag, cls=cls, c0=c0, rho0=rho0, esdt=esdt,
                                  diag_div=diag_div, u_div_du=False)
        work = mass[:n] * np.einsum("ij,ij->i", vel[:n], acc)  # dEk/dt per particle
        comp = mass[:n] * p / rho[:n] ** 2 * drho  # dEc/dt per particle
        return abs(work.sum() + comp.sum()) / np.abs(work).sum()

    assert residual(0) < 1e-12
    # control: the diagonal average is not energy-conjugate. Here, with a nearly isotropic
    # M, the residual is 1.9e-4, eight orders above round-off; in the anisotropic surface
    # rows of a standing wave it is far larger (docs/ulph_study.md)
    assert residual(1) > 1e-6


def test_isotropic_blend_scales_only_the_anisotropic_part_of_m_inverse():
    """A = (1 - t) M^-1 + t (2 / tr M) I: unchanged where M is isotropic (the interior of an
    unperturbed periodic lattice), and on a perturbed one its deviatoric part is (1 - t)
    times that of M^-1 while its trace follows the blend; the full M^-1 is kept apart."""
    for seed, amp in ((8, 0.0), (9, 1.0)):
        rng, n, h, allpos, src, start, index = _periodic_box(seed)
        if amp == 0.0:
            allpos = np.round(allpos)  # the unperturbed square lattice: M = (tr M / 2) I
        rho = np.full(len(allpos), 1000.0)
        mass = np.full(len(allpos), 1000.0)
        cls = np.zeros(len(allpos), np.int8)
        out = {}
        for t in (0.0, 0.4):
            minv, full, mdiag = (np.zeros((len(allpos), 3)), np.zeros((len(allpos), 3)),
                                 np.zeros(len(allpos)))
            ulph_moments(n, allpos, rho, mass, start, index, h, cls, minv=minv, full=full,
                         mdiag=mdiag, m_prime=False, m_iso=t)
            out[t] = minv[:n].copy(), full[:n].copy(), mdiag[:n].copy()
        (a0, f0, m0), (a1, f1, _) = out[0.0], out[0.4]
        np.testing.assert_array_equal(f0, f1)
        np.testing.assert_array_equal(a0, f0)
        if amp == 0.0:
            np.testing.assert_allclose(a1, a0, rtol=1e-12, atol=1e-14 * np.abs(a0).max())
            continue
        dev0 = np.column_stack([0.5 * (a0[:, 0] - a0[:, 2]), a0[:, 1]])
        dev1 = np.column_stack([0.5 * (a1[:, 0] - a1[:, 2]), a1[:, 1]])
        assert np.abs(dev0).max() > 1e-3 * np.abs(a0).max()  # the lattice is anisotropic
        np.testing.assert_allclose(dev1, 0.6 * dev0, rtol=1e-12, atol=1e-15)
        half_tr = 0.6 * 0.5 * (a0[:, 0] + a0[:, 2]) + 0.4 / m0
        np.testing.assert_allclose(0.5 * (a1[:, 0] + a1[:, 2]), half_tr, rtol=1e-12)


def test_full_matrix_pressure_gradient_is_exact_for_a_linear_field_on_a_strained_lattice():
    """With the isotropic blend in the divergences only (m_iso_grad off), the Eq. 4
    pressure gradient takes the full M^-1 and is exact for a linear pressure on a strained
    lattice (a hydrostatic column under a wave's strain): round-off. With the blend in it
    (the default), it is off by about m_iso times the strain's anisotropy: the force that
    makes the blended wave run fast (docs/results.md, dispersion)."""
    h, c0, rho0 = 1.35, 20.0, 1000.0
    f = np.array([[1.04, 0.02], [0.0, 0.97]])  # an affine strain: M anisotropic, uniform
    pos = lattice(31) @ f.T
    n = len(pos)
    rho = rho0 * (1.0 + 1e-3 * pos[:, 0] - 2e-3 * pos[:, 1])  # p = c0^2 (rho - rho0), linear
    mass = rho * np.linalg.det(f)  # uniform volumes V = m / rho
    start, index = [0], []
    for i in range(n):
        index += [j for j in np.flatnonzero(np.hypot(*(pos - pos[i]).T) < 2 * h) if j != i]
        start.append(len(index))
    start, index = np.array(start), np.array(index)
    cls = np.zeros(n, np.int8)
    minv, full, mdiag = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
    ulph_moments(n, pos, rho, mass, start, index, h, cls, minv=minv, full=full, mdiag=mdiag,
                 m_prime=False, m_iso=0.5)
    want = -c0**2 * rho0 * np.array([1e-3, -2e-3])[None, :] / rho[:, None]
    inner = np.max(np.abs(lattice(31)), axis=1) < 15 - 2 * 2 * h  # rows and neighbours full
    assert inner.sum() > 100
    err = {}
    for grad_full in (True, False):
        _, acc, _ = ulph_rates(n, pos, 0 * pos, rho, mass, start, index, h, minv=minv,
                               mdiag=mdiag, cls=cls, c0=c0, rho0=rho0, full=full,
                               grad_full=grad_full)
        err[grad_full] = np.abs(acc[inner] - want[inner]).max() / np.abs(want).max()
    assert err[True] < 1e-10, err
    assert err[False] > 3e-4, err  # control: the blend is inexact here (measured 1.2e-3)


def test_smooth_reference_blend_is_exact_on_a_strained_lattice_and_acts_on_scatter():
    """The blend toward the neighbours' mean M (m_iso_ref = smooth, docs/method.md §2.3)
    leaves A = M^-1 where M is uniform, so the Eq. 4 pressure gradient of a linear pressure
    on an affinely strained lattice stays exact (round-off, where the isotropic blend is
    off by 1.2e-3); on a lattice with random displacements it moves A by a fraction of
    M^-1's scatter, toward the mean of its neighbours (the scatter shrinks)."""
    from pulph.physics.groups import Pairs, Particles

    h, c0, rho0, t = 1.35, 20.0, 1000.0, 0.5
    for shaken in (False, True):
        f = np.array([[1.04, 0.02], [0.0, 0.97]])
        base = lattice(31)
        if shaken:
            base = base + 0.1 * np.random.default_rng(11).normal(size=base.shape)
        pos = base @ f.T
        n = len(pos)
        rho = rho0 * (1.0 + 1e-3 * pos[:, 0] - 2e-3 * pos[:, 1])
        mass = rho * np.linalg.det(f)
        start, index = [0], []
        for i in range(n):
            index += [j for j in np.flatnonzero(np.hypot(*(pos - pos[i]).T) < 2 * h)
                      if j != i]
            start.append(len(index))
        start, index = np.array(start), np.array(index)
        cls = np.zeros(n, np.int8)
        minv, full, mdiag = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
        ulph_moments(n, pos, rho, mass, start, index, h, cls, minv=minv, full=full,
                     mdiag=mdiag, m_prime=False, m_iso=0.0)
        exact = minv.copy()
        ulph.smooth_blend(Pairs(n, start, index, h), Particles(pos, 0 * pos, rho, mass), t,
                          1e-3, ulph.Matrices(minv, full, mdiag))
        # rows whose neighbours' neighbours have full supports
        inner = np.max(np.abs(lattice(31)), axis=1) < 15 - 3 * 2 * h - 1
        assert inner.sum() > 50
        if not shaken:
            np.testing.assert_allclose(minv[inner], exact[inner], rtol=1e-12)
            want = -c0**2 * rho0 * np.array([1e-3, -2e-3])[None, :] / rho[:, None]
            _, acc, _ = ulph_rates(n, pos, 0 * pos, rho, mass, start, index, h, minv=minv,
                                   mdiag=mdiag, cls=cls, c0=c0, rho0=rho0)
            err = np.abs(acc[inner] - want[inner]).max() / np.abs(want).max()
            assert err < 1e-10, err
        else:
            moved = np.abs(minv[inner] - exact[inner]).max() / np.abs(exact[inner]).max()
            assert moved > 1e-3, moved  # the scatter is there and the blend acts on it
            spread = [np.std(a[inner], axis=0).sum() for a in (exact, minv)]
            assert spread[1] < 0.75 * spread[0], spread


@pytest.mark.parametrize("n_shift", [0.4, 4.0])
def test_tabulated_chi_matches_eq_7(n_shift):
    """chi = R (W / W(dx))^n from the table agrees with the direct formula to 1e-6 of its
    largest value over the whole support, including next to r = 2h where (1 - q/2)^(4n) is
    not smooth (measured: 1.5e-7 at n = 0.4, 5.1e-6 of 8.6 at n = 4)."""
    h, dx0, r_shift = 1.35, 1.0, 0.2
    tab = ulph.chi_table(h, dx0, r_shift, n_shift)
    r = np.concatenate([np.random.default_rng(10).uniform(0.0, 2.0 * h, 20000),
                        2.0 * h * (1.0 - np.logspace(-12, -2, 50)), [0.0]])
    w_dx = 7.0 / (4.0 * np.pi * h * h) * (1 - dx0 / (2 * h)) ** 4 * (2 * dx0 / h + 1)
    q = r / h
    direct = r_shift * (7.0 / (4.0 * np.pi * h * h) * (1 - q / 2) ** 4 * (2 * q + 1) / w_dx
                        ) ** n_shift
    looked = np.array([ulph.chi_lookup(tab, x, h) for x in r])
    assert np.abs(looked - direct).max() < 1e-6 * direct.max()
    assert looked.max() > 0.1  # chi is not trivially small here


def test_difference_form_shift_fluxes_vanish_for_a_uniform_state():
    """du . grad rho and (du . grad) u are zero for uniform rho and u. With the difference
    form of Eq. 9 (shift_flux = 2) and the plain M_i^-1 (no ESDT) the discrete shift terms
    are zero to round-off for any du; the sum form (0) leaves 2 rho du_i . sum W M^-1 r V,
    a density sink (docs/ulph_study.md, Part 3)."""
    rng, n, h, allpos, src, start, index = _periodic_box(8)
    m = len(allpos)
    rho, mass = np.full(m, 1000.0), np.full(m, 1000.0)
    vel = np.tile([0.3, -0.2], (m, 1))
    cls = np.zeros(m, np.int8)
    minv, full, mdiag = np.zeros((m, 3)), np.zeros((m, 3)), np.ones(n)
    ulph_moments(n, allpos, rho, mass, start, index, h, cls, minv=minv, full=full, mdiag=mdiag)
    minv[n:] = minv[src[n:]]
    du = rng.normal(scale=0.01, size=(n, 2))[src]

    def shift_rates(sum_form):
        out = []
        for shifting in (False, True):
            drho, acc, _ = ulph_rates(n, allpos, vel, rho, mass, start, index, h, minv=minv,
                                      mdiag=mdiag, cls=cls, du=du, esdt=False,
                                      shifting=shifting, sum_form=sum_form)
            out.append((drho, acc))
        return out[1][0] - out[0][0], out[1][1] - out[0][1]

    drho, acc = shift_rates(False)
    assert np.abs(drho).max() < 1e-10 and np.abs(acc).max() < 1e-12  # 7e-15, 3e-18 here
    drho_sum, _ = shift_rates(True)
    assert np.abs(drho_sum).max() > 1.0  # kg/m^3/s: 8.6 here, from 2 rho du_i . sum W M^-1 r V


@pytest.mark.parametrize("esdt", [0, 1])
def test_velocity_diffusion_ignores_linear_fields_and_damps_noise(esdt):
    """The velocity diffusion (delta_u) adds nothing for a linear velocity field (its ULPH
    gradient is exact), and for a random field it removes kinetic energy and, with a
    uniform density, conserves momentum to round-off."""
    rng, n, h, allpos, src, start, index = _periodic_box(9)
    m = len(allpos)
    rho, mass = np.full(m, 1000.0), np.full(m, 1000.0)
    cls = np.zeros(m, np.int8)
    minv, full, mdiag = np.zeros((m, 3)), np.zeros((m, 3)), np.ones(n)
    ulph_moments(n, allpos[:m], rho, mass, start, index, h, cls, minv=minv, full=full,
                 mdiag=mdiag)
    minv[n:], full[n:] = minv[src[n:]], full[src[n:]]

    def diffusion(vel):
        gradu = np.zeros((m, 4))
        # <grad u> from the prepare pass (no shifting: umax = 0)
        ulph_prepare(n, allpos, vel, rho, mass, start, index, h, minv=minv, full=full, cls=cls,
                     gradrho=np.zeros((m, 2)), du=np.zeros((m, 2)), gradu=gradu, esdt=esdt,
                     want_gradrho=False, want_gradu=True)
        gradu[n:] = gradu[src[n:]]  # periodic images, as the halo exchange does
        out = []
        for delta_u in (0.0, 0.1):
            _, acc, _ = ulph_rates(n, allpos, vel, rho, mass, start, index, h, minv=minv,
                                   mdiag=mdiag, cls=cls, gradu=gradu, esdt=esdt,
                                   delta_u=delta_u, u_div_du=False)
            out.append(acc)
        return out[1] - out[0]

    # a linear field in the interior only (not periodic): rows away from the box edge
    lin = np.column_stack([0.3 + 0.02 * allpos[:, 0] - 0.05 * allpos[:, 1],
                           -0.1 + 0.04 * allpos[:, 0] + 0.01 * allpos[:, 1]])
    a = diffusion(lin)
    p = allpos[:n]
    inner = np.all((p > 4 * h) & (p < 16.0 - 4 * h), axis=1)
    assert inner.sum() > 20 and np.abs(a[inner]).max() < 1e-12
    noise = rng.normal(size=(n, 2))[src]
    a = diffusion(noise)
    assert (mass[:n] * np.einsum("ij,ij->i", noise[:n], a)).sum() < 0  # dissipative
    if esdt:  # the symmetric pair matrix makes the pair force antisymmetric
        assert np.abs((mass[:n, None] * a).sum(axis=0)).max() < 1e-10 * np.abs(
            mass[:n, None] * a).sum()


def test_velocity_diffusion_skip_leaves_out_free_surface_pairs_symmetrically():
    """The velocity diffusion leaves out the pairs with a free-surface particle: a row
    marked free surface gets none, a row with no free-surface neighbour gets exactly what it
    gets with no surface at all, and the pair force stays antisymmetric (momentum conserved
    to round-off)."""
    rng, n, h, allpos, src, start, index = _periodic_box(11)
    m = len(allpos)
    rho, mass = np.full(m, 1000.0), np.full(m, 1000.0)
    inner = np.zeros(m, np.int8)
    minv, full, mdiag = np.zeros((m, 3)), np.zeros((m, 3)), np.ones(n)
    ulph_moments(n, allpos[:m], rho, mass, start, index, h, inner, minv=minv, full=full,
                 mdiag=mdiag)
    minv[n:], full[n:] = minv[src[n:]], full[src[n:]]
    vel = rng.normal(size=(n, 2))[src]
    gradu = np.zeros((m, 4))
    ulph_prepare(n, allpos, vel, rho, mass, start, index, h, minv=minv, full=full, cls=inner,
                 gradrho=np.zeros((m, 2)), du=np.zeros((m, 2)), gradu=gradu,
                 want_gradrho=False, want_gradu=True)
    gradu[n:] = gradu[src[n:]]
    band = (allpos[:n, 1] > 7.0) & (allpos[:n, 1] < 8.5)  # a "free surface" band
    cls = np.where(band, freesurface.FREE, freesurface.INNER).astype(np.int8)[src]

    def acc_of(delta_u, classes):
        _, acc, _ = ulph_rates(n, allpos, vel, rho, mass, start, index, h, minv=minv,
                               mdiag=mdiag, cls=classes, gradu=gradu, delta_u=delta_u,
                               u_div_du=False)
        return acc

    base = acc_of(0.0, cls)
    a_all, a_skip = acc_of(0.1, inner) - base, acc_of(0.1, cls) - base
    assert np.abs(a_all[band]).min() > 0 and np.all(a_skip[band] == 0.0)
    d = np.abs(allpos[:n, 1, None] - np.array([7.0, 8.5])).min(axis=1)
    far = ~band & (d > 2 * h + 0.2)  # no band particle within the support
    assert far.sum() > 50
    np.testing.assert_array_equal(a_skip[far], a_all[far])
    assert np.abs(a_skip[~band & ~far]).max() > 0  # the band's neighbours: partly skipped
    assert np.abs(a_skip.sum(axis=0)).max() < 1e-10 * np.abs(a_skip).sum()


@pytest.mark.parametrize("esdt", [0, 1])
def test_mass_flux_conserves_mass_and_is_the_divergence_of_rho_du(esdt):
    """The ALE mass flux (mass_flux, docs/ulph_study.md Part 5): every pair exchanges equal
    and opposite mass, so sum dm/dt = 0 to round-off for any du on a perturbed lattice; and
    on a regular lattice, where all M are equal and sum W M^-1 r V = 0, it is V rho div(du)
    exactly for a linear du."""
    def flux(amp, du_of):
        rng, n, h, allpos, src, start, index = _periodic_box(10, amp)
        m = len(allpos)
        rho, mass = np.full(m, 1000.0), np.full(m, 1000.0)
        if amp:  # uneven volumes too
            rho = (1000.0 * (1 + 0.01 * rng.normal(size=n)))[src]
            mass = (1000.0 * (1 + 0.05 * rng.uniform(size=n)))[src]
        cls = np.zeros(m, np.int8)
        minv, full, mdiag = np.zeros((m, 3)), np.zeros((m, 3)), np.ones(n)
        ulph_moments(n, allpos, rho, mass, start, index, h, cls, minv=minv, full=full,
                     mdiag=mdiag, m_iso=0.5)
        minv[n:] = minv[src[n:]]
        du = du_of(rng, allpos, src, n)
        _, _, dm = ulph_rates(n, allpos, 0 * du, rho, mass, start, index, h, minv=minv,
                              mdiag=mdiag, cls=cls, du=du, esdt=esdt, shifting=True,
                              mass_flux=True)
        return n, h, allpos, mass[:n] / rho[:n], rho[:n], dm

    n, h, allpos, vol, rho, dm = flux(0.15, lambda rng, p, src, n: rng.normal(
        scale=0.01, size=(n, 2))[src])
    assert np.all(np.isfinite(dm)) and np.abs(dm).max() > 1e-3
    assert abs(dm.sum()) < 1e-12 * np.abs(dm).sum()
    n, h, allpos, vol, rho, dm = flux(0.0, lambda rng, p, src, n: np.column_stack(
        [0.01 + 0.003 * p[:, 0] - 0.002 * p[:, 1], -0.02 + 0.001 * p[:, 0] + 0.004 * p[:, 1]]))
    p = allpos[:n]
    inner = np.all((p > 4 * h) & (p < 16.0 - 4 * h), axis=1)
    assert inner.sum() > 20
    assert np.abs(dm[inner] - vol[inner] * rho[inner] * 0.007).max() < 1e-10 * 7.0


def test_eigenvalue_bound_raises_only_the_small_eigenvalue_and_keeps_the_directions():
    """clamp_eigenvalues against numpy's eigendecomposition: each eigenvalue below the bound
    is raised to it, the eigenvectors stay, and a matrix above the bound is returned as is."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        q, _ = np.linalg.qr(rng.normal(size=(2, 2)))
        lam = rng.uniform(0.01, 2.0, 2)
        m = q @ np.diag(lam) @ q.T
        bound = rng.uniform(0.05, 1.5)
        out = ulph.clamp_eigenvalues(m[0, 0], m[0, 1], m[1, 1], bound)
        want = q @ np.diag(np.maximum(lam, bound)) @ q.T
        assert np.allclose(out, (want[0, 0], want[0, 1], want[1, 1]), rtol=1e-12, atol=1e-12)
        if lam.min() >= bound:
            assert out == (m[0, 0], m[0, 1], m[1, 1])
    assert ulph.clamp_eigenvalues(0.3, 0.0, 0.3, 0.5) == (0.5, 0.0, 0.5)


def test_eigenvalue_bound_caps_the_amplification_of_a_one_particle_film():
    """A row with its neighbours on one line (a film one particle thick) has a near-singular
    M and an operator matrix far larger than a full support's; with m_eig_min = b no
    eigenvalue of M^-1 exceeds 1 / (b m_ref), while a full-support row is left bitwise."""
    h, dx = 1.35, 1.0
    line = np.column_stack([np.arange(-3.0, 4.0), np.zeros(7)])  # the film, row 3 at 0
    full = lattice(9, centred=True)  # a full support, the middle row at the origin
    m_ref = 5 / 18 * h**2
    for pos, row in ((line, 3), (full, int(np.argmin(np.hypot(*full.T))))):
        n = len(pos)
        start, index = neighbour_lists(n, pos, 2 * h, np.arange(n, dtype=np.int64))
        rho, mass, cls = np.full(n, 1000.0), np.full(n, 1000.0 * dx**2), np.zeros(n, np.int8)
        out = {}
        for b in (0.0, 0.5):
            minv, fullm, mdiag = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
            ulph_moments(n, pos, rho, mass, start, index, h, cls, minv=minv, full=fullm,
                         mdiag=mdiag, m_prime=False, m_iso=0.5, m_ref=m_ref, eig_min=b)
            a = minv[row]
            out[b] = np.linalg.eigvalsh(np.array([[a[0], a[1]], [a[1], a[2]]])).max()
        if pos is line:
            assert out[0.0] * m_ref > 20.0  # unbounded: the floor of inverse_sym2 only
            assert out[0.5] * m_ref <= 2.0 * (1 + 1e-12)
        else:
            assert out[0.5] == out[0.0] and out[0.0] * m_ref < 1.1


def test_bounded_mass_flux_still_conserves_mass_and_stops_at_the_bound():
    """mass_bound scales each pair's flux by a factor of the pair alone: sum dm/dt = 0 to
    round-off when it acts, and a particle at the bound receives (or gives) nothing."""
    rng, n, h, allpos, src, start, index = _periodic_box(11, 0.15)
    m = len(allpos)
    rho = (1000.0 * (1 + 0.01 * rng.normal(size=n)))[src]
    vol = rng.uniform(0.6, 1.6, n)  # volumes m / rho over dx^2 = 1, some beyond the bounds
    mass = (rho[:n] * vol)[src]
    cls = np.zeros(m, np.int8)
    minv, full, mdiag = np.zeros((m, 3)), np.zeros((m, 3)), np.ones(n)
    ulph_moments(n, allpos, rho, mass, start, index, h, cls, minv=minv, full=full,
                 mdiag=mdiag, m_iso=0.5)
    minv[n:] = minv[src[n:]]
    du = rng.normal(scale=0.01, size=(n, 2))[src]
    kw = dict(minv=minv, mdiag=mdiag, cls=cls, du=du, shifting=True, mass_flux=True)
    _, _, free = ulph_rates(n, allpos, 0 * du, rho, mass, start, index, h, **kw)
    _, _, dm = ulph_rates(n, allpos, 0 * du, rho, mass, start, index, h, mass_bound=1.5,
                          **kw)
    assert np.abs(dm - free).max() > 1e-3 * np.abs(free).max()  # the bound acts
    assert abs(dm.sum()) < 1e-12 * np.abs(dm).sum()
    big, small = vol >= 1.5, vol <= 1 / 1.5
    assert big.any() and small.any()
    assert np.all(dm[big] <= 0.0) and np.all(dm[small] >= 0.0)


def test_trace_bound_weakens_a_sparse_support_and_leaves_a_flat_surface_alone():
    """m_tr_min = t: a row whose tr M is below 2 t m_ref (here a tight cluster of four, a
    droplet) gets M scaled to the trace reflected about the bound, 4 t m_ref - tr M, with
    its shape kept; a row of a flat free surface (tr M = 1.24 m_ref on the hex lattice) and
    a full support are left bitwise at t = 0.6."""
    h, dx, t = 1.35, 1.0, 0.6
    m_ref = 5 / 18 * h**2
    cluster = np.array([[0.0, 0.0], [0.3, 0.05], [-0.1, 0.35], [0.25, -0.3]])
    hexpos = []
    for iy in range(8):  # a hex lattice below y = 0 (the surface row at y = 0)
        for ix in range(-8, 9):
            hexpos.append((ix + 0.5 * (iy % 2), -iy * np.sqrt(3) / 2))
    hexpos = np.array(hexpos) * (2 / np.sqrt(3)) ** 0.5  # cell area dx^2
    full = lattice(9, centred=True)
    rows = {"cluster": (cluster, 0), "surface": (hexpos, 8),
            "full": (full, int(np.argmin(np.hypot(*full.T))))}
    for name, (pos, row) in rows.items():
        n = len(pos)
        start, index = neighbour_lists(n, pos, 2 * h, np.arange(n, dtype=np.int64))
        rho, mass, cls = np.full(n, 1000.0), np.full(n, 1000.0 * dx**2), np.zeros(n, np.int8)
        got = {}
        for bound in (0.0, t):
            minv, fullm, mdiag = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n)
            ulph_moments(n, pos, rho, mass, start, index, h, cls, minv=minv, full=fullm,
                         mdiag=mdiag, m_prime=False, m_iso=0.0, m_ref=m_ref, tr_min=bound)
            got[bound] = (fullm[row].copy(), 2 * mdiag[row])
        (a0, tr0), (a1, tr1) = got[0.0], got[t]
        if name == "cluster":
            assert tr0 < 0.2 * m_ref  # four particles within 0.5dx: a tiny second moment
            assert abs(tr1 - (4 * t * m_ref - tr0)) < 1e-12 * m_ref
            assert np.allclose(a1, a0 * tr0 / tr1, rtol=1e-12)  # scaled, not turned
            big = [np.linalg.eigvalsh(np.array([[a[0], a[1]], [a[1], a[2]]])).max() * m_ref
                   for a in (a0, a1)]
            assert big[0] > 15.0 and big[1] < 2.0  # from a 1/tr blow-up to a bounded one
        else:
            assert tr0 > 2 * t * m_ref and np.array_equal(a0, a1)
            if name == "surface":
                assert 1.1 * m_ref < tr0 < 1.4 * m_ref

"""ULPH's loops in 3-D (docs/method.md §2, §9) on a cubic lattice (dx = 1) against the
continuum: M of a full support is (4/15) h^2 I, the gradients of Eq. 2 and the divergence
and pressure gradient of Eq. 4 are exact for linear fields, the ULPH Laplacian is exact
for a quadratic one, the Monaghan-Cleary term (K = 10) is within the lattice sums' error,
and the bounds on M act on a one-layer film as in 2-D."""

import numpy as np
import pytest

from pulph.neighbours.cells import neighbour_lists
from pulph.physics import ulph
from pulph.physics.freesurface import INNER
from tests.support import pairs_of, particles_of

M_REF_3D = 4.0 / 15.0  # a full support's second moment over h^2


def block(n):
    g = np.arange(n, dtype=float) - n // 2
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)


def inside(pos, margin):
    """Rows at least ``margin`` from the block's faces."""
    return np.all(np.abs(pos) <= pos.max() - margin, axis=1)


def operators(pos, h, rho, vel, *, mu=0.0, viscous="mc", m_iso=0.0, eig_min=0.0,
              tr_min=0.0, c0=20.0, rho0=1000.0):
    """(minv, mdiag, gradrho, gradu, drho, acc) of every row, ESDT pair matrix, no
    shifting or diffusion."""
    n = len(pos)
    start, index = neighbour_lists(n, pos, 2 * h, np.arange(n, dtype=np.int64))
    pairs = pairs_of(n, start, index, h)
    mass = rho * 1.0
    st = particles_of(pos, vel, rho, mass)
    cls = np.full(n, INNER, np.int8)
    minv, full, mdiag = np.zeros((n, 6)), np.zeros((n, 6)), np.zeros(n)
    mats = ulph.Matrices(minv, full, mdiag)
    ulph.moments_loop(ulph.MomentTerms(False, m_iso > 0, False, 3))(
        pairs, st, cls, M_REF_3D * h * h, float(m_iso), float(eig_min), float(tr_min), mats,
        ulph.NO_SURFACE)
    gradrho, du, gradu = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 9))
    ulph.prepare_loop(ulph.PrepareTerms(esdt=True, gradrho=True, gradu=True, shifting=False,
                                        vicinity_chi=False, dim=3))(
        pairs, st, mats, ulph.Surface(cls, np.full(n, np.inf), np.ones(n, np.int8)),
        ulph.chi_table(h, 1.0, 0.2, 0.4), ulph.PrepareCoefs(0.0, 0.0),
        ulph.PrepareOut(gradrho, du, gradu))
    terms = ulph.RatesTerms(viscous=viscous if mu > 0 else "none", diffusion=False,
                            shifting=False, u_div_du=True, sum_form=False, diag_div=False,
                            esdt=True, velocity_diffusion=False, mass_flux=False, dim=3)
    drho, acc = np.zeros(n), np.zeros((n, 3))
    ulph.rates_loop(terms)(pairs, st, mats,
                           ulph.RatesIn(du, gradrho, gradu, cls, rho),
                           ulph.RatesCoefs(c0, rho0, 0.0, mu, 0.0, 0.0, 1.0),
                           ulph.RatesOut(drho, acc, np.zeros(n)))
    return minv, mdiag, gradrho, gradu, drho, acc


def test_full_support_moment_is_the_3d_constant():
    h = 2.0
    pos = block(11)
    _, mdiag, *_ = operators(pos, h, np.full(len(pos), 1000.0), np.zeros_like(pos))
    centre = inside(pos, 2 * h)
    # the lattice sum against the integral (4/15) h^2 (its quadrature error at h = 2dx)
    assert np.allclose(mdiag[centre] / (M_REF_3D * h * h), 1.0, atol=2e-3)


@pytest.mark.parametrize("h", [1.35, 2.0])
def test_gradients_and_divergence_are_exact_for_linear_fields(h):
    pos = block(11)
    n = len(pos)
    k = np.array([0.3, -0.2, 0.5])
    g = np.array([[0.02, -0.01, 0.03], [0.005, -0.04, 0.01], [-0.02, 0.015, 0.03]])
    rho = 1000.0 + pos @ k
    vel = pos @ g.T  # u = G r
    _, _, gradrho, gradu, drho, _ = operators(pos, h, rho, vel)
    # Eq. 2 with the full M^-1: every row with a full-rank M, edges included
    assert np.allclose(gradrho, k, rtol=0, atol=1e-9)
    assert np.allclose(gradu, np.broadcast_to(g.ravel(), (n, 9)), rtol=0, atol=1e-12)
    # the divergence of Eq. 4 with A_i = M_i^-1
    assert np.allclose(drho, -rho * np.trace(g), rtol=1e-11)


@pytest.mark.parametrize("m_iso", [0.0, 0.5])
def test_pressure_gradient_is_exact_for_a_linear_pressure(m_iso):
    """Where i and its neighbours have full supports M is the same (and isotropic on the
    cubic lattice, so the blend leaves it): -<grad p>/rho to round-off."""
    h, c0, rho0, k = 1.35, 20.0, 1000.0, 1e-3
    pos = block(13)
    rho = rho0 + k * pos[:, 2]
    _, _, _, _, _, acc = operators(pos, h, rho, np.zeros_like(pos), m_iso=m_iso, c0=c0,
                                   rho0=rho0)
    centre = inside(pos, 4 * h)
    want = -c0 * c0 * k / rho[centre]
    assert np.allclose(acc[centre, 2], want, rtol=1e-10)
    assert np.abs(acc[centre][:, :2]).max() < 1e-10 * abs(want).max()


def test_viscous_terms_against_the_laplacian():
    """u = (y^2, 0, 0) 1e-3: nu lap u = (2e-3 nu, 0, 0). The ULPH Laplacian (2/mdiag in
    2-D and 3-D) is exact on the cubic lattice; the Monaghan-Cleary form with K = 10 is
    within 3 % at h = 2dx (measured -1.8 %), on rows whose neighbours have full supports
    too (the ESDT pair matrix averages theirs)."""
    mu, rho0 = 1.0, 1000.0
    pos = block(19)
    rho = np.full(len(pos), rho0)
    vel = np.zeros_like(pos)
    vel[:, 0] = 1e-3 * pos[:, 1] ** 2
    want = mu / rho0 * 2e-3
    for viscous, h, tol in (("laplacian", 1.35, 1e-10), ("mc", 2.0, 0.03)):
        *_, acc = operators(pos, h, rho, vel, mu=mu, viscous=viscous)
        centre = inside(pos, 4 * h)
        assert np.allclose(acc[centre, 0], want, rtol=tol), (viscous, acc[centre, 0].min(),
                                                            acc[centre, 0].max())
        assert np.abs(acc[centre][:, 1:]).max() < 1e-9 * want


def test_bounds_on_a_one_layer_film():
    """A film one particle thick (z = 0): M_zz = 0. The eigenvalue bound raises it to
    eig_min m_ref and leaves the in-plane entries, so A stays finite and the film's
    in-plane gradient exact. The in-plane trace of a 3-D support cut to a plane is below
    the trace bound, which then scales the whole M up to at least d t m_ref, keeping its
    shape (docs/method.md §2.2)."""
    h = 1.35
    g = np.arange(11, dtype=float) - 5
    x, y = np.meshgrid(g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    rho = 1000.0 + 0.3 * pos[:, 0]
    m_ref = M_REF_3D * h * h
    centre = np.all(np.abs(pos[:, :2]) <= 5 - 2 * h, axis=1)
    minv, _, gradrho, *_ = operators(pos, h, rho, np.zeros_like(pos), eig_min=0.4)
    assert np.abs(minv[centre][:, [1, 2, 4]]).max() < 1e-12  # M is diagonal there
    m_eig = 1.0 / minv[centre][:, [0, 3, 5]]
    assert np.allclose(m_eig[:, 2], 0.4 * m_ref, rtol=1e-12)
    assert np.allclose(gradrho[centre], [0.3, 0.0, 0.0], atol=1e-9)
    minv, *_ = operators(pos, h, rho, np.zeros_like(pos), eig_min=0.4, tr_min=0.6)
    m_both = 1.0 / minv[centre][:, [0, 3, 5]]
    assert np.all(m_eig.sum(axis=1) < 3 * 0.6 * m_ref)  # the bound acts
    assert np.all(m_both.sum(axis=1) >= 3 * 0.6 * m_ref * (1 - 1e-12))
    assert np.allclose(m_both / m_both[:, :1], m_eig / m_eig[:, :1], rtol=1e-12)

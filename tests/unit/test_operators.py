"""delta-plus-SPH operators and the free-surface detection on lattices (docs/method.md
§1, §3, §4)."""

import numpy as np
import pytest

from pulph.neighbours.cells import neighbour_lists
from pulph.physics import freesurface
from tests.support import (
    deltaplus_prepare,
    deltaplus_rates,
    half_space_lattice,
    lattice,
    pairs_of,
    particles_of,
)


def _fields(pos, rho=1000.0):
    n = len(pos)
    rho = np.full(n, rho) if np.isscalar(rho) else rho
    mass = rho * 1.0  # dx = 1, V = 1
    return rho, mass


def _detect(pos, h, n_own=None):
    n_own = len(pos) if n_own is None else n_own
    rho, mass = _fields(pos)
    start, index = neighbour_lists(n_own, pos, 2 * h, np.arange(len(pos), dtype=np.int64))
    lam = np.zeros(len(pos))
    normal = np.zeros((len(pos), 2))
    free = np.zeros(len(pos), np.int8)
    freesurface.detect_free_surface(pairs_of(n_own, start, index, h),
                                    particles_of(pos, None, rho, mass), lam, normal, free)
    return lam, normal, free, start, index


@pytest.mark.parametrize("h,rows", [(1.35, (0.491, 0.890, 0.983)),
                                    (2.0, (0.500, 0.700, 0.943))])
def test_lambda_on_a_flat_surface_matches_reference(h, rows):
    pos = half_space_lattice(h, rows=14, cols=15)
    lam, normal, free, _, _ = _detect(pos, h)
    centre = np.abs(pos[:, 0]) < 0.5
    for k, expected in enumerate(rows):
        sel = centre & (np.abs(pos[:, 1] + k) < 0.5)
        assert lam[sel][0] == pytest.approx(expected, abs=5e-4)
    # the surface normal points up, out of the fluid
    top = centre & (pos[:, 1] == 0)
    assert normal[top][0] == pytest.approx([0.0, 1.0], abs=1e-12)


@pytest.mark.parametrize("h", [1.35, 2.0])
def test_flat_surface_classes(h):
    pos = half_space_lattice(h, rows=14, cols=15)
    inner = np.abs(pos[:, 0]) <= 3  # away from the lattice's side edges
    inner &= pos[:, 1] > -9  # and from its bottom edge
    lam, normal, free, start, index = _detect(pos, h)
    assert np.all(free[inner & (pos[:, 1] == 0)] == 1)
    assert np.all(free[inner & (pos[:, 1] < 0)] == 0)
    cls = np.zeros(len(pos), np.int8)
    dist = np.zeros(len(pos))
    freesurface.classify(pairs_of(len(pos), start, index, h), pos, free, cls, dist,
                         np.zeros((len(pos), 2)))
    depth = -pos[:, 1]
    assert np.all(cls[inner & (depth == 0)] == freesurface.FREE)
    assert np.all(cls[inner & (depth > 0) & (depth < 2 * h)] == freesurface.VICINITY)
    assert np.all(cls[inner & (depth >= 2 * h)] == freesurface.INNER)
    assert np.allclose(dist[inner & (depth > 0) & (depth < 2 * h)],
                       depth[inner & (depth > 0) & (depth < 2 * h)])


@pytest.mark.parametrize("h", [1.35, 2.0])
def test_vicinity_rows_can_take_the_surface_normal(h):
    """With surface_normals a vicinity row's normal is its nearest free-surface row's: on a
    flat surface (0, 1) to round-off. Its own estimate -B^-1 sum grad W V, where its
    support is full, is a unit vector in a direction of round-off (docs/method.md §3.4)."""
    pos = half_space_lattice(h, rows=14, cols=15)
    inner = (np.abs(pos[:, 0]) <= 3) & (pos[:, 1] > -9)
    _, normal, free, start, index = _detect(pos, h)
    own = normal.copy()
    cls = np.zeros(len(pos), np.int8)
    dist = np.zeros(len(pos))
    freesurface.classify_loop(2, True)(pairs_of(len(pos), start, index, h), pos, free, cls,
                                       dist, normal)
    near = inner & (cls == freesurface.VICINITY)
    assert near.sum() > 0
    assert np.allclose(normal[near], [0.0, 1.0], atol=1e-12)
    rest = cls != freesurface.VICINITY
    assert np.array_equal(normal[rest], own[rest])


def test_disc_boundary_is_free_surface():
    pos = lattice(31)
    pos = pos[np.hypot(*pos.T) < 12.0]
    lam, normal, free, _, _ = _detect(pos, 1.35)
    r = np.hypot(*pos.T)
    assert np.all(free[r < 9.0] == 0)
    outer = r > 11.0
    # every outermost-ring particle whose outward neighbour is missing is free
    assert free[outer].mean() > 0.9
    radial = pos[outer] / r[outer, None]
    assert np.all(np.einsum("ij,ij->i", normal[outer][free[outer] == 1],
                            radial[free[outer] == 1]) > 0.7)


def _prepare(pos, rho, h, n_own):
    _, mass = _fields(pos, rho)
    start, index = neighbour_lists(n_own, pos, 2 * h, np.arange(len(pos), dtype=np.int64))
    n = len(pos)
    cls = np.zeros(n, np.int8)
    grad, du = np.zeros((n, 2)), np.zeros((n, 2))
    deltaplus_prepare(n_own, pos, rho, mass, start, index, h, cls=cls, normal=np.zeros((n, 2)),
                      gradrho=grad, du=du, umax=0.5)
    return grad, du, mass, start, index


def test_renormalised_density_gradient_is_exact_for_linear_fields():
    rng = np.random.default_rng(3)
    pos = lattice(15) + rng.uniform(-0.2, 0.2, size=(225, 2))
    rho = 1000.0 + 3.0 * pos[:, 0] - 7.0 * pos[:, 1]
    interior = np.flatnonzero(np.max(np.abs(pos), axis=1) < 3.5)
    order = np.concatenate([interior, np.setdiff1d(np.arange(225), interior)])
    grad, du, *_ = _prepare(pos[order], rho[order], 1.35, len(interior))
    assert np.allclose(grad[:len(interior)], [3.0, -7.0], atol=1e-9)


def test_shifting_vanishes_on_a_uniform_lattice_and_pushes_into_gaps():
    pos = lattice(15)
    c = len(pos) // 2
    grad, du, *_ = _prepare(pos, np.full(225, 1000.0), 1.35, len(pos))
    assert np.abs(du[c]).max() < 1e-12
    # remove the right neighbour: i is pushed towards the gap (+x)
    keep = np.ones(225, bool)
    keep[c + 15] = False
    p2 = pos[keep]
    i = int(np.flatnonzero(np.all(p2 == pos[c], axis=1))[0])
    grad, du, *_ = _prepare(p2, np.full(len(p2), 1000.0), 1.35, len(p2))
    assert du[i, 0] > 0 and abs(du[i, 1]) < 1e-12


def test_pair_forces_conserve_momentum_to_round_off():
    """Periodic box: pressure and viscous pair terms are antisymmetric (no shifting)."""
    rng = np.random.default_rng(5)
    nside, h, box = 16, 1.6, 16.0
    pos = lattice(nside, centred=False) + rng.uniform(-0.15, 0.15, (nside * nside, 2))
    n = len(pos)
    vel = rng.normal(size=(n, 2))
    rho = 1000.0 * (1 + 0.01 * rng.normal(size=n))
    # periodic images as extra rows
    img, src = [], []
    for sx in (-box, 0, box):
        for sy in (-box, 0, box):
            if sx == 0 and sy == 0:
                continue
            img.append(pos + [sx, sy])
            src.append(np.arange(n))
    allpos = np.concatenate([pos] + img)
    srcs = np.concatenate([np.arange(n)] + src)
    key = (srcs * 16 + np.repeat(np.arange(9), n)).astype(np.int64)
    start, index = neighbour_lists(n, allpos, 2 * h, key)
    arho, avel = rho[srcs], vel[srcs]
    mass = np.full(len(allpos), 1000.0)
    du, grad = np.zeros((len(allpos), 2)), np.zeros((len(allpos), 2))
    drho, acc = deltaplus_rates(n, allpos, avel, arho, mass, start, index, h, du=du,
                                gradrho=grad, delta=0.1, mu=1.0e-1, shifting=True)
    momentum_rate = (mass[:n, None] * acc).sum(axis=0)
    scale = (mass[:n, None] * np.abs(acc)).sum()
    assert np.abs(momentum_rate).max() < 1e-12 * scale
    # with u = 0 the continuity rate is the density diffusion alone, whose pair term
    # V_i V_j psi_ij F_ij is antisymmetric: sum_i V_i Phi_i = 0
    grad = rng.normal(size=(n, 2))[srcs]
    drho, acc = deltaplus_rates(n, allpos, 0 * avel, arho, mass, start, index, h, du=du,
                                gradrho=grad, delta=0.1, shifting=True)
    vol = mass[:n] / rho
    assert abs((vol * drho).sum()) < 1e-12 * (vol * np.abs(drho)).sum()


@pytest.mark.parametrize("h,field,expected", [
    (1.35, "shear", 1.667), (1.35, "solenoidal", 2.862),
    (2.0, "shear", 1.918), (2.0, "solenoidal", 2.239),
])
def test_viscous_term_on_a_lattice_matches_reference_table(h, field, expected):
    """Monaghan-Cleary, K = 8, SPH gradient: docs/method.md §2.6 table (target 2 for both)."""
    pos = lattice(15)
    n = len(pos)
    c = n // 2
    x, y = pos[:, 0], pos[:, 1]
    vel = (np.column_stack([y**2, 0 * y]) if field == "shear"
           else np.column_stack([x**2, -2 * x * y]))
    rho = np.full(n, 1000.0)
    mass = rho.copy()  # V = 1
    start, index = neighbour_lists(n, pos, 2 * h, np.arange(n, dtype=np.int64))
    zeros = np.zeros((n, 2))
    # mu / rho = 1, c0 = 0 (no pressure), no diffusion, no shifting
    drho, acc = deltaplus_rates(n, pos, vel, rho, mass, start, index, h, du=zeros,
                                gradrho=zeros, c0=0.0, mu=1000.0, u_div_du=False)
    assert acc[c, 0] == pytest.approx(expected, abs=5e-4)
    assert abs(acc[c, 1]) < 1e-12


def _detect3(pos, h):
    n = len(pos)
    rho, mass = _fields(pos)
    start, index = neighbour_lists(n, pos, 2 * h, np.arange(n, dtype=np.int64))
    lam, normal, free = np.zeros(n), np.zeros((n, 3)), np.zeros(n, np.int8)
    pairs = pairs_of(n, start, index, h)
    freesurface.detect_loop(3)(pairs, particles_of(pos, None, rho, mass), lam, normal, free)
    cls, dist = np.zeros(n, np.int8), np.zeros(n)
    freesurface.classify_loop(3)(pairs, pos, free, cls, dist, np.zeros((len(pos), 3)))
    return lam, normal, free, cls, dist


@pytest.mark.parametrize("h", [1.35, 2.0])
def test_three_dimensional_flat_surface_classes_and_normal(h):
    """A cubic lattice under a flat surface y = 0 (dx = 1): away from the block's sides the
    top layer is free with the normal +y, the layers within 2h below it are its vicinity at
    their depth, the rest inner; lambda is about half a full support's on the top layer."""
    g = np.arange(-7, 8, dtype=float)
    gy = -np.arange(0, 14, dtype=float)
    pos = np.stack(np.meshgrid(g, gy, g, indexing="ij"), axis=-1).reshape(-1, 3)
    lam, normal, free, cls, dist = _detect3(pos, h)
    depth = -pos[:, 1]
    away = (np.abs(pos[:, 0]) <= 2) & (np.abs(pos[:, 2]) <= 2) & (depth < 9)
    top = away & (depth == 0)
    assert np.all(free[top] == 1) and np.all(free[away & (depth > 0)] == 0)
    assert np.allclose(normal[top], [0.0, 1.0, 0.0], atol=1e-12)
    assert np.all((lam[top] > 0.4) & (lam[top] < 0.6))
    assert np.all(lam[away & (depth >= 2 * h)] > 0.9)
    near = away & (depth > 0) & (depth < 2 * h)
    assert np.all(cls[top] == freesurface.FREE)
    assert np.all(cls[near] == freesurface.VICINITY)
    assert np.allclose(dist[near], depth[near])
    assert np.all(cls[away & (depth >= 2 * h)] == freesurface.INNER)


def test_three_dimensional_ball_boundary_is_free_surface():
    g = np.arange(-12, 13, dtype=float)
    pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    r = np.linalg.norm(pos, axis=1)
    pos, r = pos[r < 10.0], r[r < 10.0]
    lam, normal, free, _, _ = _detect3(pos, 1.35)
    assert np.all(free[r < 7.0] == 0)
    outer = r > 9.0
    assert free[outer].mean() > 0.9
    radial = pos[outer] / r[outer, None]
    assert np.mean(np.sum(normal[outer] * radial, axis=1)) > 0.9

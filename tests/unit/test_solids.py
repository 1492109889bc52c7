"""Solids inside the box (pulph/solids.py): their mirrors, the ghosts' cells and weights,
the corner spring, validation, crossings and the initial lattice around them."""

import numpy as np
import pytest
from mpi4py import MPI

from pulph.config import ConfigError
from pulph.geometry import Box, crossed_walls
from pulph.physics import walls
from pulph.physics.wallforce import corner_repulsion
from pulph.solids import (
    Solid,
    cell_weight,
    corners,
    inside,
    mirrors,
    validate,
)

LO, HI = (0.0, 0.0), (2.0, 1.0)
BLOCK = Solid(((0.8, 0.0), (1.2, 0.0), (1.2, 0.4), (0.8, 0.4)))
RAMP = Solid(((1.0, 0.0), (2.0, 0.0), (2.0, 0.36)))
G, RHO0, C0 = np.array([0.0, -9.81]), 1000.0, 30.0
RNG = np.random.default_rng(3)


def test_a_solid_has_walls_only_where_it_is_not_on_a_box_side():
    """The block on the floor: three walls (its floor edge is covered), normals into the
    fluid; the ramp: one (its floor and far-wall edges are covered)."""
    m = mirrors((BLOCK,), LO, HI)
    assert len(m) == 3
    normals = sorted(tuple(np.round(x.n, 12)) for x in m)
    assert normals == [(-1.0, 0.0), (0.0, 1.0), (1.0, 0.0)]
    (r,) = mirrors((RAMP,), LO, HI)
    assert np.allclose(r.n, np.array([-0.36, 1.0]) / np.hypot(0.36, 1.0))
    # the convex corners inside the box: the block's two top corners, none of the ramp's
    assert sorted(tuple(c[0]) for c in corners((BLOCK, RAMP), LO, HI)) == [(0.8, 0.4),
                                                                          (1.2, 0.4)]


def test_an_axis_aligned_edge_mirrors_as_the_box_walls_do():
    """The affine rules with S of a horizontal edge are the box's rules for a y wall (to
    round-off), for the state and for every field's ghost rule."""
    top = next(x for x in mirrors((BLOCK,), LO, HI) if x.n[1] > 0.5)
    pos = RNG.uniform([0.8, 0.4], [1.2, 0.6], (20, 2))
    vel, rho, mass = RNG.normal(size=(20, 2)), RNG.uniform(990, 1010, 20), np.full(20, 0.2)
    for no_slip in (False, True):
        a = walls.mirror_state_affine(top.S, top.c, no_slip, G, RHO0, C0, pos, vel, rho, mass)
        b = walls.mirror_state(1, 0.4, no_slip, G, RHO0, C0, pos, vel, rho, mass)
        for x, y in zip(a, b, strict=True):
            assert np.allclose(x, y, rtol=1e-13, atol=1e-13)
        for rule, width in (("copy", 1), ("vector", 2), ("density_gradient", 2),
                            ("velocity_gradient", 4), ("matrix", 3)):
            v = RNG.normal(size=(20, width)) if width > 1 else RNG.normal(size=20)
            got = walls.mirror_rows_affine(rule, top.S, no_slip, v, G, RHO0, C0)
            want = walls.mirror_rows(rule, 1, no_slip, v, G, RHO0, C0)
            assert np.allclose(got, want, rtol=1e-13, atol=1e-13), rule


def test_a_slanted_mirror_is_a_reflection_that_continues_a_hydrostatic_field():
    """Across the ramp: mirroring twice is the identity, the image lies at the same
    distance behind the wall, slip keeps the tangential velocity and reverses the normal
    one, and the ghost density and its gradient continue rho = rho0 + rho0 g (H - y)/c0^2
    exactly (a linear field)."""
    (r,) = mirrors((RAMP,), LO, HI)
    pos = RNG.uniform([1.2, 0.2], [1.9, 0.6], (30, 2))
    g = r.apply(pos)
    assert np.allclose(r.apply(g), pos, atol=1e-14)
    assert np.allclose((pos - r.a) @ r.n, -((g - r.a) @ r.n), atol=1e-14)
    vel = RNG.normal(size=(30, 2))
    rho = RHO0 + RHO0 * 9.81 * (1.0 - pos[:, 1]) / C0**2
    pg, vg, rg, mg = walls.mirror_state_affine(r.S, r.c, False, G, RHO0, C0, pos, vel, rho,
                                               np.ones(30))
    assert np.allclose(vg @ r.t, vel @ r.t) and np.allclose(vg @ r.n, -(vel @ r.n))
    assert np.allclose(rg, RHO0 + RHO0 * 9.81 * (1.0 - pg[:, 1]) / C0**2, rtol=1e-14)
    grad = np.tile([0.0, -RHO0 * 9.81 / C0**2], (30, 1))
    assert np.allclose(walls.mirror_rows_affine("density_gradient", r.S, False, grad, G,
                                                RHO0, C0), grad, atol=1e-14)


def test_the_cells_of_two_edges_share_a_ghost_by_weights_that_sum_to_one():
    """Behind the block's top-left corner the strips of the top and of the left face
    overlap; a point on or near the bisector is both edges' ghost, weighed to 1 in all,
    and deep in one edge's cell only that edge keeps it."""
    m = mirrors((BLOCK,), LO, HI)
    k_left = next(i for i, x in enumerate(m) if x.n[0] < -0.5)
    k_top = next(i for i, x in enumerate(m) if x.n[1] > 0.5)
    pts = np.array([[0.85, 0.35], [0.86, 0.35], [0.851, 0.349], [0.81, 0.2], [0.95, 0.38]])
    wl = cell_weight(m, k_left, pts, 0.02)
    wt = cell_weight(m, k_top, pts, 0.02)
    assert np.allclose(wl + wt, 1.0)
    assert wl[0] == pytest.approx(0.5) and wl[3] == 1.0 and wt[4] == 1.0


def test_the_corner_spring_acts_in_the_wedge_only_and_pushes_away_from_the_corner():
    """A row beyond the block's top-left corner, closer to it than half the range, is
    pushed straight away from it with omega^2 (r0 - 2 rho) (r0 / 2 rho)^2, the wall spring
    of its image in the corner's point mirror; beside a face (in an edge's
    reach) or farther away, nothing."""
    cs = corners((BLOCK,), LO, HI)
    r0, w2 = 0.01, 4.0e4
    pos = np.array([[0.797, 0.403], [0.79, 0.41], [0.797, 0.39], [0.805, 0.402]])
    acc = np.zeros((4, 2))
    corner_repulsion(cs, pos, r0, w2, acc)
    rho = np.hypot(0.003, 0.003)
    want = w2 * (r0 - 2 * rho) * (r0 / (2 * rho)) ** 2 * np.array([-1.0, 1.0]) / np.sqrt(2.0)
    assert np.allclose(acc[0], want) and np.all(acc[1:] == 0.0)


def test_validation_names_the_solid_and_what_is_wrong():
    with pytest.raises(ConfigError, match="solid 0: the polygon is not convex"):
        validate((Solid(((0.2, 0.0), (1.0, 0.0), (1.0, 0.5), (0.6, 0.2), (0.2, 0.5))),),
                 LO, HI)
    with pytest.raises(ConfigError, match="solid 1: a vertex lies outside the box"):
        validate((BLOCK, Solid(((1.5, 0.0), (2.5, 0.0), (2.0, 0.5)))), LO, HI)
    with pytest.raises(ConfigError, match="kind='wet'"):
        validate((Solid(BLOCK.vertices, "wet"),), LO, HI)
    validate((BLOCK, RAMP), LO, HI)  # both fine


def test_a_particle_inside_a_solid_is_a_crossing_of_its_wall():
    box = Box(LO, HI, {"left": "slip", "right": "slip", "bottom": "slip", "top": "open"},
              (BLOCK, RAMP))
    pos = np.array([[0.5, 0.5], [1.0, 0.2], [1.9, 0.1], [1.9, 0.5], [1.0, -0.01]])
    assert inside(box.solids, pos).tolist() == [-1, 0, 1, -1, -1]  # the last: below the floor
    rows, sides = crossed_walls(box, pos)
    assert sorted(zip(rows.tolist(), sides, strict=True)) == [(1, "solid 0"), (2, "solid 1"),
                                                              (4, "bottom")]


def test_the_lattice_keeps_out_of_solids_by_half_a_spacing():
    from pulph.case import build_case

    case = build_case("dam_break", ["dx=0.02", "slope=20", "slope_x=1.2"])
    ids, x, y = case.columns(np.arange(case.lattice_shape()[0]), fluid_only=False)
    pos = np.column_stack([x, y])
    (r,) = mirrors(case.solids, case.lo, case.hi)
    assert inside(case.solids, pos).max() == -1
    assert r.distance(pos).min() >= 0.5 * case.dx * (1 - 1e-6)


def test_a_block_at_rest_is_covered_once_by_its_ghosts():
    """The tank's block has its faces on the lattice's cell lines: the ghosts behind its
    walls, weighed, fill the lattice points inside it exactly once (to the depth the
    fluid beside it reaches), also behind its corners, and none lies among the fluid."""
    from pulph.case import build_case
    from pulph.simulation import Simulation

    case = build_case("hydrostatic_tank", ["dx=0.04", "block=0.4"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    sim._begin_step()
    sim.nb.refresh_state(sim.pos, sim.vel, sim.rho)
    loc = sim.nb.loc
    (solid,) = case.solids
    x0, x1, top = solid.vertices[0][0], solid.vertices[1][0], solid.vertices[2][1]
    cover: dict = {}
    for g in loc.layers:
        if g.S is None:
            continue
        for q, w in zip(loc.pos[g.first:g.first + len(g.src)], g.weight, strict=True):
            key = tuple(np.round(q / case.dx - 0.5).astype(int))
            cover[key] = cover.get(key, 0.0) + w
    depth = 2.0 * case.h  # every point this deep is the image of a fluid point
    for key, w in cover.items():
        q = (np.asarray(key) + 0.5) * case.dx
        assert x0 < q[0] < x1 and 0 < q[1] < top, q  # inside the block
        assert w == pytest.approx(1.0, abs=1e-12), (q, w)
    want = [(i, j) for i in range(int(round(x0 / case.dx)), int(round(x1 / case.dx)))
            for j in range(0, int(round(top / case.dx)))
            if min((i + 0.5) * case.dx - x0, x1 - (i + 0.5) * case.dx,
                   top - (j + 0.5) * case.dx) < depth]
    assert set(want) <= set(cover)

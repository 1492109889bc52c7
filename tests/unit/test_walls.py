"""Walls: a crossing is found and named (no safety net), and the fixed wall particles
sit where a full kernel support needs them."""

import numpy as np

from pulph.geometry import Box, crossed_walls
from pulph.solids import WALL_ID0, box_walls, wall_layers

DAM = Box((0.0, 0.0), (2.0, 1.0), {"left": "slip", "right": "slip", "bottom": "noslip",
                                   "top": "open"})


def test_a_crossing_is_found_on_wall_sides_only():
    pos = np.array([[0.5, -0.01], [0.5, 0.02], [2.003, 0.4], [1.99, 0.4], [0.3, 1.2]])
    rows, sides = crossed_walls(DAM, pos)
    # the floor and the right wall; above the open top is no crossing
    assert sorted(zip(rows.tolist(), sides, strict=True)) == [(0, "bottom"), (2, "right")]


def test_wall_particles_fill_the_layers_behind_each_wall_and_the_corners():
    dx, h = 0.1, 0.2
    layers = wall_layers(h, dx)
    assert layers == 4 and wall_layers(0.135, 0.1) == 3
    w = box_walls(DAM, dx, layers, 1000.0)
    nx, ny = 20, 10
    # left and right: ny rows x 4; bottom: nx x 4 plus two 4 x 4 corners; no top
    assert len(w) == 2 * ny * layers + nx * layers + 2 * layers * layers
    assert np.all(w.ids >= WALL_ID0) and len(np.unique(w.ids)) == len(w)
    x, y = w.pos[:, 0], w.pos[:, 1]
    inside = (x > 0) & (x < 2) & (y > 0)
    assert not inside.any()  # none in the fluid's box
    assert np.isclose(y.min(), -(layers - 0.5) * dx) and np.isclose(x.max(), 2 + 3.5 * dx)
    # every point within 2h below the floor or beside a side wall is a wall particle's cell
    d = np.sqrt(((w.pos[:, None, :] - w.pos[None, :, :]) ** 2).sum(-1)) + 9 * np.eye(len(w))
    assert np.isclose(d.min(), dx)
    assert np.allclose(w.mass, 1000.0 * dx * dx)
    # the velocity matrix: the side walls reverse u, the no-slip floor and corners all of it
    side = (x < 0) & (y > 0)
    floor = (y < 0) & (x > 0) & (x < 2)
    corner = (y < 0) & ((x < 0) | (x > 2))
    assert np.all(w.refl[side] == [-1.0, 0.0, 1.0])
    assert np.all(w.refl[floor] == [-1.0, 0.0, -1.0]) and np.all(w.refl[corner] == [-1, 0, -1])


def test_a_periodic_box_has_no_corner_blocks():
    box = Box((0.0, 0.0), (1.0, 1.0), {"left": "periodic", "right": "periodic",
                                       "bottom": "slip", "top": "slip"})
    w = box_walls(box, 0.1, 3, 1000.0)
    assert len(w) == 2 * 10 * 3 and w.pos[:, 0].min() > 0 and w.pos[:, 0].max() < 1
    assert np.all(w.refl == np.where(w.pos[:, 1:2] < 0, [1.0, 0.0, -1.0], [1.0, 0.0, -1.0]))


def test_a_particle_through_a_wall_stops_the_run_naming_it():
    """No reflection net: a particle that ends a step beyond a wall plane ends the run as
    unstable, with the particle, the wall, the step and where it went."""
    import pytest
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation, Unstable

    sim = Simulation(build_case("hydrostatic_tank", ["dx=0.1", "tg=1"]), MPI.COMM_SELF, None)
    sim.step()
    low = int(np.argmin(sim.pos[:, 1] + 1e-3 * sim.pos[:, 0]))  # a particle of the floor row
    before = sim.pos.copy()
    sim.pos[low, 1] = -1e-4  # where a step that let it through would leave it
    before[low, 1] = 1e-4
    with pytest.raises(Unstable, match=rf"particle id {sim.ids[low]} crossed the bottom wall "
                                       r"in step 1 \(t=.* to \(.*, -0\.0001\) m"):
        sim._check(before)

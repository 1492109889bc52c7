"""Walls: a crossing is found and named (no safety net), and the wall spring acts only
inside its range, from a potential."""

import numpy as np

from pulph.geometry import Box, crossed_walls

DAM = Box((0.0, 0.0), (2.0, 1.0), {"left": "slip", "right": "slip", "bottom": "noslip",
                                   "top": "open"})


def test_a_crossing_is_found_on_wall_sides_only():
    pos = np.array([[0.5, -0.01], [0.5, 0.02], [2.003, 0.4], [1.99, 0.4], [0.3, 1.2]])
    rows, sides = crossed_walls(DAM, pos)
    # the floor and the right wall; above the open top is no crossing
    assert sorted(zip(rows.tolist(), sides, strict=True)) == [(0, "bottom"), (2, "right")]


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


def test_the_wall_spring_acts_only_inside_its_range_and_is_conservative():
    from pulph.physics.groups import Pairs
    from pulph.physics.wallforce import spring_omega2, spring_range, wall_repulsion

    r0, w2 = spring_range(gap0=0.02), spring_omega2(h=0.04, c0=44.0)
    assert np.isclose(r0, 0.018) and np.isclose(w2, (0.5 * 44.0 / 0.04) ** 2)
    # fluid row 0 at the floor's mirror distances d: its ghost (row 1) at -d
    for d, pushed in ((0.0095, False), (0.0089, True), (0.002, True)):
        pos = np.array([[0.0, d], [0.0, -d]])
        acc = np.zeros((1, 2))
        wall_repulsion(Pairs(1, np.array([0, 1]), np.array([1]), 0.04), np.array([0]), pos,
                       np.array([0.0, r0]), w2, acc)
        assert acc[0, 0] == 0.0
        assert (acc[0, 1] > 0) == pushed
        if pushed:  # -d/dy of the potential w2 (r0 - r)^2 / 2 at r = 2d
            assert np.isclose(acc[0, 1], w2 * (r0 - 2 * d))
    # a fluid neighbour (not a wall row) never pushes
    acc = np.zeros((1, 2))
    wall_repulsion(Pairs(1, np.array([0, 1]), np.array([1]), 0.04), np.array([0]),
                   np.array([[0.0, 0.001], [0.0, -0.001]]), np.array([0.0, 0.0]), w2, acc)
    assert np.all(acc == 0.0)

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


def test_a_crossing_in_3d_names_the_side_and_all_three_coordinates():
    import pytest
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation, Unstable

    sim = Simulation(build_case("hydrostatic_tank_3d", ["dx=0.1", "tg=1"]), MPI.COMM_SELF,
                     None)
    sim.step()
    back = int(np.argmax(sim.pos[:, 2]))
    before = sim.pos.copy()
    sim.pos[back, 2] = 0.5 + 1e-4  # beyond the back wall (breadth 0.5 m)
    before[back, 2] = 0.5 - 1e-4
    with pytest.raises(Unstable, match=rf"particle id {sim.ids[back]} crossed the back wall "
                                       r"in step 1 .* to \(.*, .*, 0\.5001\) m at "
                                       r"\(.*, .*, .*\) m/s"):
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
        if pushed:  # w2 (r0 - r) (r0 / r)^2 at r = 2d
            assert np.isclose(acc[0, 1], w2 * (r0 - 2 * d) * (r0 / (2 * d)) ** 2)
    # it is minus the gradient of the potential U(r) = w2 r0^2 (r0/r - 1 + ln(r/r0)) per unit
    # mass (central differences at a few r), which is unbounded as r -> 0
    def potential(r):
        return w2 * r0**2 * (r0 / r - 1.0 + np.log(r / r0))

    for r in (0.017, 0.009, 0.002):
        acc = np.zeros((1, 2))
        wall_repulsion(Pairs(1, np.array([0, 1]), np.array([1]), 0.04), np.array([0]),
                       np.array([[0.0, r], [0.0, 0.0]]), np.array([0.0, r0]), w2, acc)
        e = 1e-7 * r
        assert np.isclose(acc[0, 1], -(potential(r + e) - potential(r - e)) / (2 * e),
                          rtol=1e-6)
    assert potential(1e-6) > 1e3 * potential(r0 / 2)
    # a fluid neighbour (not a wall row) never pushes
    acc = np.zeros((1, 2))
    wall_repulsion(Pairs(1, np.array([0, 1]), np.array([1]), 0.04), np.array([0]),
                   np.array([[0.0, 0.001], [0.0, -0.001]]), np.array([0.0, 0.0]), w2, acc)
    assert np.all(acc == 0.0)


def test_the_contact_spring_pushes_close_pairs_apart_and_keeps_momentum_and_energy():
    """Three particles of unequal masses, two closer than the range: the forces are
    m-weighted equal and opposite (total momentum rate 0 to round-off), zero beyond
    r_c = contact (s_i + s_j) / 2, a wall row is skipped, and the force is minus the
    gradient of the pair potential m_i m_j / (m_i + m_j) w2 (r_c - r)^2 (central
    differences)."""
    from pulph.physics.groups import Pairs, Particles
    from pulph.physics.wallforce import pair_repulsion

    w2, contact = 1.0e5, 0.5
    rho = np.full(4, 1000.0)
    mass = np.array([0.4, 0.2, 0.4, 0.4])  # sizes sqrt(m / rho): 0.02, 0.0141, 0.02, 0.02
    wall = np.array([0.0, 0.0, 0.0, 0.01])  # row 3 is a ghost of a wall

    def acc_of(pos):
        n = 3
        start = np.array([0, 3, 6, 9], np.int64)
        index = np.array([1, 2, 3, 0, 2, 3, 0, 1, 3], np.int64)
        acc = np.zeros((n, 2))
        pair_repulsion(Pairs(n, start, index, 0.027), Particles(pos, 0 * pos, rho, mass),
                       wall, contact, w2, acc)
        return acc

    pos = np.array([[0.0, 0.0], [0.006, 0.002], [0.05, 0.0], [0.0, 0.001]])
    acc = acc_of(pos)
    assert np.all(acc[2] == 0.0)  # beyond every range; the wall row 3 is skipped
    assert acc[0, 0] < 0.0 < acc[1, 0]  # pushed apart
    assert np.abs(mass[:3] @ acc).max() < 1e-12 * np.abs(mass[0] * acc[0]).max()

    def energy(p):
        s = np.sqrt(mass / rho)
        r = np.hypot(*(p[0] - p[1]))
        rc = 0.5 * contact * (s[0] + s[1])
        mu = mass[0] * mass[1] / (mass[0] + mass[1])
        return mu * w2 * max(rc - r, 0.0) ** 2

    eps = 1e-7
    for k in range(2):
        pp, pm = pos.copy(), pos.copy()
        pp[0, k] += eps
        pm[0, k] -= eps
        force = -(energy(pp) - energy(pm)) / (2 * eps)
        assert np.isclose(mass[0] * acc[0, k], force, rtol=1e-6, atol=1e-12)


def test_shifting_toward_a_wall_is_limited_to_a_fraction_of_the_gap_per_step():
    """docs/method.md §6: du . s <= frac d / dt toward each wall; away from it, or with
    frac = 0, du is left alone."""
    from pulph.physics.walls import limit_shift_toward_walls

    walls = [(0, 2.0, False), (1, 0.0, True)]
    pos = np.array([[1.998, 0.5], [1.0, 0.004], [1.0, 0.5], [1.99, 0.5]])
    du = np.array([[5.0, 1.0], [0.3, -2.0], [5.0, -5.0], [-3.0, 0.0]])
    dt, frac = 1e-3, 0.25
    out = du.copy()
    assert limit_shift_toward_walls(pos, out, walls, dt, frac) == 2
    assert np.isclose(out[0, 0], frac * 0.002 / dt) and out[0, 1] == 1.0  # right wall
    assert np.isclose(out[1, 1], -frac * 0.004 / dt) and out[1, 0] == 0.3  # floor
    assert np.array_equal(out[2:], du[2:])  # far from the walls, or away from them
    # the displacement toward the wall in one step is at most frac of the gap
    assert np.all(out[:, 0] * dt <= frac * (2.0 - pos[:, 0]) + 1e-15)
    same = du.copy()
    assert limit_shift_toward_walls(pos, same, walls, dt, 0.0) == 0
    assert np.array_equal(same, du)


def test_the_wall_spring_turns_back_a_particle_at_any_speed_and_gives_its_speed_back():
    """A particle thrown at a slip wall with its image (the mirror ghost, row 1) at
    v = 0.1 to 0.5 c0 (a splash is below 0.3 c0), from the edge of the spring's range,
    integrated with RK4 in steps that resolve the contact (dt / 200: the spring's
    potential, not the time step, is tested here): it never reaches the wall and leaves
    with its speed (the spring's energy is conserved, within 0.1 %). The linear spring's
    potential is bounded (w2 r0^2 / 2): from there it stops at most
    w2^(1/2) r0 / 2^(1/2) = 0.16 c0, and faster particles go through."""
    from pulph.integrator import RK4
    from pulph.physics.groups import Pairs
    from pulph.physics.timestep import time_step
    from pulph.physics.wallforce import spring_omega2, spring_range, wall_repulsion

    dx, c0 = 0.01, 44.0
    h = 2.0 * dx
    r0, w2 = spring_range(gap0=dx), spring_omega2(h=h, c0=c0)
    dt = time_step(cfl=1.5, h=h, c0=c0, nu=0.0, g_norm=0.0) / 200
    pairs = Pairs(1, np.array([0, 1]), np.array([1]), h)

    def rates(stage, y):
        pos = np.array([y[0][0], [y[0][0, 0], -y[0][0, 1]]])  # the image across y = 0
        acc = np.zeros((1, 2))
        wall_repulsion(pairs, np.array([0]), pos, np.array([0.0, r0]), w2, acc)
        return y[1], acc

    for v in (0.1 * c0, 0.3 * c0, 0.5 * c0):
        y = (np.array([[0.0, 0.5 * r0]]), np.array([[0.0, -v]]))
        d_min = 1.0
        for _ in range(20000):  # a contact lasts a few hundred of these steps
            y = RK4().step(y, rates, dt)
            d_min = min(d_min, y[0][0, 1])
            if y[0][0, 1] > 0.5 * r0 or d_min < 0.0:
                break
        assert d_min > 0.0, v
        assert abs(y[1][0, 1] / v - 1.0) < 1e-3, (v, y[1][0, 1])


def test_the_contact_criterion_resolves_an_impact_that_the_force_criterion_misses():
    """The same throw, stepped as the simulation steps (a step of dt = CFL h / c0 split
    into m equal RK4 substeps decided at its start, docs/method.md §5.2): with the
    force criterion alone a particle entering the spring's range at 0.5 c0 goes through
    the wall (its first step is not split: no force yet); with the contact criterion
    (wall_cfl = 0.25) it comes back at its speed within 1 % at 0.1 to 0.5 c0."""
    import math

    from pulph.integrator import RK4
    from pulph.physics.groups import Pairs
    from pulph.physics.timestep import MAX_SUBSTEPS, substeps, time_step
    from pulph.physics.wallforce import (
        contact_rates,
        spring_omega2,
        spring_range,
        wall_repulsion,
    )

    dx, c0 = 0.01, 44.0
    h = 2.0 * dx
    r0, w2 = spring_range(gap0=dx), spring_omega2(h=h, c0=c0)
    dt = time_step(cfl=1.5, h=h, c0=c0, nu=0.0, g_norm=0.0)
    pairs, wall = Pairs(1, np.array([0, 1]), np.array([1]), h), np.array([0.0, r0])

    def mirrored(y):  # the particle and its image across y = 0
        return (np.array([y[0][0], [y[0][0, 0], -y[0][0, 1]]]),
                np.array([y[1][0], [y[1][0, 0], -y[1][0, 1]]]))

    def rates(stage, y):
        acc = np.zeros((1, 2))
        wall_repulsion(pairs, np.array([0]), mirrored(y)[0], wall, w2, acc)
        rates.a_max = max(rates.a_max, abs(acc[0, 1]))
        return y[1], acc

    def throw(v, wall_cfl):
        """(speed out / speed in, closest distance to the wall [m])."""
        y = (np.array([[0.0, 0.5 * r0 + 0.9 * v * dt]]), np.array([[0.0, -v]]))
        a_prev, d_min = 0.0, 1.0
        for _ in range(4000):
            rates.a_max = 0.0
            rates(0, y)
            m = substeps(dt, h, max(rates.a_max, a_prev), 0.25)
            if wall_cfl > 0.0:
                rate = np.zeros(1)
                contact_rates(pairs, np.array([0]), *mirrored(y), wall, w2, dt, rate)
                if rate[0] > 0.0:
                    m = max(m, min(MAX_SUBSTEPS, math.ceil(dt * rate[0] / wall_cfl)))
            rates.a_max = 0.0
            for _ in range(m):
                y = RK4().step(y, rates, dt / m)
                d_min = min(d_min, y[0][0, 1])
            a_prev = rates.a_max
            if y[0][0, 1] > 0.5 * r0 + v * dt or d_min < 0.0:
                break
        return y[1][0, 1] / v, d_min

    assert throw(0.5 * c0, wall_cfl=0.0)[1] < 0.0
    for v in (0.1 * c0, 0.3 * c0, 0.5 * c0):
        back, d_min = throw(v, wall_cfl=0.25)
        assert d_min > 0.0 and abs(back - 1.0) < 0.01, (v, back, d_min)


def test_the_contact_criterion_splits_the_steps_of_an_impact_in_a_run():
    """Wiring: the dam break at a/12.5 through its impact on the far wall (t = 0.6 s)
    with ``wall_cfl=0.25`` splits more steps than without, into more substeps, and
    reaches the end with the same particles in the box."""
    import pytest
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation

    runs = {}
    for opts in ([], ["wall_cfl=0.25"]):
        case = build_case("dam_break", ["dx=0.04", "t_end=0.6", "snapshots=0",
                                        "scheme=delta-plus-sph"], opts)
        sim = Simulation(case, MPI.COMM_SELF, None)
        sim.run(finish=False)
        runs[bool(opts)] = sim
    off, on = runs[False], runs[True]
    assert on.t == pytest.approx(off.t, rel=1e-12) and len(on.ids) == len(off.ids)
    assert on.split_steps > off.split_steps and on.max_split >= off.max_split

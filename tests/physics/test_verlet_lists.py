"""Neighbour lists kept over several steps (Verlet lists, docs/method.md §5.1) against
lists made at every step: bitwise the same where no particle crosses a periodic side, and
within round-off where particles do (they are wrapped at the next build, not at once).

Each scene runs twice in one process, once as it is and once with ``keep_lists`` off
(the lists, halo and ghosts made at every step, as before they were kept).
"""

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

SCENES = {  # (case, settings, scheme options, steps)
    "standing wave, ULPH-ESDT, RK4": (
        "standing_wave", ["dx=0.04", "length=1", "scheme=ulph-esdt", "h_dx=1.35"], [], 120),
    "standing wave, ULPH-ESDT, Verlet": (
        "standing_wave", ["dx=0.04", "length=1", "scheme=ulph-esdt", "h_dx=1.35"],
        ["integrator=verlet", "cfl=0.7"], 120),
    "dam break, delta-plus-SPH": (
        "dam_break", ["dx=0.04", "scheme=delta-plus-sph"], [], 250),
    "dam break, ULPH-ESDT": ("dam_break", ["dx=0.04", "scheme=ulph-esdt"], [], 250),
}


def run(name, keep):
    case_name, sets, opts, steps = SCENES[name]
    sim = Simulation(build_case(case_name, [*sets, "snapshots=0"], opts), MPI.COMM_SELF,
                     None)
    sim.keep_lists = keep
    before = sim.builds  # the classes of the initial state (the probes) take one
    sim.run(steps, finish=False)
    return sim.builds - before, sim.step_count, sim.gather()


@pytest.mark.parametrize("name", list(SCENES))
def test_kept_lists_give_bitwise_the_steps_of_lists_made_every_step(name):
    kept, steps, a = run(name, True)
    fresh, _, b = run(name, False)
    assert fresh >= steps  # once a step, and once more in each further substep
    assert kept < fresh  # the lists were kept over some steps
    for k in ("pos", "vel", "rho", "mass"):
        assert np.array_equal(a[k], b[k]), k


def test_a_flow_across_periodic_sides_agrees_to_round_off():
    """The Taylor-Green vortex (periodic in x and y): particles cross the sides between
    builds. 150 steps at L/20; the state within 1e-12 of its scale (measured 1e-13)."""
    out = []
    for keep in (True, False):
        case = build_case("taylor_green", ["dx=0.05", "scheme=ulph-esdt"])
        sim = Simulation(case, MPI.COMM_SELF, None)
        sim.keep_lists = keep
        sim.run(150, finish=False)
        out.append(sim.gather())
        if keep:
            assert sim.builds < sim.step_count
    a, b = out
    assert np.array_equal(a["id"], b["id"])
    assert np.abs(a["pos"] - b["pos"]).max() < 1e-12 * 1.0  # L = 1 m
    assert np.abs(a["vel"] - b["vel"]).max() < 1e-12 * 1.0  # U = 1 m/s
    assert np.abs(a["rho"] / b["rho"] - 1.0).max() < 1e-12
    assert (a["pos"] >= 0.0).all() and (a["pos"] < 1.0).all()  # gathered wrapped

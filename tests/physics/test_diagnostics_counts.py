"""n_particles and total_mass are counted at each sample (issue 14, finding 7): a lost
particle shows in the next row, and the ULPH mass flux keeps the total mass to round-off."""

import numpy as np
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation


def test_counts_and_mass_are_measured_at_each_sample():
    case = build_case("standing_wave", ["dx=0.05", "length=1", "scheme=ulph-esdt",
                                        "h_dx=1.35"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    sim.outputs.diagnostics.steps = 5
    sim.run(10)
    n0, m0 = sim.n_total, float(sim.mass.sum())
    # the mass flux moved mass between particles, and none was made or lost
    assert np.abs(sim.mass - sim.mass.mean()).max() > 0
    mass = sim.diag.array("total_mass")
    assert np.abs(mass / mass[0] - 1.0).max() < 1e-13
    # a particle goes missing: the next samples count what is there
    keep = np.arange(len(sim.ids)) != 7
    sim.set_state(sim.ids[keep], sim.pos[keep], sim.vel[keep], sim.rho[keep], sim.mass[keep],
                  sim.cls_own[keep])
    gone = m0 - float(sim.mass.sum())
    sim.run(5)
    n, mass = sim.diag.array("n_particles"), sim.diag.array("total_mass")
    assert list(n[:3]) == [n0] * 3 and n[-1] == n0 - 1
    assert abs(mass[-1] - (m0 - gone)) < 1e-12 * m0

"""Dam break (column a x 2a, a = 0.5 m, dx = a/25): through the impact on the far wall
without an instability, inside the box, and creating no energy."""

from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

RHO0, G, A = 1000.0, 9.81, 0.5


def test_dam_break_through_the_impact_conserves_what_it_must():
    case = build_case("dam_break", ["dx=0.02", "t_end=0.6"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    sim.run()  # an instability would raise Unstable
    assert sim.t >= 0.6 - 1e-9
    x, y = sim.pos[:, 0], sim.pos[:, 1]
    assert x.min() >= 0.0 and x.max() <= 4 * A and y.min() >= 0.0
    # the column can release rho g a^3 (2 - 1/2): from height 2a to a layer a/2 deep
    release = 1.5 * RHO0 * G * A**3
    em = sim.diag.array("mechanical_energy")
    ek = sim.diag.array("kinetic_energy")
    assert (em - em[0]).max() <= 0.005 * release  # no energy created (0.5 % slack)
    assert 0.5 * release < ek.max() < release  # the wave ran, and no faster than it can
    # the front met the far wall (at t = 0.24 s by Ritter's 2 sqrt(g 2a); later in reality)
    assert x.max() > 4 * A - 2 * case.dx

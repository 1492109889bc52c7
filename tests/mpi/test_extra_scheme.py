"""A scheme from its own module (tests/schemes/wcsph.py) runs the standing wave on 1, 2 and
3 ranks with the same particles; its artificial viscosity only dissipates, and the wave
follows the linear theory's kinetic energy within what that dissipation explains."""

import numpy as np
from mpi4py import MPI

from pulph import schemes
from pulph.case import build_case
from pulph.simulation import Simulation
from tests.schemes.wcsph import Wcsph

schemes.register(Wcsph)  # the one registry line
STEPS = 60


def _run(comm):
    case = build_case("standing_wave", ["scheme=wcsph", "dx=0.04", "length=1", "periods=10"])
    sim = Simulation(case, comm, None)
    sim.outputs.diagnostics.steps = 5
    sim.run(STEPS)
    return sim, sim.gather()


def test_extra_scheme_runs_the_standing_wave_on_any_rank_count():
    world = MPI.COMM_WORLD
    par, pg = _run(world)
    verdict = ""
    if world.rank == 0:
        assert "loop rates (continuity, momentum, artificial viscosity)" in " ".join(
            par.scheme.describe())
        ser, sg = _run(MPI.COMM_SELF)
        for name in ("pos", "vel", "rho"):
            if not np.array_equal(pg[name], sg[name]):  # sums in global-id order
                verdict += f" {name} differs from one rank"
        t = ser.diag.array("time")
        em, ek = ser.diag.array("mechanical_energy"), ser.diag.array("kinetic_energy")
        # no energy is created: Em never grows (to time-stepping round-off) and ends below
        # E0 (measured: 0.876 after 60 steps = 0.095 T at dx = H/25)
        if not (np.all(np.diff(em) < 1e-6 * em[0]) and 0.8 < em[-1] / em[0] < 1.0):
            verdict += f" Em/E0 = {em / em[0]} is not a decay"
        # the wave moves as the linear theory says, less what the viscosity took: Ek/E0 at
        # the end is the reference's (0.679) within Em's loss (measured 0.592)
        ref = ser.case.reference_curves(t[-1] + 0.1)
        ek_ref = np.interp(t[-1], ref["time"], ref["kinetic"])
        if not abs(ek[-1] / ek[0] - ek_ref) < 1.0 - em[-1] / em[0]:
            verdict += f" Ek/E0 = {ek[-1] / ek[0]:.4f} against {ek_ref:.4f}"
    verdict = world.bcast(verdict, root=0)
    assert verdict == ""

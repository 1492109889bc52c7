"""Walls inside the box (pulph/solids.py): water at rest beside a block stays at rest, and
a dam break runs into a block or up a sloped bottom to t sqrt(g/a) = 10 with no particle
through a wall or lost, creating no energy."""

import math

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

RHO0, G = 1000.0, 9.81
SCHEMES = {"delta-plus-sph": ["scheme=delta-plus-sph", "h_dx=2"],
           "ulph-esdt": ["scheme=ulph-esdt", "h_dx=1.35"]}


def test_water_beside_a_block_stays_hydrostatic_to_t20():
    """delta-plus-SPH, a block 0.4 H high in the tank: at t sqrt(g/H) = 20 the pressure
    below the surface layer is within 2 % of rho0 g (H - y) and E_k / (rho0 g H^2 L) <
    1e-4, as for the tank without it (test_hydrostatic.py)."""
    case = build_case("hydrostatic_tank", ["dx=0.04", "tg=20", "block=0.4"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    assert len(sim.nb.mirrors) == 3 and sim.has_free_surface
    sim.run()
    p = case.c0**2 * (sim.rho - RHO0)
    y = sim.pos[:, 1]
    interior = y < 1.0 - 2 * case.h
    err = np.abs(p - RHO0 * G * (1.0 - y))[interior] / (RHO0 * G)
    assert err.max() < 0.02, err.max()
    ek = sim.diag.array("kinetic_energy") / (RHO0 * G * 2.0)
    assert ek.max() < 1e-4, ek.max()


@pytest.mark.parametrize("scheme", list(SCHEMES))
@pytest.mark.parametrize("solid", ["obstacle=0.4", "slope=20"])
def test_a_dam_break_meets_a_solid_and_runs_to_t10(scheme, solid):
    """a/12.5 (dx = 0.04): the surge hits the block (or runs up the ramp), overtops it
    and falls back; to t sqrt(g/a) = 10 the run ends (a crossing of any wall stops it),
    every particle is still there and the mechanical energy never rises above its start
    by more than 0.5 % of what the column can release."""
    t_end = 10 * math.sqrt(0.5 / G)
    case = build_case("dam_break", ["dx=0.04", f"t_end={t_end:.6g}", solid,
                                    *SCHEMES[scheme]])
    sim = Simulation(case, MPI.COMM_SELF, None)
    n0 = sim.n_total
    sim.run()
    assert sim.t >= t_end - 1e-9 and len(sim.ids) == n0
    release = 1.5 * RHO0 * G * 0.5**3
    em = sim.diag.array("mechanical_energy")
    assert (em - em[0]).max() <= 0.005 * release
    ek = sim.diag.array("kinetic_energy")
    assert ek.max() > 0.3 * release  # the flow ran

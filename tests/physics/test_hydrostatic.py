"""Hydrostatic tank (docs/method.md §8.2): stays at rest with p = rho0 g (H - y)."""

import math

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

RHO0, G, H = 1000.0, 9.81, 1.0


@pytest.mark.parametrize("lid", [0, 1])
def test_tank_stays_hydrostatic_to_t20(lid):
    """At t sqrt(g/H) = 20: |p - rho0 g (H - y)| <= 2% of rho0 g H below the surface layer,
    and E_k / (rho0 g H^2 L) < 1e-4 (issue 2); also closed by a lid, where the free surface
    is found because the water does not fill the box."""
    case = build_case("hydrostatic_tank", ["dx=0.04", "tg=20", f"lid={lid}"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    assert sim.has_free_surface and len(sim.walls) == 3 + lid
    sim.run()
    assert sim.t >= 20 * math.sqrt(H / G) - 1e-9
    p = case.c0**2 * (sim.rho - RHO0)
    y = sim.pos[:, 1]
    interior = y < H - 2 * case.h  # the top 2h have a truncated kernel
    err = np.abs(p - RHO0 * G * (H - y))[interior] / (RHO0 * G * H)
    assert err.max() < 0.02, err.max()
    ek = sim.diag.array("kinetic_energy") / (RHO0 * G * H * H * 2 * H)
    assert ek.max() < 1e-4, ek.max()
    # nothing leaves through the surface or the walls
    assert y.max() < H and y.min() > 0 and sim.pos[:, 0].min() > 0 and sim.pos[:, 0].max() < 2

"""A 3-D run of each scheme on 1, 2 and 3 ranks: the same particles by id (issue 17)."""

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

SCHEMES = {"delta-plus-sph": ["scheme=delta-plus-sph"],
           "ulph-esdt": ["scheme=ulph-esdt", "h_dx=1.35"]}


def _run(comm, scheme):
    case = build_case("standing_wave_3d", ["dx=0.1", "layers=6", "re=2500", *SCHEMES[scheme]])
    sim = Simulation(case, comm, None)
    for _ in range(30):
        sim.step()
    return sim.gather()


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_three_dimensional_wave_matches_serial_by_id(scheme):
    world = MPI.COMM_WORLD
    pg = _run(world, scheme)
    verdict = ""
    if world.rank == 0:
        sg = _run(MPI.COMM_SELF, scheme)
        if not np.array_equal(pg["id"], sg["id"]):
            verdict = "particle ids differ"
        for name in ("pos", "vel", "rho", "mass"):
            err = np.abs(pg[name] - sg[name]).max() / np.abs(sg[name]).max()
            if err > 1e-9:
                verdict += f" {name} differs by {err:.3g} relative"
    verdict = world.bcast(verdict, root=0)
    assert verdict == "", verdict

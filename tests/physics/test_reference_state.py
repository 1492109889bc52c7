"""The standing wave after 50 steps is bitwise the state commit d80d923 computed.

d80d923 is the last commit before the scheme redesign (issue 13). Its state after 50 RK4
steps of the standing wave (dx = H/50, one wavelength L = 1 m, periodic, 2538 particles on
the hex lattice) is stored in ``tests/data/standing_wave_d80d923.npz`` for delta-plus-SPH
(h = 2dx) and ULPH-ESDT (h = 1.35dx), each with its defaults. At d80d923 1, 2 and 3 ranks
gave this state bitwise (neighbour sums run in global-id order), so every rank count must
reproduce it bitwise now: the redesign changes structure, not arithmetic.

The file was written at d80d923 by running, on one rank, what ``_state`` below does
(``build_case``, ``Simulation(case, comm, None).run(50)``, ``gather()``).
"""

from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

DATA = Path(__file__).resolve().parents[1] / "data" / "standing_wave_d80d923.npz"
STEPS = 50
RUNS = {"dps": ["scheme=delta-plus-sph"], "ulph": ["scheme=ulph-esdt", "h_dx=1.35"]}


def _state(comm, extra):
    case = build_case("standing_wave", ["dx=0.02", "length=1.0", "periods=10", *extra])
    sim = Simulation(case, comm, None)
    sim.run(STEPS)
    return sim.gather()


@pytest.mark.parametrize("tag", sorted(RUNS))
def test_state_is_bitwise_that_of_d80d923(tag):
    ref = np.load(DATA)
    got = _state(MPI.COMM_WORLD, RUNS[tag])
    assert np.array_equal(got["id"], ref[f"{tag}_id"])
    for name in ("pos", "vel", "rho", "mass"):
        want = ref[f"{tag}_{name}"]
        err = np.abs(got[name] - want).max()
        assert np.array_equal(got[name], want), f"{name} differs by up to {err:.3g}"

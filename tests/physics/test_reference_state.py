"""The standing wave after 50 steps is the state commit d80d923 computed, to round-off.

d80d923 is the last commit before the scheme redesign (issue 13). Its state after 50 RK4
steps of the standing wave (dx = H/50, one wavelength L = 1 m, periodic, 2538 particles on
the hex lattice) is stored in ``tests/data/standing_wave_d80d923*.npz`` for delta-plus-SPH
(h = 2dx) and ULPH-ESDT (h = 1.35dx), each with its defaults at d80d923 (RK4). ULPH's
default integrator has since become Stormer-Verlet at CFL 0.6, so its run here states
d80d923's defaults, RK4 at CFL 1.0 (``integrator=rk4``: cfl 0 is RK4's 1.0 for ULPH).

Through the redesign the state was bitwise d80d923's (the redesign changed structure, not
arithmetic). The pair loops then multiply by 1/h, 1/rho_i and 1/r^2 where they divided
(issue 16, study/results/pair_loops.md): the same equations, rounded differently, and the
state after 50 steps moved by at most 2.3e-13 of a field's largest magnitude
(delta-plus-SPH velocities; ULPH-ESDT 2.3e-14). The free-surface detection keeps its
division: there round-off in a normal grew to 3.5e-7 in 50 steps (pulph/physics/kernel.py
says why). So the state must now be within
TOL = 1e-10 of each field's largest magnitude of one of the files: a few hundred times the
round-off, and far below what a change of a term does (delta-plus-SPH with its density
diffusion coefficient 1e-6 larger: 9.9e-7 in the velocities, 5.3e-7 in the positions).
Bitwise agreement of 1, 2 and 3 ranks is tested in tests/mpi.

The files were written at d80d923 by running, on one rank, what ``_state`` below does
(``build_case``, ``Simulation(case, comm, None).run(50)``, ``gather()``); ``_b`` on an AMD
EPYC with AVX2 and no AVX-512, where d80d923 gave a state 1e-13 away from the first
file's (which operation differs between the two machines is not known).
"""

from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

DATA = sorted((Path(__file__).resolve().parents[1] / "data").glob(
    "standing_wave_d80d923*.npz"))
STEPS = 50
TOL = 1e-10  # of each field's largest magnitude (the docstring says why)
RUNS = {"dps": (["scheme=delta-plus-sph"], []),
        "ulph": (["scheme=ulph-esdt", "h_dx=1.35"], ["integrator=rk4"])}


def _state(comm, extra, options=()):
    case = build_case("standing_wave", ["dx=0.02", "length=1.0", "periods=10", *extra],
                      list(options))
    sim = Simulation(case, comm, None)
    sim.run(STEPS)
    return sim.gather()


@pytest.mark.parametrize("tag", sorted(RUNS))
def test_state_is_that_of_d80d923_to_round_off(tag):
    got = _state(MPI.COMM_WORLD, *RUNS[tag])
    assert DATA, "no reference state in tests/data"
    misses = []
    for path in DATA:
        ref = np.load(path)
        assert np.array_equal(got["id"], ref[f"{tag}_id"])
        rel = {name: float(np.abs(got[name] - ref[f"{tag}_{name}"]).max()
                           / np.abs(ref[f"{tag}_{name}"]).max())
               for name in ("pos", "vel", "rho", "mass")}
        if all(v <= TOL for v in rel.values()):
            return
        misses.append(f"{path.name}: " + ", ".join(f"{k} {v:.3g}" for k, v in rel.items()))
    pytest.fail(f"the state is not d80d923's within {TOL:g} of each field's largest "
                "magnitude: " + "; ".join(misses))

"""A body force a(x, y, t) beyond gravity, evaluated at each RK4 stage's time.

A drop with a free surface all round, no gravity, no shifting (whose consistent terms are
not pair-antisymmetric): the internal forces then conserve momentum, so the drop's total
momentum under a uniform a(t) = (A sin wt, 0) is M A (1 - cos wt) / w, which RK4 with the
stage times integrates to O(dt^4).
"""

import math

import numpy as np
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

A, W = 0.5, 4.0  # m/s^2, 1/s


def _momentum_error(cfl):
    """(relative error of the x momentum at the end, y momentum / (M A))."""
    case = build_case("elliptic_drop", ["dx=0.1", "t_end=0.4", f"cfl={cfl}"], ["shifting=0"])
    case.body_force = lambda x, y, t: (A * math.sin(W * t) + 0.0 * x, 0.0 * y)
    sim = Simulation(case, MPI.COMM_SELF, None)
    px0 = float((sim.mass * sim.vel[:, 0]).sum())  # the drop's initial strain flow: 0
    sim.run()
    assert np.isfinite(sim.rho).all()
    m = sim.mass.sum()
    px = float((sim.mass * sim.vel[:, 0]).sum()) - px0
    want = m * A * (1.0 - math.cos(W * sim.t)) / W
    return px / want - 1.0, float((sim.mass * sim.vel[:, 1]).sum()) / (m * A)


def test_time_dependent_body_force_moves_the_momentum_exactly():
    """Measured: 1.56e-8 at CFL 1.5 (20 steps), 9.8e-10 at 0.75: the ratio 16 of RK4."""
    coarse, py = _momentum_error(1.5)
    fine, _ = _momentum_error(0.75)
    assert abs(coarse) < 3e-8 and abs(py) < 1e-12
    assert 12.0 < coarse / fine < 20.0  # fourth order: the stage times are right

"""Free-surface elevation probes of the standing wave against the linear solution."""

import numpy as np
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation


def test_standing_wave_amplitude_at_a_quarter_period():
    """At t = T/4 the antinodes x = L/2 (trough) and x = 0 (crest, one wavelength) reach
    -A and +A in linear theory. eps = 0.1 (kA = 0.31) makes the crest higher and the
    trough shallower at second order, by the same amount; their half-difference is the
    first-order amplitude: within 5 % of A at dx = H/40 (measured 0.989 A; 0.866 A at
    H/20, 1.024 A at H/80). eta(0) = 0 by definition."""
    case = build_case("standing_wave", ["dx=0.025", "length=1", "periods=0.25",
                                        "samples=8"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    sim.run()
    eta = sim.diag.array("elevation")
    amp = case.extra["amplitude"]
    assert np.all(eta[0] == 0.0)
    trough, crest = eta[-1] / amp
    assert trough < 0 < crest
    assert abs(0.5 * (crest - trough) - 1.0) < 0.05, (crest, trough)
    # the second-order set-up is positive at both antinodes and O(kA) A
    assert 0 < crest + trough < 0.5, (crest, trough)

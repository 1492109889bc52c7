"""ULPH-ESDT's free-surface detection made in the moments' pass over the pairs (the
default, ``fused_detect``) against the separate detection loop: bitwise the same run.

The scheme is built twice in one process: as it is, and with the fusion off (the moments
loop compiled without the detection's sums and the plans made anew), on a dam break where
the free surface moves and its classes change from step to step.
"""

import numpy as np
from mpi4py import MPI

from pulph.case import build_case
from pulph.physics import ulph
from pulph.simulation import Simulation


def run(fused, steps=150):
    case = build_case("dam_break", ["dx=0.04", "scheme=ulph-esdt", "snapshots=0"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    sch = sim.scheme
    assert sch.fused_detect  # the default has the fusion
    if not fused:
        o = sch.options
        sch.fused_detect = False
        sch.moments_loop = ulph.moments_loop(ulph.MomentTerms(o.m_prime, o.m_iso > 0))
        for cache in ("_plan_cache", "_part_cache"):
            sch.__dict__.pop(cache, None)
    names = [item.name for item in sch._plans()[0] if hasattr(item, "run")]
    assert ("detect+moments" in names) == fused and ("detect" in names) != fused
    sim.run(steps, finish=False)
    out = sim.gather()
    return out, int(np.count_nonzero(sim.nb.loc.is_free[:sim.nb.loc.n_own]))


def test_the_fused_detection_gives_bitwise_the_separate_loops_run():
    (a, free_a), (b, free_b) = run(True), run(False)
    assert free_a == free_b > 0
    for k in ("pos", "vel", "rho", "mass"):
        assert np.array_equal(a[k], b[k]), k

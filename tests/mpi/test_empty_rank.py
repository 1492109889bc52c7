"""A rank that owns no particle still takes part in every collective (no hang)."""

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.io.snapshot import read_snapshot
from pulph.simulation import Simulation


@pytest.mark.mpi(min_size=2)
def test_dam_break_with_an_empty_slab_steps_and_writes(mpi_tmp_path):
    world = MPI.COMM_WORLD
    case = build_case("dam_break", ["dx=0.05", "t_end=0.05", "snapshots=0.02"])
    sim = Simulation(case, world, mpi_tmp_path)
    # force the last slab to lie where there is no water
    lo, hi = case.lo[0], case.hi[0]
    n = world.size
    bounds = np.linspace(lo, 0.5 * (hi - lo) + lo, n)
    sim.slabs.bounds = np.append(bounds, hi)
    sim.rebuild_due = True
    sim._begin_step()  # migrate into the new slabs
    counts = sim.slabs.counts(len(sim.ids))
    assert counts[-1] == 0 and counts.sum() == sim.n_total
    sim.run(5)
    snap = read_snapshot(sim.outputs.out_dir / sim.outputs.snapshots[-1][0], world)
    total = world.allreduce(len(snap["id"]))
    assert total == sim.n_total
    assert world.allreduce(int(not np.all(np.isfinite(snap["density"])))) == 0


@pytest.mark.mpi(min_size=2)
def test_rebalance_evens_the_counts_and_keeps_every_particle():
    world = MPI.COMM_WORLD
    case = build_case("standing_wave", ["dx=0.05"])
    sim = Simulation(case, world, None)
    before = sim.gather()
    r = 2.1 * case.h
    sim.slabs.bounds = np.array([0.0] + [r * (k + 1) for k in range(world.size - 1)] + [2.0])
    sim.rebuild_due = True  # new bounds: migrate at the next step, as a rebalance does
    sim._begin_step()
    assert sim.maybe_rebalance()
    sim._begin_step()
    counts = sim.slabs.counts(len(sim.ids))
    assert counts.max() / counts.mean() < 1.1
    after = sim.gather()
    assert np.array_equal(before["id"], after["id"])
    assert np.array_equal(before["pos"], after["pos"])

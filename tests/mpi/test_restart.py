"""A run stopped and resumed from its snapshot ends exactly where the whole run ends.

Run by the 2- and 3-rank suites; the second test continues on 1 rank what they wrote.
"""

import numpy as np
import pytest
from mpi4py import MPI

h5py = pytest.importorskip("h5py")
pytestmark = pytest.mark.skipif(not h5py.get_config().mpi, reason="h5py without MPI")

from pulph.case import build_case  # noqa: E402
from pulph.config import ConfigError  # noqa: E402
from pulph.io.restart import latest_state  # noqa: E402
from pulph.simulation import Simulation  # noqa: E402

STEPS = 30
# ULPH-ESDT carries the most state across a step (evolving masses, classes); dx = H/25
SCHEME = ["scheme=ulph-esdt", "h_dx=1.35", "dx=0.04", "periods=10"]
FIELDS = ("pos", "vel", "rho", "mass")
SERIES = ("time", "kinetic_energy", "mechanical_energy", "elevation", "n_particles")


def _sim(comm, out, extra=(), options=()):
    if out is not None and comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
    comm.Barrier()
    sim = Simulation(build_case("standing_wave", [*SCHEME, *extra], list(options)), comm,
                     out)
    # a sample every 4 steps: the split at 14 falls between samples
    sim.outputs.diagnostics.steps = 4
    return sim


def _same_dir(comm, path):
    return comm.bcast(path, root=0)


# the Stormer-Verlet integrator carries rates from step to step: they are in the state file
INTEGRATORS = {"rk4": ("integrator=rk4",), "verlet": ("integrator=verlet", "cfl=0.7")}


@pytest.mark.parametrize("integ", sorted(INTEGRATORS))
def test_resumed_run_equals_the_uninterrupted_run(mpi_tmp_path, integ):
    comm = MPI.COMM_WORLD
    base = _same_dir(comm, mpi_tmp_path)
    opts = INTEGRATORS[integ]
    whole = _sim(comm, base / "whole", options=opts)
    whole.run(STEPS)
    ref = whole.gather()
    first = _sim(comm, base / "split", options=opts)
    first.run(14)  # ends with a snapshot at step 14 (and a sample there)
    second = _sim(comm, base / "split", options=opts)
    second.restore(latest_state(base / "split"))
    assert second.step_count == 14
    second.run(STEPS - 14)
    got = second.gather()
    # the same rank count and the writer's slab bounds: the same sums in the same order
    for name in FIELDS:
        assert np.array_equal(got[name], ref[name]), name
    if comm.rank == 0:  # rank 0 holds and writes the diagnostics
        # the split history is the whole run's plus the sample that ended the first part
        t_split, t_whole = second.diag.array("time"), whole.diag.array("time")
        extra = ~np.isin(t_split, t_whole)
        assert np.all(np.diff(t_split) > 0)
        assert np.array_equal(t_split[extra], [first.t])
        for name in SERIES:
            a, b = second.diag.array(name)[~extra], whole.diag.array(name)
            assert a.shape == b.shape and np.array_equal(a, b), name
        with h5py.File(base / "split" / "diagnostics.h5") as f:  # the file, not only memory
            assert np.array_equal(f["mechanical_energy"][()][~extra],
                                  whole.diag.array("mechanical_energy"))
    comm.Barrier()


def test_resume_on_another_rank_count_and_a_wrong_config(mpi_tmp_path):
    comm = MPI.COMM_WORLD
    base = _same_dir(comm, mpi_tmp_path)
    first = _sim(comm, base / "run")
    first.run(10)
    ref = first.gather()
    state = latest_state(base / "run")
    verdict = ""
    if comm.rank == 0:
        # one process continues what all ranks wrote, and agrees to round-off
        one = _sim(MPI.COMM_SELF, None)
        one.restore(state)
        got = one.gather()
        for name in FIELDS:
            err = np.abs(got[name] - ref[name]).max()
            if err != 0.0:
                verdict += f" {name} differs by {err:.3g} after the restore"
        one.run(5)
        if one.step_count != 15 or not np.isfinite(one.gather()["rho"]).all():
            verdict += " the one-rank continuation did not step"
        # another parameter set cannot take this state, and says what differs
        other = _sim(MPI.COMM_SELF, None, ["eps=0.05"])
        try:
            other.restore(state)
            verdict += " a state of another configuration was accepted"
        except ConfigError as e:
            if "params.eps" not in str(e):
                verdict += f" unclear error: {e}"
    verdict = comm.bcast(verdict, root=0)
    assert verdict == ""

"""Checks of how the ranks were launched, before anything else runs.

A Python whose ``mpi4py`` (or ``h5py``) was built for another MPI than the ``mpirun`` or
``srun`` that started it does not fail: every process comes up as rank 0 of a world of
one, and N copies of one run would race for the same output folder. The launcher says
how many processes it started in its environment; a world smaller than that is refused.
"""

from __future__ import annotations

import os

# (size variable, rank variable) of the launchers: Open MPI's mpirun, the PMI of MPICH,
# Intel MPI and Cray, and a SLURM job step (srun; not the batch script, which has no
# step size of its own unless inside srun)
LAUNCHERS = (("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"), ("PMI_SIZE", "PMI_RANK"),
             ("SLURM_STEP_NUM_TASKS", "SLURM_PROCID"))


def launched_size(environ=None) -> tuple[int, int, str] | None:
    """(processes, this process's index, variable) the launcher announced, or None."""
    env = os.environ if environ is None else environ
    for size_var, rank_var in LAUNCHERS:
        try:
            size = int(env.get(size_var, ""))
            rank = int(env.get(rank_var, "0"))
        except ValueError:
            continue
        if size > 1:
            return size, rank, size_var
    return None


def launch_error(world_size: int, environ=None) -> tuple[str, bool] | None:
    """(message, whether this process should print it) when a launcher started more
    processes than the MPI world holds; None when the launch is consistent."""
    found = launched_size(environ)
    if found is None or world_size >= found[0]:
        return None
    size, rank, var = found
    return (f"the launcher started {size} processes ({var}) but MPI sees a world of "
            f"{world_size}: mpi4py is built for another MPI than this launcher; rebuild it "
            "with the launcher's mpicc (pip install --no-binary=mpi4py mpi4py) or use the "
            "launcher of the MPI it was built for", rank == 0)


def h5py_error(world_size: int) -> str | None:
    """A message when several ranks would write with an h5py built without MPI."""
    if world_size == 1:
        return None
    import h5py

    if h5py.get_config().mpi:
        return None
    return ("h5py is built without MPI, so the ranks cannot write their output together; "
            "build it with CC=mpicc HDF5_MPI=ON (bash scripts/setup.sh does)")

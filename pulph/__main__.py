"""Entry point: ``mpirun -n 2 python -m pulph CASE``. Installs the MPI abort hook first."""

import os
import sys

from pulph.parallel.comm import install_abort_hook

install_abort_hook()

from pulph.cli import main  # noqa: E402

try:
    status = main()
    sys.stdout.flush()
except BrokenPipeError:
    # the reader of a listing went away (``--schemes | head``): not an error; silence the
    # flush at exit too, as the Python documentation advises
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    status = 0
import pulph.io  # noqa: E402

if pulph.io.HDF5_LEFT_BROKEN:  # end without HDF5's exit handler, which would crash
    sys.stdout.flush()
    sys.stderr.flush()
    from mpi4py import MPI

    MPI.Finalize()
    os._exit(status)
sys.exit(status)

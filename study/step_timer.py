"""Per-step wall times of one scene, for study/redesign_timing.py (run under mpirun).

    mpirun -n 2 python study/step_timer.py STEPS CASE [KEY=VALUE ...] [+KEY=VALUE ...]

(KEY=VALUE: a case parameter; +KEY=VALUE: a scheme option, as --scheme KEY=VALUE.)

Uses whichever ``pulph`` is first on PYTHONPATH (so it times an older checkout as well):
builds the case, compiles, takes 10 untimed steps, then times STEPS steps one by one
(each between barriers, so the slowest rank sets it) and prints, on rank 0, one JSON line
with the median and the minimum ms/step and the time step dt [s].
"""

import json
import statistics
import sys
import time

from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation
from pulph.warmup import warm_up


def main():
    steps, name, rest = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
    sets = [a for a in rest if not a.startswith("+")]
    scheme = [a[1:] for a in rest if a.startswith("+")]
    comm = MPI.COMM_WORLD
    warm_up(comm)
    sim = Simulation(build_case(name, sets, scheme), comm, None)
    for _ in range(10):
        sim.step()
    times = []
    for _ in range(steps):
        comm.Barrier()
        t0 = time.perf_counter()
        sim.step()
        comm.Barrier()
        times.append(1e3 * (time.perf_counter() - t0))
    if comm.rank == 0:
        sys.stdout.write(json.dumps({"median": statistics.median(times), "min": min(times),
                                     "n": sim.n_total, "dt": sim.dt}) + "\n")


if __name__ == "__main__":
    main()

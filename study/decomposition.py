"""1 rank against N ranks after 50 steps of the standing wave at dx = H/50: the largest
relative differences by particle id and in the energy diagnostics, for both schemes.

    mpirun -n 2 python study/decomposition.py
    mpirun --oversubscribe -n 3 python study/decomposition.py
"""

import logging

import numpy as np
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

log = logging.getLogger("bench")


def run(comm, extra):
    sim = Simulation(build_case("standing_wave", ["dx=0.02", "periods=10", *extra]), comm,
                     None)
    sim.outputs.diagnostics.steps = 10
    sim.run(50)
    return sim, sim.gather()


def main():
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    world = MPI.COMM_WORLD
    for extra in (["scheme=delta-plus-sph"], ["scheme=ulph-esdt", "h_dx=1.35"]):
        par, pg = run(world, extra)
        if world.rank != 0:
            continue
        ser, sg = run(MPI.COMM_SELF, extra)
        parts = {k: np.abs(pg[k] - sg[k]).max() / np.abs(sg[k]).max()
                 for k in ("pos", "vel", "rho")}
        diag = {k: np.abs(par.diag.array(k) - ser.diag.array(k)).max()
                / np.abs(ser.diag.array(k)).max()
                for k in ("kinetic_energy", "mechanical_energy")}
        log.info("%d ranks, %s: particles %s; diagnostics %s", world.size, extra[0],
                 {k: f"{v:.2e}" for k, v in parts.items()},
                 {k: f"{v:.2e}" for k, v in diag.items()})


if __name__ == "__main__":
    main()

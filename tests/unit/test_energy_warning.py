"""Finding 6: an inviscid run whose mechanical energy rises above E0 by more than 5 %
says so, once, with the time (the scheme created it)."""

import logging

from mpi4py import MPI

from pulph.case import build_case
from pulph.outputs import ENERGY_RISE
from pulph.simulation import Simulation


def _sim(sets):
    return Simulation(build_case("standing_wave", ["dx=0.1", "length=1", *sets]),
                      MPI.COMM_SELF, None)


def test_energy_created_in_an_inviscid_run_is_reported_once(caplog):
    sim = _sim([])
    caplog.set_level(logging.WARNING, logger="pulph.outputs")
    sim.outputs.sample(sim)
    assert "rose to" not in caplog.text
    sim.vel *= (1 + 2 * ENERGY_RISE) ** 0.5  # Ek (= Em, the state unmoved) up by 10 %
    sim.t = 0.123
    sim.outputs.sample(sim)
    sim.outputs.sample(sim)
    assert caplog.text.count("the mechanical energy rose to 1.1 E0 at t=0.123 s") == 1


def test_a_viscous_run_is_not_watched():
    assert not _sim(["re=500"]).outputs.watch_energy
    assert _sim([]).outputs.watch_energy

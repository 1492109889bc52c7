"""1, 2 and 3 ranks give the same diagnostics and the same particles by id."""

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

STEPS = 50
SCHEMES = [["scheme=delta-plus-sph"], ["scheme=ulph-esdt", "h_dx=1.35"]]
# scheme options whose loops read more of the neighbours (the blend toward the
# neighbours' mean M reads their M across the seam and the wall)
VARIANTS = [*[(e, []) for e in SCHEMES],
            (["scheme=ulph-esdt", "h_dx=1.35"], ["m_iso_ref=smooth"]),
            # ULPH's default is Stormer-Verlet (its carried rates migrate with their
            # particles); RK4, the other integrator, as a variant
            (["scheme=ulph-esdt", "h_dx=1.35"], ["integrator=rk4"])]
# the force criterion's coefficient that splits most of the first 30 steps of the coarse
# dam break: ULPH's Verlet step (CFL 0.6) is shorter than delta-plus-SPH's RK4 step (1.5)
SPLIT_CFL = {"scheme=delta-plus-sph": 0.05, "scheme=ulph-esdt": 0.03}


def _state_differences(pg, sg) -> str:
    """What differs between two gathered states beyond 1e-9 of each field's scale."""
    out = ""
    for name in ("pos", "vel", "rho", "mass"):
        err = np.abs(pg[name] - sg[name]).max() / np.abs(sg[name]).max()
        if err > 1e-9:
            out += f" {name} differs by {err:.3g} relative"
    return out


def _run(comm, extra, options=()):
    case = build_case("standing_wave", ["dx=0.02", "periods=10", *extra],  # dx = H/50
                      list(options))
    sim = Simulation(case, comm, None)
    sim.mass_at_start = sim.gather()["mass"]
    sim.outputs.diagnostics.steps = 10
    sim.run(STEPS)
    return sim, sim.gather()


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize(("extra", "options"), VARIANTS,
                         ids=lambda e: " ".join(e[:1]) if e else "defaults")
def test_parallel_matches_serial_by_id(extra, options):
    world = MPI.COMM_WORLD
    par, pg = _run(world, extra, options)
    verdict = ""
    if world.rank == 0:
        ser, sg = _run(MPI.COMM_SELF, extra, options)
        if not np.array_equal(pg["id"], sg["id"]):
            verdict = "particle ids differ"
        for name in ("pos", "vel", "rho", "mass"):  # masses evolve with the ULPH mass flux
            scale = np.abs(sg[name]).max()
            err = np.abs(pg[name] - sg[name]).max() / scale
            if err > 1e-9:
                verdict += f" {name} differs by {err:.3g} relative"
        for name in ("kinetic_energy", "potential_energy", "compressible_energy",
                     "mechanical_energy"):
            a, b = par.diag.array(name), ser.diag.array(name)
            err = np.abs(a - b).max() / np.abs(b).max()
            if len(a) != len(b) or err > 1e-9:
                verdict += f" {name} differs by {err:.3g}"
        # the elevation probes (one at the periodic end x = 0) reduce over ranks too
        a, b = par.diag.array("elevation"), ser.diag.array("elevation")
        if a.shape != b.shape or not np.isfinite(a).all() or np.abs(a - b).max() > 1e-12:
            verdict += f" elevation differs: {a[-1]} against {b[-1]} m"
        if par.evolve_mass:  # the ULPH mass flux moves mass between particles, conserving it
            m0 = par.mass_at_start
            moved = np.abs(pg["mass"] - m0).max() / m0.max()
            drift = abs(pg["mass"].sum() - m0.sum()) / m0.sum()
            if not (moved > 1e-9 and drift < 1e-13):
                verdict += f" mass flux: moved {moved:.3g}, total drift {drift:.3g}"
    verdict = world.bcast(verdict, root=0)
    assert verdict == ""


@pytest.mark.mpi(min_size=2)
def test_halo_and_ghost_neighbours_match_brute_force():
    """Every owned particle sees exactly the periodic/mirrored neighbours it should."""
    world = MPI.COMM_WORLD
    case = build_case("standing_wave", ["dx=0.05", "length=2.0"])
    sim = Simulation(case, world, None)
    sim._begin_step()
    allp = sim.gather()
    loc = sim.nb.loc
    bad = 0
    L = 2.0
    for i in range(loc.n_own):
        got = {int(loc.key[j]) for j in sim.nb.pairs.index[sim.nb.pairs.start[i]:
                                                               sim.nb.pairs.start[i + 1]]}
        want = set()
        for shift in (-L, 0.0, L):
            for mirror in (0, 2):
                q = allp["pos"].copy()
                q[:, 0] += shift
                if mirror:
                    q[:, 1] *= -1
                d = np.hypot(*(q - loc.pos[i]).T)
                for j in np.flatnonzero(d < sim.nbr_radius):
                    jid = int(allp["id"][j])
                    if not (jid == loc.ids[i] and shift == 0 and not mirror):
                        want.add(jid * 16 + mirror)
        bad += got != want
    assert world.allreduce(bad) == 0


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("extra", SCHEMES, ids=lambda e: e[0])
def test_split_steps_are_the_same_on_every_rank_count(extra):
    """The force criterion (docs/method.md §5.2) splits a step from the global largest
    |a|, so ranks split alike and the particles stay those of one rank. A small
    coefficient makes it split from the first steps of a coarse dam break (walls, a free
    surface, and in ULPH-ESDT the mass flux)."""
    world = MPI.COMM_WORLD

    def run(comm):
        case = build_case("dam_break", ["dx=0.04", *extra],
                          [f"force_cfl={SPLIT_CFL[extra[0]]}"])
        sim = Simulation(case, comm, None)
        sim.run(30)
        return sim, sim.gather()

    par, pg = run(world)
    verdict = ""
    if world.rank == 0:
        ser, sg = run(MPI.COMM_SELF)
        if not (ser.split_steps > 10 and (par.split_steps, par.max_split)
                == (ser.split_steps, ser.max_split) and par.t == ser.t):
            verdict = (f"split {par.split_steps} (<= {par.max_split}) steps on "
                       f"{world.size} ranks, {ser.split_steps} (<= {ser.max_split}) on one")
        verdict += _state_differences(pg, sg)
    verdict = world.bcast(verdict, root=0)
    assert verdict == ""


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("extra", SCHEMES, ids=lambda e: e[0])
def test_a_solid_across_slabs_is_the_same_on_every_rank_count(extra):
    """The tank with a block in its middle (walls inside the box, pulph/solids.py): the
    slabs cut the block (two ranks at its middle, three beside its faces), so its ghosts
    come from owned and halo rows alike; the particles are those of one rank, and the
    coarse lattice moves them (a state at rest would hide a missing ghost)."""
    world = MPI.COMM_WORLD

    def run(comm):
        case = build_case("hydrostatic_tank", ["dx=0.05", "block=0.4", *extra])
        sim = Simulation(case, comm, None)
        sim.run(60)
        return sim, sim.gather()

    par, pg = run(world)
    cuts = par.bounds[1:-1]
    verdict = ""
    if world.rank == 0:
        ser, sg = run(MPI.COMM_SELF)
        (block,) = ser.case.solids
        x0, x1 = block.vertices[0][0], block.vertices[1][0]
        if not np.any(np.abs(cuts - 0.5 * (x0 + x1)) < 0.5 * (x1 - x0) + par.radius):
            verdict = f"no slab bound {cuts} near the block [{x0}, {x1}]"
        if np.abs(sg["vel"]).max() < 1e-6:
            verdict += " nothing moved"
        verdict += _state_differences(pg, sg)
    verdict = world.bcast(verdict, root=0)
    assert verdict == ""


@pytest.mark.mpi(min_size=2)
def test_verlet_rates_travel_with_their_particles():
    """The Stormer-Verlet step carries each particle's continuity rates to the next step
    (pulph/integrator.py): in a collapsing dam break particles change rank, and the run
    is still that of one rank (and the force criterion, which then reads the last step's
    stages only, splits alike)."""
    world = MPI.COMM_WORLD

    def run(comm):
        case = build_case("dam_break", ["dx=0.04", "scheme=ulph-esdt", "h_dx=1.35"],
                          ["integrator=verlet", "cfl=0.7", "force_cfl=0.03"])
        sim = Simulation(case, comm, None)
        start = set(sim.ids.tolist())
        sim.run(150)
        moved = comm.allreduce(len(start - set(sim.ids.tolist())))
        return sim, sim.gather(), moved

    par, pg, moved = run(world)
    verdict = "" if moved > 0 else "no particle changed rank"
    if world.rank == 0:
        ser, sg, _ = run(MPI.COMM_SELF)
        if (par.split_steps, par.t) != (ser.split_steps, ser.t) or ser.split_steps == 0:
            verdict += (f" split {par.split_steps} steps on {world.size} ranks, "
                        f"{ser.split_steps} on one")
        verdict += _state_differences(pg, sg)
    verdict = world.bcast(verdict, root=0)
    assert verdict == "", verdict

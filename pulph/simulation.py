"""The time-step loop: migrate -> neighbourhood -> integrator stages -> checks -> outputs.

A step migrates the particles to the slabs that hold them, builds the neighbourhood
(halo, images, ghosts, neighbour lists with a skin that covers the step's motion) and
lets the integrator call the scheme's rates at each stage; the scheme's own plan says
which loops run and what is exchanged (pulph/schemes/). Outputs are handlers on
schedules (pulph/outputs.py); reductions and gathers are in pulph/parallel/.
"""

from __future__ import annotations

import contextlib
import json
import logging
import signal
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
from mpi4py import MPI

from pulph.case import Case
from pulph.config import ConfigError
from pulph.geometry import crossed_walls, wrap_periodic
from pulph.initial import balanced_slab_bounds, own_particles
from pulph.integrator import integrator
from pulph.io import OutputError
from pulph.neighbourhood import Neighbourhood
from pulph.outputs import Outputs, step_count_to
from pulph.parallel.collectives import gather_by_id, max_over_ranks, sum_over_ranks, total
from pulph.parallel.comm import first_error
from pulph.parallel.exchange import Slabs
from pulph.parallel.slabs import TooManyRanks, balanced_bounds, imbalance
from pulph.physics.timestep import contact_substeps, substeps
from pulph.physics.wallforce import (
    corner_repulsion,
    spring_loops,
    spring_omega2,
    spring_range,
)
from pulph.progress import Progress
from pulph.schemes import Scene
from pulph.schemes.options import step_cfl
from pulph.solids import corners, distance_to_walls, mirrors
from pulph.warmup import warm_up

log = logging.getLogger(__name__)

SKIN = 0.05  # least neighbour skin, as a fraction of the support radius 2h
# the skin of a step covers SKIN_MOTION times the farthest a particle can move in it
# (umax dt; the check after the step allows half the skin to each particle of a pair)
SKIN_MOTION = 4.0
# the neighbour lists are made within 2h LIST_SKIN beyond the step's radius and kept over the
# steps while that covers each step's radius plus twice the farthest motion since they were
# made (Verlet lists, docs/method.md §5.1); study/results/verlet_lists.md has the choice
LIST_SKIN = 0.2
REBALANCE_EVERY = 50  # steps between load-imbalance checks
REBALANCE_ABOVE = 1.10  # max/mean particle count that triggers a rebalance


class Unstable(RuntimeError):
    """The run left the range where the scheme is valid."""


class Stopped(RuntimeError):
    """A stop was requested (a signal on some rank); the state is in the checkpoint."""


class Simulation:
    """One run of a case on a communicator (serial = one rank, same code).

    Collective: construction and every stepping method must be called on all ranks.
    """

    def __init__(self, case: Case, comm=MPI.COMM_WORLD, out_dir: Path | None = None):
        self.case, self.comm = case, comm
        self.rank, self.size = comm.Get_rank(), comm.Get_size()
        choice, box = case.scheme, case.box
        self.dim = case.dim  # 2 or 3: the width of pos and vel and the loops' variant
        self.springs = spring_loops(self.dim)
        self.h = case.h
        # the neighbour radius of each step (nbr_radius) lies between 2h (1 + SKIN) and
        # 2h (1 + skin_max), the skin the case's Mach number may need; the lists are made
        # within 2h LIST_SKIN more than the step's radius (at most list_radius, the halo
        # radius) and kept while that covers the motion since (_begin_step)
        self.skin_max = max(SKIN, 0.5 * SKIN_MOTION * case.mach * step_cfl(choice.options))
        self.nbr_radius = 2.0 * self.h * (1.0 + SKIN)
        # a wall of a solid that is not horizontal mirrors across x: a ghost within the
        # radius of a slab may come from a particle up to twice the radius beyond the
        # ghost, so the halo (and the narrowest slab) is three radii wide
        self.mirrors = mirrors(case.solids, case.lo, case.hi)  # the walls of solids
        across_x = any(abs(m.n[0]) > 1e-12 for m in self.mirrors)
        self.gravity = np.asarray(case.gravity, dtype=np.float64)
        for skin in (self.skin_max + LIST_SKIN, self.skin_max):
            # the halo radius is the list radius; where the slabs cannot be that wide, the
            # lists are made within the largest step radius and so made every step
            self.list_radius = 2.0 * self.h * (1.0 + skin)
            self.radius = self.list_radius * (3.0 if across_x else 1.0)
            try:
                self.bounds = balanced_slab_bounds(case, comm, self.radius)
                break
            except TooManyRanks:
                if skin == self.skin_max:
                    raise
                log.info("slabs too narrow for kept neighbour lists: rebuilt every step")
        # a solid's ghosts are chosen and weighted by where they are (solids.cell_weight,
        # the fluid beyond a thin solid), so with solids the lists are made every step
        self.keep_lists = not case.solids
        self.pos_built = None  # the owned positions [m] the lists were made at
        self.moved = 0.0  # the farthest any particle moved since then [m] (global)
        self.builds = 0  # how many times the lists were made
        self.slabs = Slabs(comm, case.lo[0], case.hi[0], box.periodic(0), self.bounds,
                           self.radius)
        self.set_state(*own_particles(case, self.bounds, self.rank))
        self.n_total = total(comm, len(self.ids))
        if self.n_total == 0:
            raise ConfigError(f"case {case.name}: its fluid(x, y) selects no point of the "
                              f"lattice (dx={case.dx:g} m in the box {case.lo} to {case.hi})")
        for axis in range(1, self.dim):  # one image each way covers a periodic y or z
            if box.periodic(axis) and box.length(axis) < self.list_radius:
                raise ConfigError(f"the periodic axis {'xyz'[axis]} is {box.length(axis):g} m "
                                  f"long, shorter than the neighbour radius "
                                  f"{self.list_radius:g} m (2h and its skin)")
        # a free surface wherever the fluid has one: an open side, or a box it does not fill
        nx = case.lattice_shape()[0]
        room = (nx * case.points_per_column() if not case.solids
                else len(case.columns(np.arange(nx), False)[0]))
        self.has_free_surface = choice.free_surface and (box.has_open_side()
                                                         or self.n_total < room)
        self.scheme = choice.build(Scene(case.dx, self.h, case.c0, case.rho0, case.nu,
                                         tuple(case.gravity), self.has_free_surface,
                                         self.dim))
        warm_up(comm, [self.scheme])  # compile its loops, rank 0 first
        self.dt = self.scheme.time_step()
        self.dt_sub = self.dt  # the (sub)step being integrated [s]
        # the force criterion (docs/method.md §5.2): its coefficient (0 = off), the largest
        # |a| over all particles at the last step's first stage [m/s^2], and how many
        # steps it split, at most into how many substeps
        self.force_cfl = float(getattr(choice.options, "force_cfl", 0.0))
        self.a_max = 0.0
        # the largest |a| at any stage of this step (local), and of the last step (global)
        self.a_stages, self.a_prev = 0.0, 0.0
        self.split_steps, self.max_split = 0, 1
        # the contact criterion (docs/method.md §5.2): this step's first-stage largest
        # local rate, and the global speed the step started with (umax)
        self.wall_cfl = float(getattr(choice.options, "wall_cfl", 0.0))
        self.contact_rate, self.umax = 0.0, 0.0
        self._deciding = False  # True while the first stage that decides the split runs
        self.evolve_mass = self.scheme.evolves_mass
        self.integrator = integrator(self.scheme.integrator_name)
        self.rates_parts = self.scheme.takes_parts()  # else it computes all at each stage
        # the per-particle rates an integrator carries to the next step (float64[n_own, k];
        # None before the first step of a run that has them: they are made there)
        self.carry = None
        self.t, self.step_count, self.wall = 0.0, 0, 0.0
        self.walls = box.walls()
        # the wall spring: its range per wall, from the initial lattice (docs/method.md §6)
        self.spring_r0 = [spring_range(case.image_gap(axis)) for axis, _, _ in self.walls]
        self.spring_omega2 = spring_omega2(self.h, case.c0)
        # the contact spring's range over a particle's size (0: the scheme has none)
        self.contact = float(getattr(self.scheme.options, "contact", 0.0))
        # the walls of solids: no lattice point is closer than dx/2 to one (Case.columns),
        # so dx is their image gap
        self.solid_r0 = spring_range(case.dx) if case.solids else 0.0
        self.corners = corners(case.solids, case.lo, case.hi)
        self.nb = Neighbourhood(self.slabs, self.walls, self.gravity, case.rho0, case.c0,
                                self.h, self.scheme.fields(),
                                (case.lo[1], case.hi[1]) if box.periodic(1) else None,
                                spring_r0=self.spring_r0, solids=case.solids,
                                mirrors=self.mirrors, box=(tuple(case.lo), tuple(case.hi)),
                                solid_r0=self.solid_r0, blend=case.dx,
                                periodic_z=((case.lo[2], case.hi[2])
                                            if self.dim == 3 and box.periodic(2) else None))
        self.probes = np.asarray(case.probes if self.has_free_surface else (), np.float64)
        if len(self.probes):  # the probes read the classes: classify the initial state
            self._begin_step()
            self.nb.refresh_state(self.pos, self.vel, self.rho)
            self._classify()
        self.e0, _, _, self.y0 = Outputs.measure(self)  # (Ek, Ep, Ec), probes at t = 0
        cfg = {"case": case.name, "source": case.source,
               "params": asdict(case.params) if case.params else {},
               "scheme": choice.asdict(), "c0": case.c0, "rho0": case.rho0, "nu": case.nu,
               "gravity": list(case.gravity), "h": self.h, "dt": self.dt,
               "ranks": self.size, "n_particles": self.n_total, "period": case.period,
               # the box as pictures draw it (pulph/view.py), without rebuilding the case
               "box": {"lo": list(case.lo), "hi": list(case.hi), "dx": case.dx,
                       "sides": dict(case.boundaries),
                       "solids": [s.ccw().tolist() for s in case.solids]}}
        self.config_json = json.dumps(cfg, default=str)
        self.outputs = Outputs(self, out_dir)
        self.n_steps = step_count_to(case.t_end, self.dt)
        self.stop_signal = 0  # set (to a signal number) by a signal handler
        self._requests = (False, 0)

    @property
    def diag(self):
        return self.outputs.diag

    def set_state(self, ids, pos, vel, rho, mass, cls=None, carry=None):
        """The owned particles (contiguous copies; classes 0 unless given; the
        integrator's carried rates, float64[n, k], if it has them)."""
        self.ids = np.ascontiguousarray(ids, dtype=np.int64)
        self.pos = np.ascontiguousarray(pos, dtype=np.float64)
        self.vel = np.ascontiguousarray(vel, dtype=np.float64)
        self.rho = np.ascontiguousarray(rho, dtype=np.float64)
        self.mass = np.ascontiguousarray(mass, dtype=np.float64)
        self.cls_own = (np.zeros(len(self.ids), np.int8) if cls is None
                        else np.ascontiguousarray(cls, dtype=np.int8))
        self.carry = None if carry is None else np.ascontiguousarray(carry, dtype=np.float64)
        self.rebuild_due = True  # new rows: the next step makes its lists anew

    def restore(self, path: Path):
        """Continue from a snapshot or checkpoint of this case (Outputs.restore)."""
        self.outputs.restore(self, path)

    # ------------------------------------------------------------------ a step
    def _begin_step(self):
        """The step's neighbourhood: the kept lists cut to this step's radius, or, when
        they no longer cover it, migrate and make them anew. Collective (every rank
        decides alike: ``moved`` and umax are global)."""
        # a pair within this step's radius at any of its stages was within
        # nbr_radius + 2 moved + (nbr_radius - 2h) when the lists were made (each particle
        # moves at most half this step's skin in it, or the step check stops the run)
        need = 2.0 * self.nbr_radius - 2.0 * self.h + 2.0 * self.moved
        if not self.rebuild_due and self.keep_lists and need <= self.nb.radius:
            self.nb.narrow(self.nbr_radius)
            return
        cols = [self.pos, self.vel, self.rho, self.mass, self.cls_own]
        if self.carry is not None:  # the integrator's rates travel with their particles
            cols.append(self.carry)
        floats = np.column_stack(cols)
        self._wrap(floats)
        ids, f = self.slabs.migrate(self.ids, floats)
        d = self.dim
        c = 2 * d + 3
        self.set_state(ids, f[:, 0:d], f[:, d:2 * d], f[:, 2 * d], f[:, 2 * d + 1],
                       f[:, 2 * d + 2].astype(np.int8),
                       f[:, c:] if self.carry is not None else None)
        self.nb.build(ids, self.pos, self.mass,
                      min(self.nbr_radius + 2.0 * self.h * LIST_SKIN, self.list_radius))
        self.nb.narrow(self.nbr_radius)
        self.rebuild_due = False
        self.pos_built = self.pos.copy()
        self.moved = 0.0
        self.builds += 1

    def _wrap(self, cols):
        """Wrap columns 0 to dim - 1 (x, y[, z] [m]) of ``cols`` into the box along each
        periodic axis, in place."""
        self.slabs.wrap(cols)
        for axis in range(1, self.dim):
            if self.case.box.periodic(axis):
                wrap_periodic(cols[:, axis], self.case.lo[axis], self.case.box.length(axis))

    def wrapped_pos(self):
        """The owned positions [m] with each periodic axis wrapped into the box (a copy):
        between list builds a particle that crossed a periodic side is not yet wrapped
        (the kept lists index its row), so outputs take these."""
        pos = self.pos.copy()
        self._wrap(pos)
        return pos

    def _classify(self):
        """The scheme's once-per-step loops (free-surface classes, moments) on the first
        stage's state; keeps the owned classes for outputs and the next step."""
        self.scheme.first_stage(self.nb)
        self.cls_own = self.nb.loc.cls[:self.nb.loc.n_own].copy()

    def _rates(self, stage, y, part="all"):
        """Time derivatives of y = (pos, vel, rho, mass) of the owned rows at one stage
        (None for the masses unless they evolve): the scheme's rates plus the body force.
        ``part`` (schemes.base.PARTS): "continuity" leaves dvel out (NaN), "momentum"
        drho and dmass (pulph/integrator.py, Stormer-Verlet)."""
        pos, vel, rho = y[0], y[1], y[2]
        self.nb.refresh_state(pos, vel, rho, y[3] if self.evolve_mass else None)
        if stage == 0:
            self._classify()
        if part != "all" and self.rates_parts:
            dpos, dvel, drho, dmass = self.scheme.rates(self.nb, vel, part)
        else:
            dpos, dvel, drho, dmass = self.scheme.rates(self.nb, vel)
        if part == "continuity":  # no forces: the acceleration is not used
            return dpos, dvel, drho, dmass
        if self.nb.has_walls:  # the wall spring, docs/method.md §6
            contact = self._deciding and self.wall_cfl > 0.0
            # the criterion also looks at rows that can close on an image within the step
            rows = self._near_walls(pos, reach=2.0 * self.umax * self.dt if contact else 0.0)
            if len(rows):
                self.springs.wall_repulsion(self.nb.pairs, rows, self.nb.loc.pos,
                                            self.nb.loc.spring_r0, self.spring_omega2, dvel)
                if contact:
                    rates = np.zeros(len(rows))
                    self.springs.contact_rates(self.nb.pairs, rows, self.nb.loc.pos,
                                               self.nb.loc.vel, self.nb.loc.spring_r0,
                                               self.spring_omega2, self.dt, rates)
                    self.contact_rate = max(self.contact_rate, float(rates.max()))
            if self.corners:  # the corners of solids, where no image of its own is
                corner_repulsion(self.corners, pos, self.solid_r0, self.spring_omega2, dvel)
        if self.contact > 0.0:  # the contact spring between fluid rows, docs/method.md §6
            loc = self.nb.loc
            wall_r0 = loc.spring_r0 if self.nb.has_walls else np.zeros(len(loc.pos))
            self.springs.pair_repulsion(self.nb.pairs, loc.particles(), wall_r0,
                                        self.contact, self.spring_omega2, dvel)
        dvel += self.gravity
        if self.case.body_force is not None:  # a(x, y, t) [m/s^2] beyond gravity
            t = self.t + self.integrator.TIMES[stage] * self.dt_sub
            dvel += np.asarray(self.case.body_force(pos[:, 0], pos[:, 1], t)).T
        # every stage's |a| for the next split, but not an acceleration the integrator
        # does not use (Stormer-Verlet's last stage)
        if self.force_cfl > 0.0 and len(dvel) and stage < self.integrator.KICKS:
            self.a_stages = max(self.a_stages,
                                float(np.sqrt(np.einsum("ij,ij->i", dvel, dvel).max())))
        return dpos, dvel, drho, dmass

    def _near_walls(self, pos, reach=0.0):
        """Owned rows closer to a wall plane than its spring's range (plus ``reach`` [m]):
        only they can be within r0 of a ghost (a ghost of any row is at least as far from
        i as the wall). The spring itself acts only within r0 (wall_repulsion)."""
        near = np.zeros(len(pos), dtype=bool)
        for (axis, w, _), r0 in zip(self.walls, self.spring_r0, strict=True):
            near |= np.abs(pos[:, axis] - w) < r0 + reach
        if self.nb.mirrors:  # the walls of solids (segments, their ends included)
            near |= distance_to_walls(self.nb.mirrors, pos) < self.solid_r0 + reach
        return np.flatnonzero(near)

    def _umax(self):
        """Collective: the global maximum speed [m/s] and a finite-state flag.

        The same Allreduce carries the checkpoint and stop requests of every rank (a rank's
        wall clock or a signal it caught), so all ranks act on them at the same step at no
        extra communication; they are kept in ``_requests`` as (checkpoint, signal number).
        """
        sp = np.sqrt(np.einsum("ij,ij->i", self.vel, self.vel)) if len(self.vel) else [0.0]
        moved = 0.0  # since the lists were made [m]
        if (self.keep_lists and self.pos_built is not None and len(self.pos)
                and not self.rebuild_due):
            d = self.pos - self.pos_built
            moved = float(np.sqrt(np.einsum("ij,ij->i", d, d).max()))
        out = max_over_ranks(self.comm, [np.max(sp), 0.0 if np.all(np.isfinite(self.rho))
                                         else 1.0, float(self.outputs.checkpoints.wall_due()),
                                         float(self.stop_signal), moved])
        self._requests = (bool(out[2]), int(out[3]))
        self.moved = float(out[4])
        return float(out[0]), bool(out[1])

    def step(self):
        """Advance one step of size dt, in m equal substeps where the force criterion
        asks (docs/method.md §5.2: m from the largest |a| of this step's first stage and of
        every stage of the step before, global maxima, so the same on every rank).
        Collective."""
        umax, _ = self._umax()
        self.step_count += 1
        m, sub, k1 = 1, 0, None
        while sub < m:
            dt = self.dt / m
            if sub > 0:
                umax, _ = self._umax()
            # a skin that covers this step's motion (the same on every rank: umax is global)
            skin = min(max(SKIN, SKIN_MOTION * umax * dt / (2.0 * self.h)), self.skin_max)
            self.nbr_radius = 2.0 * self.h * (1.0 + skin)
            self._begin_step()
            self.scheme.begin_step(umax)
            y0 = (self.pos.copy(), self.vel.copy(), self.rho.copy(), self.mass.copy())
            carried = self.integrator.CARRIED > 0
            # the rates at y0: RK4's first stage; for an integrator that carries its rates,
            # only to make them at a run's first step (or for the contact criterion)
            first = not carried or self.carry is None or self.wall_cfl > 0.0
            if sub == 0 and self.force_cfl > 0.0:  # the first stage decides the split
                if first:
                    self.umax, self.contact_rate, self._deciding = umax, 0.0, True
                    k1 = self._rates(0, y0)
                    self._deciding = False  # also leaves its local max |a| in a_stages
                # else the last step's stages stand for it (a_prev)
                m = self._substeps()
                dt = self.dt / m
            self.dt_sub = dt
            if carried:
                if self.carry is None:  # the same steps on every rank: no one waits
                    k1 = self._rates(0, y0) if k1 is None else k1
                    self.carry = self.integrator.carried_from(k1, y0[1])
                y1, self.carry = self.integrator.step(y0, self._rates, dt, self.carry)
                self.pos, self.vel, self.rho, self.mass = y1
            else:
                self.pos, self.vel, self.rho, self.mass = self.integrator.step(
                    y0, self._rates, dt, k1=k1 if sub == 0 else None)
            self.t += dt
            self._check(y0[0])
            sub += 1
        if self.force_cfl > 0.0:  # the largest |a| at any stage of this step, for the next
            self.a_prev = float(max_over_ranks(self.comm, [self.a_stages])[0])
            self.a_stages = 0.0

    def _substeps(self):
        """Collective: the substeps m of this step, called right after its first stage,
        when ``a_stages`` holds that stage's largest |a| [m/s^2] on this rank."""
        if self.wall_cfl > 0.0:  # the contact criterion's rate in the same reduction
            a_max, rate = max_over_ranks(self.comm, [self.a_stages, self.contact_rate])
            self.a_max = float(a_max)
        else:
            self.a_max, rate = float(max_over_ranks(self.comm, [self.a_stages])[0]), 0.0
        # and the previous step's stages: a stiff pair that oscillates from step to step
        # passes its rest point, where |a| is small, at every step's start
        m = substeps(self.dt, self.h, max(self.a_max, self.a_prev), self.force_cfl)
        m = max(m, contact_substeps(self.dt, float(rate), self.wall_cfl))
        if m > 1:
            self.split_steps += 1
            self.max_split = max(self.max_split, m)
        return m

    def _check(self, p0):
        """Stop collectively with where and when if the state left the valid range, or a
        particle crossed a wall (the boundary failed: no net puts it back)."""
        msg = None
        if len(self.rho):
            disp = np.sqrt(np.sum((self.pos - p0) ** 2, axis=1))
            limit = 0.5 * (self.nbr_radius - 2.0 * self.h)  # half the skin of this step
            bad = ~np.isfinite(self.rho) | ~np.isfinite(disp) | (disp > limit)
            bad |= np.abs(self.rho / self.case.rho0 - 1.0) > 0.5
            bad |= ~(self.mass > 0.0)  # the ULPH mass flux could in principle empty a particle
            if np.any(bad):
                i = int(np.flatnonzero(bad)[0])
                msg = (f"unstable at t={self.t:.6g} s (step {self.step_count}): particle "
                       f"id {self.ids[i]} at {_point(self.pos[i], '.4g')} m has "
                       f"rho={self.rho[i]:.6g} kg/m^3, mass {self.mass[i]:.4g} "
                       f"{'kg/m' if self.dim == 2 else 'kg'} and moved "
                       f"{disp[i]:.3g} m in one step (at most {limit:.3g} m, half the "
                       f"neighbour skin; the case's mach={self.case.mach:g} bounds it)")
        rows, sides = crossed_walls(self.case.box, self.pos)
        if msg is None and len(rows):
            i = int(rows[0])
            msg = (f"particle id {self.ids[i]} crossed the {sides[0]} wall in step "
                   f"{self.step_count} (t={self.t:.6g} s): from {_point(p0[i], '.4g')} m to "
                   f"{_point(self.pos[i], '.4g')} m at {_point(self.vel[i], '.3g')} m/s"
                   + (f"; {len(rows)} particles crossed in this step" if len(rows) > 1
                      else ""))
        verdict = first_error(self.comm, msg)
        if verdict is not None:
            raise Unstable(verdict)

    def maybe_rebalance(self):
        """Re-cut the slabs when the particle-count imbalance grows. Collective."""
        counts = self.slabs.counts(len(self.ids))
        if self.size == 1 or imbalance(counts) <= REBALANCE_ABOVE:
            return False
        case = self.case
        nb = max(4 * self.size, int(round((case.hi[0] - case.lo[0]) / case.dx)))
        edges = np.linspace(case.lo[0], case.hi[0], nb + 1)
        x = self.pos[:, 0].copy()
        if self.slabs.periodic:
            x -= self.slabs.length * np.floor((x - case.lo[0]) / self.slabs.length)
        hist = sum_over_ranks(self.comm, np.histogram(x, bins=edges)[0].astype(np.int64))
        self.bounds = balanced_bounds(edges, hist, self.size, case.lo[0], case.hi[0],
                                      self.radius)
        self.slabs.bounds = self.bounds
        self.rebuild_due = True
        log.info("rebalanced slabs at step %d: imbalance was %.2f", self.step_count,
                 imbalance(counts))
        return True

    # ------------------------------------------------------------------- a run
    def run(self, n_steps: int | None = None, progress_every: float = 10.0,
            finish: bool = True, tty: bool = False):
        """Step to t_end (or ``n_steps`` steps), with the outputs due; then the end state's
        outputs, unless ``finish`` is False (a caller that runs in pieces, watching the
        state between them, calls ``outputs.finish`` once at its end). Collective.

        Rank 0 reports progress (pulph/progress.py) every ``progress_every`` s of wall time
        as a log line, or, with ``tty`` and a terminal on stderr, as one line redrawn in
        place."""
        left = max(self.n_steps - self.step_count, 0) if n_steps is None else n_steps
        self.outputs.start(self)
        # the target is this invocation's last step (a resumed run starts at its
        # checkpoint's step); the fraction is of the run's own steps to t_end
        progress = Progress(first=self.step_count, last=self.step_count + left,
                            t_end=self.case.t_end, every=progress_every,
                            enabled=self.rank == 0, tty=None if tty else False)
        try:
            for _ in range(left):
                t0 = time.perf_counter()
                self.step()
                if self.step_count % REBALANCE_EVERY == 0:
                    self.maybe_rebalance()
                self.wall += time.perf_counter() - t0
                want, signum = self._requests
                self.outputs.after_step(self, want or bool(signum))
                if signum:
                    raise Stopped(f"stopped by {signal.Signals(signum).name} at "
                                  f"t={self.t:.6g} s (step {self.step_count})")
                progress.update(self.step_count, self.t)
        except BaseException:  # keep what was sampled (finish() writes it on success)
            progress.close()
            with contextlib.suppress(OutputError):
                self.outputs.diag.flush()
            raise
        progress.close()
        if self.split_steps:
            log.info("the force criterion split %d of %d steps (into at most %d substeps)",
                     self.split_steps, self.step_count, self.max_split)
        if finish:
            self.outputs.finish(self)

    def gather(self):
        """Collective: all particles on every rank, sorted by id (tests, small runs)."""
        return gather_by_id(self.comm, self.ids, pos=self.wrapped_pos(), vel=self.vel,
                            rho=self.rho, mass=self.mass)


def _point(v, fmt):
    """A position or velocity of any dimension as "(x, y[, z])"."""
    return "(" + ", ".join(format(float(c), fmt) for c in v) + ")"

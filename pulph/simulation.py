"""The time-step loop: migrate -> halo plan -> ghosts -> neighbours -> RK4 stages.

Each RK4 stage refreshes the halo (positions, velocities, densities), rebuilds the
ghosts locally, runs the scheme's per-particle loop (density gradient, shifting),
refreshes the fields that the force loop reads from neighbours, and runs the force
loop. The halo membership and neighbour lists are built once per step with a skin
of SKIN * 2h, which covers the motion within a step (checked every step).
"""

from __future__ import annotations

import json
import logging
import math
import signal
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
from mpi4py import MPI

from pulph.case import Case
from pulph.config import ConfigError
from pulph.integrator import RK4
from pulph.io import restart
from pulph.io.diagnostics import Diagnostics
from pulph.io.snapshot import read_snapshot, write_snapshot
from pulph.io.xdmf import write_xdmf
from pulph.neighbourhood import Neighbourhood
from pulph.parallel.comm import first_error
from pulph.parallel.exchange import Slabs
from pulph.parallel.slabs import balanced_bounds, imbalance
from pulph.physics.energy import local_energies
from pulph.physics.eos import density, pressure
from pulph.physics.probes import local_surface_sums, surface_height
from pulph.physics.walls import reflect_escaped
from pulph.schemes import Scene
from pulph.warmup import warm_up

log = logging.getLogger(__name__)

SKIN = 0.05  # least neighbour skin, as a fraction of the support radius 2h
# the skin of a step covers SKIN_MOTION times the farthest a particle can move in it
# (umax dt; the check after the step allows half the skin to each particle of a pair)
SKIN_MOTION = 4.0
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
        sch = case.scheme
        self.h = case.h
        # halo radius: the skin the case's Mach number may need; the neighbour radius of
        # each step (nbr_radius) lies between 2h (1 + SKIN) and it
        self.skin_max = max(SKIN, 0.5 * SKIN_MOTION * case.mach * sch.cfl)
        self.radius = 2.0 * self.h * (1.0 + self.skin_max)
        self.nbr_radius = 2.0 * self.h * (1.0 + SKIN)
        self.gravity = np.asarray(case.gravity, dtype=np.float64)
        self.has_free_surface = sch.free_surface and case.boundaries["top"] == "open"
        self.scheme = sch.build(Scene(case.dx, self.h, case.c0, case.rho0, case.nu,
                                      tuple(case.gravity), self.has_free_surface))
        warm_up(comm, [self.scheme])  # compile its loops, rank 0 first
        self.dt = self.scheme.time_step()
        self.evolve_mass = self.scheme.evolves_mass
        self.integrator = RK4()
        self.t = 0.0
        self.step_count = 0
        self.wall = 0.0
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self._decompose()
        self._init_particles()
        self.walls = self._walls()
        self.nb = Neighbourhood(self.slabs, self.walls, self.gravity, case.rho0, case.c0,
                                self.h, self.scheme.fields())
        n_total = comm.allreduce(len(self.ids))
        self.n_total = n_total
        self.probes = np.asarray(case.probes if self.has_free_surface else (), np.float64)
        if len(self.probes):  # the probes read the classes: classify the initial state
            self._begin_step()
            self.nb.refresh_state(self.pos, self.vel, self.rho)
            self._classify()
        e, y0 = self._reductions()
        self.e0 = e  # (Ek, Ep, Ec) at t = 0
        self.y0 = y0  # surface height at the probes at t = 0 [m]
        cfg = {"case": case.name, "source": case.source,
               "params": asdict(case.params) if case.params else {},
               "scheme": sch.asdict(), "c0": case.c0, "rho0": case.rho0, "nu": case.nu,
               "gravity": list(case.gravity), "h": self.h, "dt": self.dt,
               "ranks": self.size, "n_particles": n_total}
        self.config_json = json.dumps(cfg, default=str)
        diag_path = self.out_dir / "diagnostics.h5" if self.out_dir else None
        self.diag = Diagnostics(diag_path, self.config_json, self.rank == 0,
                                probes=self.probes)
        self.snapshots: list[tuple] = []
        self.diag_every = max(1, int(round(case.diag_interval / self.dt)))
        self.snap_every = (max(1, int(round(case.snapshot_interval / self.dt)))
                           if case.snapshot_interval > 0 else 0)
        self.n_steps = int(math.ceil(case.t_end / self.dt - 1e-9))
        # checkpoints: every checkpoint_every s of wall time (0 = off), and when a stop is
        # requested; stop_signal is set (to a signal number) by a signal handler
        self.checkpoint_every = 0.0
        self.stop_signal = 0
        self.reflections = 0  # particles put back through a mirror wall (this rank)
        self._requests = (False, 0)
        self._last_checkpoint = time.monotonic()

    # ----------------------------------------------------------------- set-up
    def _decompose(self):
        """Balanced slab bounds from per-column particle counts (no rank builds it all)."""
        case, comm = self.case, self.comm
        nx, ny = case.lattice_shape()
        ax, _ = case.lattice_spacing()
        chunk = np.array_split(np.arange(nx), self.size)[self.rank]
        ids, _, _ = case.columns(chunk)
        local = np.bincount(ids // ny - (chunk[0] if len(chunk) else 0),
                            minlength=len(chunk))[: len(chunk)]
        counts = np.concatenate(comm.allgather(local)).astype(np.int64)
        edges = case.lo[0] + np.arange(nx + 1) * ax
        self.bounds = balanced_bounds(edges, counts, self.size, case.lo[0], case.hi[0],
                                      self.radius)
        self.slabs = Slabs(comm, case.lo[0], case.hi[0],
                           case.boundaries["left"] == "periodic", self.bounds, self.radius)

    def _init_particles(self):
        case = self.case
        nx, _ = case.lattice_shape()
        ax, ay = case.lattice_spacing()
        xc = case.lo[0] + (np.arange(nx) + 0.5) * ax
        blo, bhi = self.slabs.my_bounds
        last = self.rank == self.size - 1
        mine = np.flatnonzero((xc >= blo) & ((xc < bhi) | last))
        ids, x, y = case.columns(mine)
        self.ids = ids
        self.pos = np.column_stack([x, y]).astype(np.float64)
        u, v = case.velocity(x, y)
        self.vel = np.column_stack([np.broadcast_to(u, x.shape),
                                    np.broadcast_to(v, x.shape)]).astype(np.float64)
        p = np.broadcast_to(np.asarray(case.pressure(x, y), dtype=np.float64), x.shape)
        self.rho = density(p, case.c0, case.rho0)
        self.mass = self.rho * ax * ay  # V_i(0) = cell area
        self.cls_own = np.zeros(len(ids), np.int8)

    def _walls(self):
        """(axis, wall coordinate, no_slip) for every mirror wall of the box."""
        b, lo, hi = self.case.boundaries, self.case.lo, self.case.hi
        out = []
        for side, axis, w in (("left", 0, lo[0]), ("right", 0, hi[0]),
                              ("bottom", 1, lo[1]), ("top", 1, hi[1])):
            if b[side] in ("slip", "noslip"):
                out.append((axis, w, b[side] == "noslip"))
        return out

    # ------------------------------------------------------- per-step structures
    def _begin_step(self):
        """Migrate, plan the halo, lay out ghosts and build neighbour lists. Collective."""
        floats = np.column_stack([self.pos, self.vel, self.rho, self.mass, self.cls_own])
        self.slabs.wrap(floats)
        ids, floats = self.slabs.migrate(self.ids, floats)
        self.ids = ids
        self.pos = np.ascontiguousarray(floats[:, 0:2])
        self.vel = np.ascontiguousarray(floats[:, 2:4])
        self.rho = np.ascontiguousarray(floats[:, 4])
        self.mass = np.ascontiguousarray(floats[:, 5])
        self.cls_own = floats[:, 6].astype(np.int8)
        self.nb.build(ids, self.pos, self.mass, self.nbr_radius)

    # ------------------------------------------------------------ stage pieces
    def _classify(self):
        """The scheme's once-per-step loops (free-surface classes, moments) on the first
        stage's state; keeps the owned classes for outputs and the next step."""
        self.scheme.first_stage(self.nb)
        self.cls_own = self.nb.loc.cls[:self.nb.loc.n_own].copy()

    def _rates(self, stage, y):
        """Right-hand sides of the integrated fields y = (pos, vel, rho[, mass]) of the
        owned rows at one stage (None for the masses unless they evolve)."""
        pos, vel, rho = y[0], y[1], y[2]
        self.nb.refresh_state(pos, vel, rho, y[3] if self.evolve_mass else None)
        if stage == 0:
            self._classify()
        return self.scheme.rates(self.nb, vel)

    # ------------------------------------------------------------------ stepping
    def _umax(self):
        """Collective: the global maximum speed [m/s] and a finite-state flag.

        The same Allreduce carries the checkpoint and stop requests of every rank (a rank's
        wall clock or a signal it caught), so all ranks act on them at the same step at no
        extra communication; they are kept in ``_requests`` as (checkpoint, signal number).
        """
        sp = np.sqrt(np.einsum("ij,ij->i", self.vel, self.vel)) if len(self.vel) else [0.0]
        due = (self.checkpoint_every > 0
               and time.monotonic() - self._last_checkpoint > self.checkpoint_every)
        local = np.array([np.max(sp), 0.0 if np.all(np.isfinite(self.rho)) else 1.0,
                          float(due), float(self.stop_signal)])
        out = np.empty(4)
        self.comm.Allreduce(local, out, op=MPI.MAX)
        self._requests = (bool(out[2]), int(out[3]))
        return float(out[0]), bool(out[1])

    def step(self):
        """Advance one RK4 step of size dt. Collective."""
        umax, _ = self._umax()
        dt = self.dt
        # a skin that covers this step's motion (the same on every rank: umax is global)
        skin = min(max(SKIN, SKIN_MOTION * umax * dt / (2.0 * self.h)), self.skin_max)
        self.nbr_radius = 2.0 * self.h * (1.0 + skin)
        self._begin_step()
        self.scheme.begin_step(umax)
        y0 = (self.pos.copy(), self.vel.copy(), self.rho.copy(), self.mass.copy())
        self.pos, self.vel, self.rho, self.mass = self.integrator.step(y0, self._rates, dt)
        self.t += dt
        self.step_count += 1
        for axis, w, _ in self.walls:  # before the check: a bounce is not an instability
            self.reflections += reflect_escaped(axis, w, w == self.case.lo[axis], self.pos,
                                                self.vel)
        self._check(y0[0])

    def _check(self, p0):
        """Stop collectively with where and when if the state left the valid range."""
        msg = None
        n = len(self.rho)
        if n:
            disp = np.sqrt(np.sum((self.pos - p0) ** 2, axis=1))
            limit = 0.5 * (self.nbr_radius - 2.0 * self.h)  # half the skin of this step
            bad = ~np.isfinite(self.rho) | ~np.isfinite(disp) | (disp > limit)
            bad |= np.abs(self.rho / self.case.rho0 - 1.0) > 0.5
            bad |= ~(self.mass > 0.0)  # the ULPH mass flux could in principle empty a particle
            if np.any(bad):
                i = int(np.flatnonzero(bad)[0])
                msg = (f"unstable at t={self.t:.6g} s (step {self.step_count}): particle "
                       f"id {self.ids[i]} at ({self.pos[i, 0]:.4g}, {self.pos[i, 1]:.4g}) m has "
                       f"rho={self.rho[i]:.6g} kg/m^3, mass {self.mass[i]:.4g} kg/m and moved "
                       f"{disp[i]:.3g} m in one step (at most {limit:.3g} m, half the "
                       f"neighbour skin; the case's mach={self.case.mach:g} bounds it)")
        verdict = first_error(self.comm, msg)
        if verdict is not None:
            raise Unstable(verdict)

    def _reductions(self):
        """Collective, one Allreduce: global (Ek, Ep, Ec) [J/m] float64[3] and the surface
        height Y [m] float64[probes] at the elevation probes."""
        parts = [local_energies(self.mass, self.vel, self.pos, self.rho, self.gravity,
                                self.case.rho0, self.case.c0)]
        if len(self.probes):
            period = self.slabs.length if self.slabs.periodic else 0.0
            parts.append(local_surface_sums(self.pos, self.cls_own, self.probes, 2.0 * self.h,
                                            period))
        loc = np.concatenate(parts)
        out = np.empty_like(loc)
        self.comm.Allreduce(loc, out, op=MPI.SUM)
        return out[:3], surface_height(out[3:])

    def sample(self):
        """Record one diagnostics row. Collective."""
        (ek, ep, ec), y = self._reductions()
        em = ek + (ep - self.e0[1]) + (ec - self.e0[2])
        self.diag.append(time=self.t, kinetic_energy=ek, potential_energy=ep,
                         compressible_energy=ec, mechanical_energy=em,
                         n_particles=self.n_total, wall_time=self.wall,
                         elevation=y - self.y0)

    def snapshot(self):
        """Write a collective snapshot and refresh the XDMF sidecar. Collective."""
        if self.out_dir is None:
            return
        name = f"snapshot_{len(self.snapshots):05d}.h5"
        write_snapshot(self.out_dir / name, self.comm, self._state_fields(),
                       self._state_attrs())
        self.snapshots.append((name, self.t, self.step_count, self.n_total))
        if self.rank == 0:
            write_xdmf(self.out_dir / "snapshots.xdmf", self.snapshots)

    def _state_fields(self) -> dict:
        """The owned particles' fields of a snapshot or checkpoint (io/snapshot.py)."""
        return {"id": self.ids, "position": self.pos, "velocity": self.vel,
                "density": self.rho, "mass": self.mass,
                "pressure": pressure(self.rho, self.case.c0, self.case.rho0),
                "class": self.cls_own}

    def _state_attrs(self) -> dict:
        """Root attributes of a snapshot or checkpoint: all a resumed run needs (see
        io/restart.py)."""
        return {"time": self.t, "step": self.step_count, "config": self.config_json,
                "wall": self.wall, "e0": np.asarray(self.e0, np.float64),
                "y0": np.asarray(self.y0, np.float64),
                "bounds": np.asarray(self.bounds, np.float64)}

    def checkpoint(self):
        """Write ``checkpoint.h5`` (atomically replacing the last one). Collective."""
        if self.out_dir is None:
            return
        write_snapshot(self.out_dir / restart.CHECKPOINT, self.comm, self._state_fields(),
                       self._state_attrs())
        self._last_checkpoint = time.monotonic()
        log.info("checkpoint at step %d, t=%.6g s", self.step_count, self.t)

    def restore(self, path: Path):
        """Continue from the state in ``path`` (a snapshot or checkpoint of this case).
        Collective.

        Raises ConfigError on every rank if the file was written for another case,
        parameter set or scheme (the rank count may differ). The diagnostics rows and
        the snapshot list of the run folder are kept up to the state's time; the ones
        after it (written before a crash, say) are dropped and will be written again.
        """
        data = read_snapshot(path, self.comm)  # an even share of rows on each rank
        a = data["attrs"]
        stored = json.loads(a["config"])
        diff = [k for k in restart.config_differences(stored, json.loads(self.config_json))
                if k not in {f"params.{p}" for p in self.case.run_control}]
        if diff:
            raise ConfigError(f"{path} was written by another configuration (differs in "
                              + ", ".join(diff) + ")")
        self.ids = np.ascontiguousarray(data["id"], dtype=np.int64)
        self.pos = np.ascontiguousarray(data["position"], dtype=np.float64)
        self.vel = np.ascontiguousarray(data["velocity"], dtype=np.float64)
        self.rho = np.ascontiguousarray(data["density"], dtype=np.float64)
        self.mass = np.ascontiguousarray(data["mass"], dtype=np.float64)
        self.cls_own = np.ascontiguousarray(data["class"], dtype=np.int8)
        self.t, self.step_count = float(a["time"]), int(a["step"])
        self.wall = float(a["wall"])
        self.e0 = np.asarray(a["e0"], np.float64)
        self.y0 = np.asarray(a["y0"], np.float64)
        if len(a["bounds"]) == self.size + 1:  # the writer's decomposition, where it fits
            self.bounds = np.asarray(a["bounds"], np.float64)
            self.slabs.bounds = self.bounds
        if self.out_dir is not None:
            rows, snaps = None, None
            if self.rank == 0:
                rows = restart.history(self.out_dir / "diagnostics.h5",
                                       self.t + 0.5 * self.dt, self.diag.rows)
                snaps = [s for s in restart.snapshots(self.out_dir)
                         if s[2] <= self.step_count]
            rows, snaps = self.comm.bcast((rows, snaps), root=0)
            self.diag.rows = rows
            self.snapshots = snaps
        log.info("resumed from %s at step %d, t=%.6g s", path, self.step_count, self.t)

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
        hist = np.histogram(x, bins=edges)[0].astype(np.int64)
        total = np.empty_like(hist)
        self.comm.Allreduce(hist, total, op=MPI.SUM)
        self.bounds = balanced_bounds(edges, total, self.size, case.lo[0], case.hi[0],
                                      self.radius)
        self.slabs.bounds = self.bounds
        log.info("rebalanced slabs at step %d: imbalance was %.2f", self.step_count,
                 imbalance(counts))
        return True

    def run(self, n_steps: int | None = None, progress_every: float = 10.0):
        """Step to t_end (or ``n_steps`` steps), sampling and writing outputs. Collective."""
        total = max(self.n_steps - self.step_count, 0) if n_steps is None else n_steps
        if self.step_count == 0:
            self.sample()
            if self.snap_every or self.out_dir is not None:
                self.snapshot()
        last_report = self._last_checkpoint = time.monotonic()
        try:
            for _ in range(total):
                t0 = time.perf_counter()
                self.step()
                if self.step_count % REBALANCE_EVERY == 0:
                    self.maybe_rebalance()
                self.wall += time.perf_counter() - t0
                if self.step_count % self.diag_every == 0:
                    self.sample()
                if self.snap_every and self.step_count % self.snap_every == 0:
                    self.snapshot()
                want, signum = self._requests
                if want or signum:
                    self.checkpoint()
                if signum:
                    raise Stopped(f"stopped by {signal.Signals(signum).name} at "
                                  f"t={self.t:.6g} s (step {self.step_count})")
                if time.monotonic() - last_report > progress_every:
                    last_report = time.monotonic()
                    log.info("step %d/%d  t=%.4g s  %.3g s/step", self.step_count, total,
                             self.t, self.wall / self.step_count)
        finally:
            self.diag.flush()
        t_rec = self.diag.rows["time"]
        if not t_rec or t_rec[-1] < self.t - 0.5 * self.dt:  # the end state, once
            self.sample()
        if self.out_dir is not None and (not self.snapshots
                                         or self.snapshots[-1][2] != self.step_count):
            self.snapshot()
        self.diag.flush()
        bounced = self.comm.allreduce(self.reflections)
        if bounced and self.rank == 0:
            log.warning("%d particle crossing(s) of a mirror wall were put back by "
                        "reflection (physics/walls.py: reflect_escaped)", bounced)

    def gather(self):
        """Collective: all particles on every rank, sorted by id (for tests)."""
        parts = self.comm.allgather((self.ids, self.pos, self.vel, self.rho, self.mass))
        ids = np.concatenate([p[0] for p in parts])
        order = np.argsort(ids)
        return {"id": ids[order],
                "pos": np.concatenate([p[1] for p in parts])[order],
                "vel": np.concatenate([p[2] for p in parts])[order],
                "rho": np.concatenate([p[3] for p in parts])[order],
                "mass": np.concatenate([p[4] for p in parts])[order]}

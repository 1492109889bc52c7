"""Driving a run from the command line: dry-run plan, full run, end-of-run summary."""

from __future__ import annotations

import contextlib
import logging
import math
import signal
import sys
from pathlib import Path

import numpy as np

from pulph.case import Case
from pulph.config import ConfigError
from pulph.parallel.comm import configure_threads
from pulph.parallel.slabs import TooManyRanks

log = logging.getLogger("pulph")


def _make(case: Case, comm, out: Path | None):
    from pulph.simulation import Simulation

    try:
        return Simulation(case, comm, out)
    except TooManyRanks as e:
        raise ConfigError(str(e)) from None


# SIGTERM: what mpirun and a scheduler's kill send; SIGUSR1: the early warning a SLURM job
# asks for with --signal=USR1@SECONDS; SIGINT: Ctrl-C on a laptop
STOP_SIGNALS = (signal.SIGTERM, signal.SIGUSR1, signal.SIGINT)


class _StopMark:
    """Where a stop signal is marked, from the start of a run (whose start-up compiles the
    loops, minutes on a cold cache) to its end. Before the Simulation exists the mark
    waits here; :meth:`attach` hands it over, and the time loop then checkpoints and stops
    on every rank at the same step (Simulation._umax carries the mark in a collective).
    Nothing is raised from the handler, so no rank leaves a collective the others are in;
    only a second signal stops at once, without the checkpoint."""

    def __init__(self):
        self.signum = 0
        self.sim = None

    def __call__(self, signum, _frame):
        if self.signum:  # a second signal: stop now, without the checkpoint
            raise KeyboardInterrupt(f"second stop signal {signal.Signals(signum).name}")
        self.signum = signum
        if self.sim is not None:
            self.sim.stop_signal = signum

    def attach(self, sim) -> None:
        """From now on the mark is ``sim``'s (a signal of the start-up: after step 1)."""
        self.sim = sim
        sim.stop_signal = self.signum


@contextlib.contextmanager
def _stop_on_signals(mark: _StopMark):
    """The stop signals go to ``mark`` while the block runs; the earlier handlers after."""
    previous = {}
    for s in STOP_SIGNALS:
        with contextlib.suppress(ValueError, OSError):  # not the main thread
            previous[s] = signal.signal(s, mark)
    log.debug("stop signals (%s) are marked from here",
              ", ".join(signal.Signals(s).name for s in previous))
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def default_out(case: Case, comm) -> Path:
    """runs/CASE-TIMESTAMP, rank 0's clock, the same on every rank. Collective."""
    import datetime

    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    return Path(comm.bcast(str(Path("runs") / f"{case.name}-{stamp}"), root=0))


def resume_case(comm, run_dir: Path, sets=()):
    """The case of a run folder and the state file to resume it from. Collective.

    ``sets`` (KEY=VALUE strings) may change the parameters the case declares in its
    RUN_CONTROL (the end time, sampling, snapshots), nothing that changes the flow. Rank 0
    looks; every rank gets the same answer or the same ConfigError.
    """
    from pulph.case import build_case
    from pulph.config import split_pairs
    from pulph.io.restart import NoState, latest_state, read_state_attrs

    found = None
    if comm.Get_rank() == 0:
        try:
            path = latest_state(run_dir)
            found = (str(path), read_state_attrs(path)["config"])
        except (NoState, OSError) as e:
            found = str(e)
    found = comm.bcast(found, root=0)
    if isinstance(found, str):
        raise ConfigError(found)
    path, cfg = found
    # the case file named by the run, else the case of that name in cases/
    source = cfg.get("source") or cfg["case"]
    changes = dict(split_pairs(sets))
    case = build_case(source, {**(cfg.get("params") or {}), **changes}, cfg["scheme"])
    bad = [k for k in changes if k not in case.run_control]
    if bad:
        raise ConfigError(f"--resume cannot change {', '.join(bad)} (it would change the "
                          "flow); valid: " + (", ".join(case.run_control)
                                               or "none for this case"))
    return case, Path(path)


def plan_lines(sim) -> list[str]:
    """Human-readable plan: decomposition, h, dt, then the scheme's loops and exchanges
    (from the same plans that drive the run, pulph/schemes/base.py)."""
    case, sch = sim.case, sim.case.scheme
    counts = sim.slabs.counts(len(sim.ids))
    lines = [
        f"case {case.name}: {sim.n_total} particles, dx={case.dx:g} m, h={sim.h:g} m "
        f"(h/dx={sch.h_dx:g}), dt={sim.dt:.4g} s, {sim.n_steps} steps to t={case.t_end:g} s",
        f"c0={case.c0:.4g} m/s, nu={case.nu:.4g} m^2/s, free-surface detection="
        f"{'on' if sim.has_free_surface else 'off'}, walls: "
        + (", ".join(f"{'xy'[a]}={w:g} ({'no-slip' if ns else 'slip'})"
                     for a, w, ns in sim.walls) or "none")
        + (f"; {len(case.solids)} solid(s) inside the box with {len(sim.nb.mirrors)} "
           f"mirror wall(s)" if case.solids else ""),
        f"ranks {sim.size}, halo radius {sim.radius:.4g} m",
    ]
    for r in range(sim.size):
        lines.append(f"  rank {r}: x in [{sim.bounds[r]:.4f}, {sim.bounds[r + 1]:.4f}) m, "
                     f"{counts[r]} particles")
    lines.append("per step: migrate (alltoall counts + payload), halo plan (counts), "
                 "halo ids/positions/masses, ghosts, neighbour lists")
    probes = (", free-surface elevation at x = " + ", ".join(f"{x:g}" for x in sim.probes)
              + " m" if len(sim.probes) else "")
    lines.append(f"per sample: energies{probes} (one Allreduce)")
    lines += sim.scheme.describe()
    return lines


def dry_run(case: Case, comm) -> int:
    sim = _make(case, comm, None)
    lines = plan_lines(sim)
    if comm.Get_rank() == 0:
        sys.stdout.write("\n".join(lines) + "\n")
        for caution in sim.scheme.cautions():
            log.warning("%s", caution)
    return 0


def summary_lines(sim) -> list[str]:
    """Em/E0 at each whole period (or end) beside the case's reference."""
    d = sim.diag
    t = d.array("time")
    em = d.array("mechanical_energy")
    ek = d.array("kinetic_energy")
    # E0 = Em(0) = Ek(0), stored with the run (also when the rows start later, a resume)
    e0 = float(sim.e0[0]) if sim.e0[0] != 0 else 1.0
    case = sim.case
    lines = [f"finished {sim.step_count} steps to t={sim.t:.5g} s in {sim.wall:.1f} s "
             f"({sim.wall / max(sim.step_count, 1) * 1e3:.1f} ms/step, "
             f"{sim.n_total * sim.step_count / max(sim.wall, 1e-9):.3g} particle-steps/s)"]
    if case.period:
        lines.append("   t/T     Ek/E0     Em/E0   reference")
        n_per = int(math.floor(sim.t / case.period + 1e-6))
        for k in range(0, n_per + 1):
            i = int(np.argmin(np.abs(t - k * case.period)))
            ref = case.reference(t[i]) if case.reference else float("nan")
            lines.append(f"  {t[i] / case.period:5.2f}  {ek[i] / e0:8.4f}  {em[i] / e0:8.4f}"
                         f"  {ref:8.4f}")
    else:
        lines.append(f"  Ek at end = {ek[-1]:.4g} J/m, Em-Em(0) = {em[-1] - sim.e0[0]:.4g} J/m")
    return lines


def run(case: Case, comm, out: Path, steps: int | None, resume_from: Path | None = None,
        checkpoint_minutes: float = 0.0, overwrite: bool = False,
        progress_every: float = 10.0) -> int:
    """A whole run into ``out``; exit status 0 (done), 3 (unstable), 4 (stopped by a
    signal, with a checkpoint to resume from) or 5 (an output could not be written).
    Collective.

    Nothing is written before the case is built and the decomposition checked; then the
    folder is claimed (pulph/io/folder.py: a lock, and an earlier run's state is kept
    unless ``overwrite``). Rank 0 reports progress every ``progress_every`` s of wall time
    (a line redrawn in place on a terminal, pulph/progress.py)."""
    from pulph.io.folder import claim, release

    threads = configure_threads(comm)
    mark = _StopMark()
    with _stop_on_signals(mark):  # also while the loops compile
        sim = _make(case, comm, out)
        mark.attach(sim)
        claim(out, comm, resume=resume_from is not None, overwrite=overwrite)
        try:
            return _run_claimed(sim, out, steps, resume_from, checkpoint_minutes, threads,
                                progress_every)
        finally:
            release(out, comm)


def _run_claimed(sim, out, steps, resume_from, checkpoint_minutes, threads,
                 progress_every) -> int:
    """The run in a claimed folder: restore, plan, steps, summary. Collective."""
    from pulph.io import OutputError
    from pulph.simulation import Stopped, Unstable

    comm = sim.comm
    if resume_from is not None:
        sim.restore(resume_from)
    sim.outputs.checkpoints.wall = 60.0 * checkpoint_minutes
    for line in plan_lines(sim):
        log.info(line)
    if comm.Get_rank() == 0:
        for caution in sim.scheme.cautions():
            log.warning("%s", caution)
    log.info("output in %s, %d Numba thread(s) per rank", out, threads)
    try:
        sim.run(steps, progress_every=progress_every, tty=True)
    except Unstable as e:
        if comm.Get_rank() == 0:
            sys.stderr.write(f"pulph: stopped: {e}; diagnostics kept in {out}\n")
        return 3
    except Stopped as e:
        if comm.Get_rank() == 0:
            sys.stderr.write(f"pulph: {e}; checkpoint written, continue with: "
                             f"python -m pulph --resume {out}\n")
        return 4
    except OutputError as e:
        if comm.Get_rank() == 0:
            sys.stderr.write(f"pulph: stopped at t={sim.t:.6g} s (step {sim.step_count}): "
                             f"{e}; the files written before are valid (continue with "
                             f"python -m pulph --resume {out} once it can be written)\n")
        return 5
    if comm.Get_rank() == 0:
        sys.stdout.write("\n".join(summary_lines(sim)) + "\n")
    return 0

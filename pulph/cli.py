"""Command line: ``python -m pulph CASE [--set KEY=VALUE]... [--out DIR] [--steps N]
[--scheme KEY=VALUE]... [--checkpoint MIN] [--dry-run]``, ``python -m pulph --resume DIR
[--set KEY=VALUE]... [--steps N] [--checkpoint MIN]``, ``python -m pulph --list`` and
``python -m pulph plot DIR [--out PNG]`` and ``python -m pulph view DIR ...`` (pictures and
movies, pulph/view.py).

Every rank parses and checks the input identically, so bad input fails on every rank
with the same one-line message (printed by rank 0) and exit status 2, before any work.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from pulph.config import CaseFileError, ConfigError, describe

log = logging.getLogger("pulph")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump on every rank
        raise ConfigError(message)


class _MainParser(_Parser):
    """The main parser, whose --help ends with the cases, schemes and subcommands (read
    from cases/ and the scheme registry only when help is asked for); with a case named
    (``python -m pulph CASE --help``), with that case's parameters instead of the list."""

    help_case: str | None = None

    def format_help(self) -> str:
        return super().format_help() + "\n" + catalogue(self.help_case) + "\n"


def params_lines(case: str) -> list[str]:
    """One line per parameter of ``case``: name, default, unit, range, meaning."""
    from pulph.case import load_case_module

    mod = load_case_module(case)
    return [f"{name:14s} {default!s:>10s} {unit:8s} {rng:18s} {hlp}"
            for name, default, unit, rng, hlp in describe(mod.Params)]


def catalogue(case: str | None = None) -> str:
    """The cases (or one case's parameters), the schemes and the subcommands, for --help."""
    from pulph.case import available_cases
    from pulph.schemes import REGISTRY

    lines = []
    if case is not None:
        try:
            lines = [f"parameters of {case} (--set KEY=VALUE):"]
            lines += ["  " + line for line in params_lines(case)]
        except ConfigError as e:
            lines = [f"({e})"]
        lines.append("")
    lines += ["cases (python -m pulph CASE --params: their parameters, units and ranges):"]
    lines += [f"  {name:18s} {desc}" for name, desc in available_cases().items()]
    lines += ["", "schemes (--set scheme=NAME; --schemes: their options for --scheme):",
              "  " + ", ".join(REGISTRY), "",
              "subcommands (serial):",
              "  plot DIR [--out PNG]        energy and elevation histories against the "
              "reference",
              "  view DIR [--field F] [--time T] [--movie OUT.gif]",
              "                              pictures and movies of the particles "
              "(view --help)"]
    return "\n".join(lines)


def parser() -> argparse.ArgumentParser:
    p = _MainParser(prog="python -m pulph", description="ULPH-ESDT / delta-plus-SPH "
                    "free-surface solver. Bad input: one line, exit status 2; unstable: 3; "
                    "stopped by a signal with a checkpoint: 4; an output not writable: 5.")
    p.add_argument("case", nargs="?", help="case name in cases/ or path to a case file")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--params", action="store_true", help="list the case's parameters and exit")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="override a declared case parameter (repeatable)")
    p.add_argument("--scheme", dest="scheme_sets", action="append", default=[],
                   metavar="KEY=VALUE", help="override a scheme option after the case set it "
                   "(repeatable; --schemes lists them)")
    p.add_argument("--schemes", action="store_true", help="list the scheme options and exit")
    p.add_argument("--out", type=Path, help="output folder (default runs/CASE-TIMESTAMP)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an earlier run's files in --out (without it such a folder "
                   "is refused)")
    p.add_argument("--steps", type=int, help="run this many steps instead of to t_end")
    p.add_argument("--dry-run", action="store_true", help="build, decompose, print the plan")
    p.add_argument("--resume", type=Path, metavar="DIR",
                   help="continue the run in DIR from its newest checkpoint or snapshot, "
                   "with the case, parameters and scheme it stored (--set may change "
                   "the case's run-control parameters, e.g. periods)")
    p.add_argument("--checkpoint", type=float, default=30.0, metavar="MIN",
                   help="write DIR/checkpoint.h5 every MIN minutes of wall time "
                   "(default 30; 0 = only when stopped by a signal)")
    p.add_argument("--progress", type=float, default=10.0, metavar="SEC",
                   help="seconds of wall time between progress lines (fraction done, "
                   "simulated time, ms/step, ETA; on a terminal one line redrawn in place)")
    p.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    return p


def plot_main(argv) -> int:
    """``python -m pulph plot DIR [--out PNG]`` (serial)."""
    p = _Parser(prog="python -m pulph plot", description="energy and free-surface elevation "
                "histories of a run against the reference, as a PNG")
    p.add_argument("run_dir", type=Path, help="a run's output folder (with diagnostics.h5)")
    p.add_argument("--out", type=Path, help="PNG path (default RUN_DIR/history.png)")
    try:
        args = p.parse_args(argv)
        from pulph.plot import plot_run

        out = plot_run(args.run_dir, args.out)
    except ConfigError as e:
        sys.stderr.write(f"pulph: error: {e}\n")
        return 2
    sys.stdout.write(f"wrote {out}\n")
    return 0


def view_main(argv) -> int:
    """``python -m pulph view DIR [--field F] [--time T]... [--step N]... [--out PNG]
    [--movie OUT.gif|OUT.mp4] [--every K] [--fps F]`` (serial)."""
    from pulph.view import FIELDS

    p = _Parser(prog="python -m pulph view", description="pictures and movies of a run's "
                "particles, coloured by a field (pulph/view.py)")
    p.add_argument("run_dir", type=Path, help="a run's output folder (with snapshot_*.h5)")
    p.add_argument("--field", default="pressure", choices=list(FIELDS),
                   help="what colours the particles (default pressure)")
    p.add_argument("--time", dest="times", type=float, action="append", default=[],
                   metavar="T", help="the snapshot nearest to T seconds (repeatable)")
    p.add_argument("--step", dest="steps", type=int, action="append", default=[],
                   metavar="N", help="the snapshot of step N (repeatable)")
    p.add_argument("--out", type=Path, help="PNG path of the one picture (default "
                   "RUN_DIR/view_FIELD_STEP.png)")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"),
                   help="the colour scale's limits in the field's unit (default: the 1st "
                   "to 99.5th percentile of each picture)")
    p.add_argument("--movie", type=Path, metavar="OUT",
                   help="a movie of the snapshots instead: OUT.gif (Pillow) or OUT.mp4 "
                   "(needs ffmpeg)")
    p.add_argument("--every", type=int, default=1, metavar="K",
                   help="movie: every K-th snapshot (default 1)")
    p.add_argument("--fps", type=float, default=8.0, help="movie: frames per second")
    try:
        args = p.parse_args(argv)
        from pulph import view

        if args.movie is not None:
            if args.times or args.steps or args.out or args.range:
                raise ConfigError("--movie takes every snapshot on one scale; drop --time, "
                                  "--step, --out and --range")
            written = [view.movie(args.run_dir, args.movie, field=args.field,
                                  every=args.every, fps=args.fps)]
        else:
            written = view.render(args.run_dir, field=args.field, times=args.times,
                                  steps=args.steps, out=args.out, clim=args.range)
    except ConfigError as e:
        sys.stderr.write(f"pulph: error: {e}\n")
        return 2
    for path in written:
        sys.stdout.write(f"wrote {path}\n")
    return 0


def main(argv=None) -> int:
    args_in = sys.argv[1:] if argv is None else list(argv)
    if args_in[:1] == ["plot"]:
        return plot_main(args_in[1:])
    if args_in[:1] == ["view"]:
        return view_main(args_in[1:])
    from mpi4py import MPI

    from pulph.log import setup
    from pulph.parallel.launch import h5py_error, launch_error

    comm = MPI.COMM_WORLD
    rank = comm.Get_rank()
    setup(rank, comm.Get_size(), verbose="-v" in args_in or "--verbose" in args_in)
    bad_launch = launch_error(comm.Get_size())
    if bad_launch is not None:  # each process is alone: the launcher's rank 0 says it
        if bad_launch[1]:
            sys.stderr.write(f"pulph: error: {bad_launch[0]}\n")
        return 2
    try:
        no_mpi_io = h5py_error(comm.Get_size())
        if no_mpi_io:
            raise ConfigError(no_mpi_io)
        p = parser()
        if "-h" in args_in or "--help" in args_in:  # the case's parameters in the help
            named = [a for a in args_in if not a.startswith("-") and "=" not in a]
            p.help_case = named[0] if named else None
        args = p.parse_args(argv)
        if args.list:
            from pulph.case import available_cases

            if rank == 0:
                for name, desc in available_cases().items():
                    sys.stdout.write(f"{name:20s} {desc}\n")
            return 0
        if args.schemes:
            from pulph.schemes import REGISTRY

            if rank == 0:
                for scheme, cls in REGISTRY.items():
                    sys.stdout.write(f"{scheme}:\n")
                    for name, default, unit, rng, hlp in describe(cls.Options):
                        sys.stdout.write(f"  {name:14s} {default!s:>14s} {unit:3s} {rng:28s} "
                                         f"{hlp}\n")
            return 0
        if args.steps is not None and args.steps < 0:
            raise ConfigError(f"--steps={args.steps} must be >= 0")
        if not args.progress > 0:  # also rejects nan
            raise ConfigError(f"--progress={args.progress} must be > 0 seconds")
        if not args.checkpoint >= 0:  # also rejects nan
            raise ConfigError(f"--checkpoint={args.checkpoint} must be >= 0 minutes")
        if args.resume is not None:
            given = [f for f, on in (("CASE", args.case), ("--scheme", args.scheme_sets),
                                     ("--out", args.out), ("--overwrite", args.overwrite),
                                     ("--dry-run", args.dry_run), ("--params", args.params))
                     if on]
            if given:
                raise ConfigError("--resume takes the case, scheme and folder from DIR; "
                                  "drop " + ", ".join(given))
            from pulph.driver import resume_case, run

            case, state = resume_case(comm, args.resume, args.sets)
            return run(case, comm, args.resume, args.steps, resume_from=state,
                       checkpoint_minutes=args.checkpoint, progress_every=args.progress)
        if not args.case:
            raise ConfigError("no case given; see python -m pulph --list")
        from pulph.case import build_case

        if args.params:
            lines = params_lines(args.case)
            if rank == 0:
                sys.stdout.write("\n".join(lines) + "\n")
            return 0
        case = build_case(args.case, args.sets, args.scheme_sets)
        from pulph.driver import default_out, dry_run, run

        if args.dry_run:
            return dry_run(case, comm)
        out = args.out if args.out is not None else default_out(case, comm)
        return run(case, comm, out, args.steps, checkpoint_minutes=args.checkpoint,
                   overwrite=args.overwrite, progress_every=args.progress)
    except CaseFileError as e:
        # maybe on this rank only, with the others inside a collective: report it from
        # here (rank 0 first, if it failed too) and end every rank
        if comm.Get_size() > 1 and rank != 0:
            time.sleep(1.0)
        sys.stderr.write(f"pulph: error: {e}\n")
        sys.stderr.flush()
        if comm.Get_size() > 1:
            comm.Abort(2)
        return 2
    except ConfigError as e:
        if rank == 0:
            sys.stderr.write(f"pulph: error: {e}\n")
        return 2

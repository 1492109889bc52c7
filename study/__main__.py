"""``python -m study paper [--part fig3|table1|errorcost]... [--budget MIN] [--force]
[--plan]``: run (or reuse) the runs of the paper's study and write its figures and tables
under ``study/results/paper/``. See :mod:`study.paper`.

``python -m study suite [--table]``: the stress suite at both levels (and the dam break at
a/100) and the stability maps of both scenes, each scheme at its defaults (many hours on
one core; rows are stored as each run ends), then their tables and figures; with
``--table`` only the tables and figures, from the stored rows. See :mod:`study.stress`
and :mod:`study.stability_map`.

The runs are taken in the order fig3, table1, errorcost (coarse cells first) while their
estimated time fits the budget (default 60 min of new runs; 0 = no limit); the plan says
which runs are left out. Summaries already in ``study/results/paper/runs/`` are reused
unless ``--force``. The figures and tables of the parts run are written from whatever
summaries exist, and ``claims.md`` (the numbers behind the paper's four claims) from all.
"""

from __future__ import annotations

import argparse
import logging
import sys

PARTS = ("fig3", "table1", "errorcost")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m study", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="the seed paper's Figure 3, Table 1 and error-cost grid")
    p.add_argument("--part", action="append", choices=PARTS,
                   help="run and write only these parts (repeatable; default all)")
    p.add_argument("--budget", type=float, default=60.0,
                   help="minutes of new runs to start (estimated); 0 = no limit")
    p.add_argument("--force", action="store_true", help="rerun even if a summary exists")
    p.add_argument("--plan", action="store_true", help="list the runs and estimates, run none")
    q = sub.add_parser("suite", help="the stress suite and the stability maps (README tables)")
    q.add_argument("--table", action="store_true",
                   help="run nothing: rewrite the tables and figures from the stored rows")
    args = ap.parse_args(argv)
    if args.command == "suite":
        from study import stability_map, stress

        if not args.table:  # each run's row is stored as it ends, then the tables drawn
            stress.main(["--level", "both"])
            stress.main(["--level", "3", "--only", "dam_break"])
        stress.main(["--table"])
        stability_map.main(["--table"] if args.table else ["--scene", "both"])
        return 0
    if args.budget < 0:
        ap.error(f"--budget={args.budget} must be >= 0")
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", datefmt="%H:%M:%S")
    from study import paper
    from study.runner import RESULTS, covered, load_summary, run_plan

    parts = args.part or list(PARTS)
    makers = {"fig3": (paper.fig3_specs, paper.write_fig3),
              "table1": (paper.table1_specs, paper.write_table1),
              "errorcost": (paper.errorcost_specs, paper.write_errorcost)}
    specs = [s for part in parts for s in makers[part][0]()]
    if args.plan:
        total = 0.0
        for s in specs:
            done = load_summary(s) is not None and not args.force
            if covered(s, specs):
                sys.stdout.write(f"longer run  {s.key}\n")
                continue
            est = s.estimate_seconds()
            total += 0 if done else est
            sys.stdout.write(f"{'done' if done else f'{est / 60:5.1f} min'}  {s.key}\n")
        sys.stdout.write(f"new runs: {total / 60:.0f} min estimated\n")
        return 0
    RESULTS.mkdir(parents=True, exist_ok=True)
    res = run_plan(specs, args.force, args.budget * 60.0)
    written = [p for part in parts for p in makers[part][1](res)]
    # the claims read every part: the stored summaries of the parts not run here too
    everything = [s for part in PARTS for s in makers[part][0]()]
    stored = {s.key: load_summary(s, everything) for s in everything}
    written += paper.write_claims({k: v for k, v in stored.items() if v} | res)
    for path in written:
        logging.getLogger("study").info("wrote %s", path)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The neighbour search alone: this checkout's cell lists against another checkout's.

    python study/neighbour_search.py [--before /path/to/other/checkout] [--repeats 21]

Takes the rows a rank's loops see after one step of the standing wave at dx = H/100
(L = 2 m, 20 088 particles, one rank: owned, periodic-image and bottom-ghost rows), for
ULPH-ESDT at h = 1.35dx and δ⁺-SPH at h = 2dx, and times
``pulph.neighbours.cells.neighbour_lists`` on them, one Numba thread, alternating this
checkout's and the ``--before`` checkout's calls so that machine load hits both alike.
Checks that both give the same lists (same pairs, same order). Medians in
study/results/neighbour_search.{json,md}.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
# no cache: the other checkout's module is loaded under another name, and a cache entry it
# wrote would be loaded later by that checkout's own pulph and fail there
os.environ["PULPH_JIT_CACHE"] = "0"
from study.store import code_commit, commit_of, merged  # noqa: E402

OUT = ROOT / "study" / "results" / "neighbour_search"
SCHEMES = {"ulph-esdt": 1.35, "delta-plus-sph": 2.0}


def rows_of(scheme: str, h_dx: float):
    """(n_own, pos, radius, key) of the lists of one step of the standing wave."""
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation

    case = build_case("standing_wave", ["dx=0.01", f"scheme={scheme}", f"h_dx={h_dx:g}",
                                        "snapshots=0"], [])
    sim = Simulation(case, MPI.COMM_SELF, None)
    sim.step()
    loc = sim.nb.loc
    return len(sim.ids), loc.pos.copy(), sim.nb.radius, loc.key.copy()


def other_search(checkout: Path):
    """``neighbour_lists`` of another checkout (its module alone, on this pulph.jit)."""
    spec = importlib.util.spec_from_file_location(
        "before_cells", checkout / "pulph" / "neighbours" / "cells.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.neighbour_lists


def main(argv=None):
    import numpy as np

    from pulph.jit import set_threads
    from pulph.neighbours.cells import neighbour_lists

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, default=None)
    ap.add_argument("--repeats", type=int, default=21)
    a = ap.parse_args(argv)
    set_threads(1)
    fns = {"this": neighbour_lists}
    if a.before is not None:
        fns["before"] = other_search(a.before)
    rows = []
    for scheme, h_dx in SCHEMES.items():
        n_own, pos, radius, key = rows_of(scheme, h_dx)
        lists = {k: f(n_own, pos, radius, key) for k, f in fns.items()}  # compiles
        same = all(np.array_equal(x, y) for v in lists.values()
                   for x, y in zip(v, lists["this"], strict=True))
        times = {k: [] for k in fns}
        for _ in range(a.repeats):
            for k, f in fns.items():
                t0 = time.perf_counter()
                f(n_own, pos, radius, key)
                times[k].append(time.perf_counter() - t0)
        n_pairs = int(lists["this"][0][-1])
        row = {"scheme": scheme, "h_dx": h_dx, "rows": len(pos), "n_own": n_own,
               "pairs": n_pairs, "same_lists": bool(same), "commit": code_commit(),
               "before": commit_of(a.before) if a.before else "",
               "ms": {k: 1e3 * statistics.median(v) for k, v in times.items()}}
        rows.append(row)
    every = merged(OUT, rows, lambda r: (r["scheme"], r["commit"], r["before"]))
    OUT.with_suffix(".json").write_text(__import__("json").dumps(every, indent=1))
    lines = ["# The neighbour search alone (`python study/neighbour_search.py`)", "",
             "Standing wave, dx = H/100, one rank, one Numba thread; median of the "
             "interleaved calls.", "",
             "| scheme | rows | listed pairs | ms, this | ns/pair | ms, before | ratio | "
             "same lists | commit | before |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in every:
        ms = r["ms"]
        b = ms.get("before")
        lines.append(
            f"| {r['scheme']} {r['h_dx']:g}dx | {r['rows']} | {r['pairs']} | "
            f"{ms['this']:.2f} | {1e6 * ms['this'] / r['pairs']:.1f} | "
            + (f"{b:.2f} | {b / ms['this']:.2f} | " if b else " |  | ")
            + f"{'yes' if r['same_lists'] else 'NO'} | {r['commit']} | "
            f"{r['before']} |")
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

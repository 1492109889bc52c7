"""Wall time per step of ULPH-ESDT at h = 1.35dx against delta-plus-SPH at h = 2dx (not a test).

    python study/scheme_cost.py [--steps 200] [--repeats 3] [--ranks 2] [--lattice square]

Issue 3's benchmark (the paper reports a ratio of 0.87 for 100 and 1000 steps). Each
configuration runs the standing wave at dx = H/100 for ``--steps`` steps, ``--repeats``
times, interleaved so that machine load hits all of them alike; the stepping wall time
(JIT compilation excluded) comes from diagnostics.h5 and the median is reported, with the
cost per simulated wave period (steps per period differ with h and the CFL number).
Results: study/results/scheme_cost_n<ranks>.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "study"))
from standing_wave import git_commit  # noqa: E402
from throughput import once  # noqa: E402

# (scheme, h/dx, CFL): the paper's pairing, each at its default integrator and CFL number
# (ULPH: Stormer-Verlet at 0.6 since 85d91e0; the stored results before it are RK4 at 1.0)
CONFIGS = [("ulph-esdt", 1.35, 0.6), ("delta-plus-sph", 2.0, 1.5), ("delta-plus-sph", 1.35, 1.5)]
C0, PERIOD, DX = 10.0 * math.sqrt(9.81), 0.800308, 0.01


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--lattice", default="hex", choices=("square", "hex"))
    args = ap.parse_args()
    walls = {c: [] for c in CONFIGS}
    npart = {}
    for _ in range(args.repeats):
        for c in CONFIGS:
            scheme, h_dx, cfl = c
            w, n = once(args.ranks, h_dx, args.steps, scheme, DX,
                        (f"cfl={cfl}", f"lattice={args.lattice}"))
            walls[c].append(w)
            npart[c] = n
            print(c, f"{w:.2f} s", flush=True)
    rows = []
    for c in CONFIGS:
        scheme, h_dx, cfl = c
        med = statistics.median(walls[c])
        steps_per_t = PERIOD / (cfl * h_dx * DX / C0)
        rows.append({"scheme": scheme, "h_dx": h_dx, "cfl": cfl, "n": npart[c],
                     "steps": args.steps, "wall_s": walls[c], "median_s": med,
                     "ms_per_step": 1e3 * med / args.steps,
                     "s_per_period": med / args.steps * steps_per_t})
    base = rows[1]
    out = ROOT / "study" / "results" / f"scheme_cost_n{args.ranks}"
    data = {"commit": git_commit(), "ranks": args.ranks, "lattice": args.lattice,
            "cpu_count": os.cpu_count(), "rows": rows}
    out.with_suffix(".json").write_text(json.dumps(data, indent=1))
    lines = [f"commit {data['commit']}, {args.ranks} ranks, dx = H/100, {args.lattice} lattice, "
             f"{args.steps} steps, median of {args.repeats}", "",
             "| scheme | h/dx | CFL | particles | ms/step | ratio to δ⁺ h=2dx | s per period "
             "| ratio |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scheme']} | {r['h_dx']} | {r['cfl']} | {r['n']} | "
                     f"{r['ms_per_step']:.1f} | {r['median_s'] / base['median_s']:.2f} | "
                     f"{r['s_per_period']:.1f} | {r['s_per_period'] / base['s_per_period']:.2f} |")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

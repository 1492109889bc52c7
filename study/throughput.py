"""Wall time per step and particle-steps per second on 1 and 2 ranks (not a test).

    python study/throughput.py [--steps 200] [--repeats 3] [--scheme delta-plus-sph]

For each (ranks, h/dx) it runs the standing wave at dx = H/100 for ``--steps`` steps,
``--repeats`` times, reads the stepping wall time from diagnostics.h5 (JIT compilation
excluded) and reports the median. Results go to study/results/throughput_<scheme>.{json,md}.
Run it on a quiet machine: the numbers are only comparable within one invocation.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "study"))
from standing_wave import git_commit  # noqa: E402


def once(ranks, h_dx, steps, scheme, dx, extra=()):
    """(stepping wall time [s], particles) of one run; extra: more KEY=VALUE settings."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), sys.executable, "-m", "pulph",
               "standing_wave", "--set", f"h_dx={h_dx}", "--set", f"scheme={scheme}",
               "--set", f"dx={dx}", "--set", "snapshots=0", "--set", "samples=1000",
               "--steps", str(steps), "--out", tmp]
        for kv in extra:
            cmd += ["--set", kv]
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        subprocess.run(cmd, cwd=ROOT, env=env, check=True, capture_output=True)
        with h5py.File(Path(tmp) / "diagnostics.h5") as f:
            return float(f["wall_time"][-1]), int(f["n_particles"][-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scheme", default="delta-plus-sph")
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--h", type=float, action="append", help="h/dx values (default 2, 1.35)")
    args = ap.parse_args()
    rows = []
    for h_dx in args.h or [2.0, 1.35]:
        for ranks in (1, 2):
            walls = []
            for _ in range(args.repeats):
                w, n = once(ranks, h_dx, args.steps, args.scheme, args.dx)
                walls.append(w)
            med = statistics.median(walls)
            rows.append({"scheme": args.scheme, "h_dx": h_dx, "ranks": ranks, "n": n,
                         "steps": args.steps, "wall_s": walls, "median_s": med,
                         "ms_per_step": 1e3 * med / args.steps,
                         "particle_steps_per_s": n * args.steps / med})
            print(json.dumps(rows[-1]), flush=True)
    out = ROOT / "study" / "results" / f"throughput_{args.scheme}"
    out.parent.mkdir(parents=True, exist_ok=True)
    data = {"commit": git_commit(), "cpu_count": os.cpu_count(), "rows": rows}
    out.with_suffix(".json").write_text(json.dumps(data, indent=1))
    lines = [f"commit {data['commit']}, {args.steps} steps, median of {args.repeats}", "",
             "| scheme | h/dx | ranks | particles | ms/step | particle-steps/s | speed-up |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        one = next(x for x in rows if x["h_dx"] == r["h_dx"] and x["ranks"] == 1)
        lines.append(f"| {r['scheme']} | {r['h_dx']} | {r['ranks']} | {r['n']} | "
                     f"{r['ms_per_step']:.1f} | {r['particle_steps_per_s']:.3g} | "
                     f"{one['median_s'] / r['median_s']:.2f} |")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

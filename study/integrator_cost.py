"""Wall time per simulated second: RK4 against Stormer-Verlet, interleaved in one run.

    python study/integrator_cost.py [--steps 100] [--repeats 3] [--ranks 2]

The standing wave at dx = H/100 (L = 2 m, 20 088 particles, inviscid) for each scheme at
its tuned h: RK4 at the scheme's default CFL, Stormer-Verlet (``integrator=verlet``) at
CFL 0.7, the largest that held in the dam break (docs/results.md, integrator screen).
Each run times ``--steps`` steps one by one with study/step_timer.py (between barriers,
after 10 untimed steps, compilation excluded); the repeats alternate the integrators so
that machine load hits both alike. A run's median ms/step over its time step dt gives the
wall seconds per simulated second; the table gives the median over the repeats and the
ratio of the two integrators. Results: study/results/integrator_cost.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.store import code_commit  # noqa: E402

OUT = ROOT / "study" / "results" / "integrator_cost"
G, DEPTH, DX = 9.81, 1.0, 0.01
# scheme -> (h/dx, RK4's default CFL)
SCHEMES = {"ulph-esdt": (1.35, 1.0), "delta-plus-sph": (2.0, 1.5)}
VERLET_CFL = 0.7


def once(scheme, h_dx, options, steps, ranks) -> float:
    """Median ms/step of one run."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", NUMBA_NUM_THREADS="1")
    cmd = ["mpirun", "-n", str(ranks), sys.executable, str(ROOT / "study" / "step_timer.py"),
           str(steps), "standing_wave", f"scheme={scheme}", f"h_dx={h_dx:g}",
           f"dx={DX:g}", *[f"+{o}" for o in options]]
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{res.stderr[-2000:]}")
    return float(json.loads(res.stdout.strip().splitlines()[-1])["median"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--only", nargs="*", default=list(SCHEMES))
    a = ap.parse_args(argv)
    c0 = 10.0 * math.sqrt(G * DEPTH)
    rows = []
    for scheme in a.only:
        h_dx, cfl = SCHEMES[scheme]
        h = h_dx * DX
        sides = {"rk4": (["integrator=rk4", f"cfl={cfl:g}"], cfl * h / c0),
                 "verlet": (["integrator=verlet", f"cfl={VERLET_CFL:g}"],
                            VERLET_CFL * h / c0)}
        for opts, _ in sides.values():  # compile and cache, untimed
            once(scheme, h_dx, opts, 1, a.ranks)
        ms = {k: [] for k in sides}
        for _ in range(a.repeats):
            for k, (opts, _) in sides.items():
                ms[k].append(once(scheme, h_dx, opts, a.steps, a.ranks))
        per_s = {k: [m / 1e3 / sides[k][1] for m in ms[k]] for k in sides}
        row = {"scheme": scheme, "h_dx": h_dx, "ranks": a.ranks, "steps": a.steps,
               "ms_per_step": ms, "dt": {k: v[1] for k, v in sides.items()},
               "s_per_simulated_s": per_s, "commit": code_commit()}
        rows.append(row)
        print(json.dumps(row), flush=True)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    lines = [f"Standing wave, dx = H/100, {a.ranks} ranks; median of {a.repeats} interleaved "
             f"runs of {a.steps} steps each (`python study/integrator_cost.py`)", "",
             "| scheme | integrator, CFL | dt [s] | ms/step | wall s per simulated s | "
             "RK4 / Verlet | commit |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        med = {k: statistics.median(v) for k, v in r["s_per_simulated_s"].items()}
        for k in ("rk4", "verlet"):
            cfl = SCHEMES[r["scheme"]][1] if k == "rk4" else VERLET_CFL
            ratio = f"{med['rk4'] / med['verlet']:.2f}" if k == "verlet" else ""
            lines.append(f"| {r['scheme']} {r['h_dx']:g}dx | {k}, {cfl:g} | {r['dt'][k]:.3g} | "
                         f"{statistics.median(r['ms_per_step'][k]):.1f} | {med[k]:.0f} | "
                         f"{ratio} | {r['commit']} |")
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

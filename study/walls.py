"""Wall treatments compared: which holds the fluid, at rest and through a dam break.

    python study/walls.py [--dx 0.02] [--only NAME ...]

Variants (delta-plus-SPH defaults, one rank each, two at a time): mirror ghosts with and
without the short-range wall spring (pulph/physics/wallforce.py; "without" sets its range
to 0 in this process). The fixed dummy particles (Adami et al. 2012) were measured the
same way at commit 2b0078d (``git checkout 2b0078d``, then this script runs them too) and
left the code after it: study/results/walls.md. Scenes:

* the hydrostatic tank (dx = 0.04, t sqrt(g/H) = 20): max |p - rho0 g (H - y)| / (rho0 g H)
  below the surface layer, and Ek at the end;
* the dam break (a = 0.5 m, dx, to t sqrt(g/a) = 10, t = 2.26 s; the mirror walls are
  whole planes, so the run-up never tops them): how far it got and why it stopped (a
  wall crossing or an instability), max (Em - Em(0)) over the energy the column can
  release (1.5 rho0 g a^3) and the run-up height.

Results: study/results/walls.md (and .json).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
OUT = ROOT / "study" / "results" / "walls"
VARIANTS = {"mirror+spring": ("mirror", True), "mirror": ("mirror", False)}
RHO0, G, A = 1000.0, 9.81, 0.5
DEFAULT_RANGE = 0.9  # pulph.physics.wallforce.RANGE, checked in main()


def one(job):
    scene, name, dx = job
    import numpy as np
    from mpi4py import MPI

    import pulph.physics.wallforce as wf
    from pulph.case import build_case
    from pulph.simulation import Simulation, Unstable

    _, spring = VARIANTS[name]
    # the pool reuses its processes: set the range for every job
    wf.RANGE = DEFAULT_RANGE if spring else 0.0
    if scene == "tank":
        case = build_case("hydrostatic_tank", ["dx=0.04", "tg=20"])
    else:
        case = build_case("dam_break", [f"dx={dx}", "t_end=2.26"])
    sim = Simulation(case, MPI.COMM_SELF, None)
    why = "reached the end"
    top = 0.0
    try:
        while sim.step_count < sim.n_steps:
            sim.run(min(50, sim.n_steps - sim.step_count))
            top = max(top, float(sim.pos[:, 1].max()))
    except Unstable as e:
        why = str(e)
    row = {"scene": scene, "variant": name, "dx": case.dx, "t": sim.t, "why": why,
           "wall_s": sim.wall}
    em = sim.diag.array("mechanical_energy")
    ek = sim.diag.array("kinetic_energy")
    if scene == "tank":
        p = case.c0**2 * (sim.rho - RHO0)
        y = sim.pos[:, 1]
        inner = y < 1.0 - 2 * case.h
        row["p_err"] = float(np.abs(p - RHO0 * G * (1.0 - y))[inner].max() / (RHO0 * G))
        row["ek_end"] = float(ek[-1] / (RHO0 * G * 2.0))
    else:
        release = 1.5 * RHO0 * G * A**3
        row["em_rise"] = float((em - em[0]).max() / release)
        row["run_up_a"] = top / A
        row["t_sqrt_g_a"] = sim.t * math.sqrt(G / A)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--only", nargs="*", default=list(VARIANTS))
    a = ap.parse_args()
    import pulph.physics.wallforce as wf

    assert wf.RANGE == DEFAULT_RANGE, "update DEFAULT_RANGE"
    jobs = [(s, v, a.dx) for s in ("tank", "dam") for v in a.only]
    with ProcessPoolExecutor(2) as ex:
        rows = list(ex.map(one, jobs))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    # the dummy rows were measured at 2b0078d (the code that had them)
    lines = ["# Wall treatments (`python study/walls.py`)", "",
             "delta-plus-SPH defaults, one rank. Tank: dx = 0.04, t sqrt(g/H) = 20. Dam "
             f"break: a = 0.5 m, dx = {a.dx:g}, to t sqrt(g/a) = 10.", "",
             "| scene | walls | reached t [s] | result | p error / rho0 g H | Ek end / "
             "rho0 g H^2 L | max (Em-Em0)/release | run-up / a |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        res = "end" if r["why"] == "reached the end" else r["why"].split(":")[0][:60]
        if "crossed" in r["why"]:
            res = "crossed the " + r["why"].split("crossed the ")[1].split(" wall")[0] + " wall"
        lines.append(f"| {r['scene']} | {r['variant']} | {r['t']:.3f} | {res} | "
                     f"{r.get('p_err', float('nan')):.4f} | {r.get('ek_end', float('nan')):.2e} "
                     f"| {r.get('em_rise', float('nan')):+.4f} | "
                     f"{r.get('run_up_a', float('nan')):.2f} |")
    lines += ["", "Full stop messages: study/results/walls.json."]
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    sys.stdout.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

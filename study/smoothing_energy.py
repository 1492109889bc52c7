"""delta-plus-SPH's smoothing length against energy creation and stability.

    python study/smoothing_energy.py [--dx 0.02 0.01] [--h-dx 1.0 1.1 1.2 1.3 1.5 2.0]

The inviscid standing wave (L = 1 m, eps = 0.1, 2 periods) on 2 ranks for each h/dx and
dx; in a closed inviscid run Em cannot rise above E0. For each run: its exit status (3 =
stopped as unstable), the time reached, max Em/E0 with its time and Em/E0 at the end.
The runs go to runs/bench/smoothing_energy/ (not in git); the table to
study/results/smoothing_energy.md. It sets delta-plus-SPH's ``holds_h_dx`` (the start-up
warning below it).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "runs" / "bench" / "smoothing_energy"
OUT = ROOT / "study" / "results" / "smoothing_energy.md"


def one_run(dx: float, h_dx: float) -> dict:
    out = RUNS / f"dx{dx:g}_h{h_dx:g}"
    cmd = [*os.environ.get("PULPH_BENCH_LAUNCHER", "mpirun -n 2").split(), sys.executable,
           "-m", "pulph", "standing_wave", "--set", f"dx={dx}", "--set", "length=1",
           "--set", "periods=2", "--set", f"h_dx={h_dx}", "--set", "snapshots=0",
           "--out", str(out), "--overwrite"]
    rc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True).returncode
    with h5py.File(out / "diagnostics.h5") as f:
        t, em, e0 = f["time"][()], f["mechanical_energy"][()], float(f.attrs["E0"])
    i = int(np.argmax(em))
    return {"dx": dx, "h_dx": h_dx, "status": rc, "t_end": float(t[-1]),
            "max": float(em[i] / e0), "t_max": float(t[i]), "end": float(em[-1] / e0)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.02, 0.01])
    ap.add_argument("--h-dx", type=float, nargs="+", default=[1.0, 1.1, 1.2, 1.3, 1.5, 2.0])
    a = ap.parse_args()
    rows = [one_run(dx, h) for dx in a.dx for h in a.h_dx]
    lines = ["# delta-plus-SPH: smoothing length, energy and stability",
             "", "`python study/smoothing_energy.py`: inviscid standing wave, L = 1 m, "
             "eps = 0.1, 2T, 2 ranks.", "",
             "| dx [m] | h/dx | exit | t reached [s] | max Em/E0 | at t [s] | end Em/E0 |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['dx']:g} | {r['h_dx']:g} | {r['status']} | {r['t_end']:.3f} | "
              f"{r['max']:.3f} | {r['t_max']:.3f} | {r['end']:.3f} |" for r in rows]
    OUT.write_text("\n".join(lines) + "\n")
    sys.stdout.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

"""Standing-wave validation runs of issue 2 (delta-plus-SPH), on 2 ranks by default.

Runs each configuration with ``mpirun -n RANKS python -m pulph standing_wave``, reads
``diagnostics.h5`` and writes ``study/results/standing_wave_<scheme>.json`` and a
Markdown table beside it: Em/E0 at each whole period against the linear reference,
wall time per step and particle-steps per second. Existing run folders are reused
unless ``--force``.

    python study/standing_wave.py                 # all six runs (about 40 min here)
    python study/standing_wave.py --only inviscid-h2.0
    python study/standing_wave.py --lattice square   # the same runs from a square lattice
    python study/standing_wave.py --long --scheme ulph-esdt   # issue 3: 10T, 10T, 5T at 1.35dx
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script: the study package is beside it
from study.metrics import ek_peaks  # noqa: E402

RESULTS = ROOT / "study" / "results"
RUNS = ROOT / "runs" / "bench"

log = logging.getLogger("bench")

# (label, re, periods, h_dx) -- issue 2 "Done when" (delta-plus-SPH)
CASES = [
    ("inviscid-h2.0", "inf", 5, 2.0),
    ("re2500-h2.0", "2500", 5, 2.0),
    ("re500-h2.0", "500", 1, 2.0),
    ("inviscid-h1.35", "inf", 5, 1.35),
    ("re2500-h1.35", "2500", 5, 1.35),
    ("re500-h1.35", "500", 1, 1.35),
]
# issue 3 "Done when" (ULPH-ESDT, and delta-plus-SPH run the same way): h = 1.35dx
LONG_CASES = [
    ("inviscid-h1.35-10T", "inf", 10, 1.35),
    ("re2500-h1.35-10T", "2500", 10, 1.35),
    ("re500-h1.35-5T", "500", 5, 1.35),
]


def git_commit() -> str:
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       text=True).strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run_one(label, re, periods, h_dx, ranks, scheme, dx, force, lattice="square"):
    tag = "" if lattice == "square" else f"-{lattice}"
    out = RUNS / f"{scheme}-{label}-n{ranks}-dx{dx:g}{tag}"
    diag = out / "diagnostics.h5"
    if force or not diag.exists() or not (out / "done").exists():
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks), sys.executable, "-m", "pulph",
               "standing_wave", "--set", f"re={re}", "--set", f"periods={periods}",
               "--set", f"h_dx={h_dx}", "--set", f"scheme={scheme}", "--set", f"dx={dx}",
               "--set", f"lattice={lattice}", "--set", "snapshots=0", "--out", str(out),
               "--overwrite"]
        log.info("running %s", " ".join(cmd[4:]))
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        (out / "stdout.txt").write_text(res.stdout + res.stderr) if out.exists() else None
        if res.returncode not in (0, 3):  # 3: went unstable, diagnostics kept
            return {"label": label, "failed": res.stderr.strip().splitlines()[-1:]}
        (out / "done").write_text("ok\n" if res.returncode == 0 else
                                  res.stderr.strip().splitlines()[-1] + "\n")
        (out / "commit.txt").write_text(git_commit() + "\n")
    stopped = (out / "done").read_text().strip()
    with h5py.File(diag) as f:
        t = f["time"][()]
        em = f["mechanical_energy"][()]
        ek = f["kinetic_energy"][()]
        wall = f["wall_time"][()]
        n = int(f["n_particles"][-1])
        cfg = json.loads(f.attrs["config"])
    from pulph.reference import linear_ivp

    k = 2 * math.pi
    nu = 0.0 if re == "inf" else math.sqrt(9.81) / float(re)
    T = 2 * math.pi / math.sqrt(9.81 * k * math.tanh(k))
    t_ref, ek_ref, em_ref, _ = linear_ivp(k, 1.0, nu, 0.05, (periods + 1) * T)
    rows = []
    for p in range(0, min(periods, int(t[-1] / T + 1e-6)) + 1):
        i = int(np.argmin(np.abs(t - p * T)))
        rows.append({"t_T": round(t[i] / T, 4), "Ek_E0": ek[i] / em[0], "Em_E0": em[i] / em[0],
                     "reference": float(np.interp(t[i], t_ref, em_ref))})
    peaks = []  # the wave's own energy: Em also counts what has left it (ulph_study Part 4)
    for tp, ep in ek_peaks(t, ek / em[0]):
        # the reference's own peak within a quarter period (not its value at tp: the
        # numerical peak is phase-shifted)
        near = np.abs(t_ref - tp) < 0.25 * T
        peaks.append({"t_T": round(tp / T, 4), "Ek_E0": round(ep, 5),
                      "reference": round(float(ek_ref[near].max()), 5)})
    steps = int(round(t[-1] / cfg["dt"]))
    made = out / "commit.txt"
    run_commit = made.read_text().strip() if made.exists() else "unrecorded"
    return {"label": label, "run_commit": run_commit, "scheme": scheme, "re": re,
            "stopped": None if stopped == "ok" else stopped,
            "h_dx": h_dx, "dx": dx, "lattice": lattice, "ranks": ranks, "n_particles": n,
            "steps": steps,
            "wall_s": wall[-1],
            "ms_per_step": 1e3 * wall[-1] / steps, "particle_steps_per_s": n * steps / wall[-1],
            "periods": rows, "ek_peaks": peaks}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--scheme", default="delta-plus-sph")
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--only", action="append", help="labels to run (default: all)")
    ap.add_argument("--lattice", default="hex", choices=("square", "hex"))
    ap.add_argument("--long", action="store_true",
                    help="the issue-3 runs (h = 1.35dx: inviscid and Re 2500 to 10T, Re 500 to 5T)")
    ap.add_argument("--force", action="store_true")
    args = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    results = []
    for label, re, periods, h_dx in (LONG_CASES if args.long else CASES):
        if args.only and label not in args.only:
            continue
        results.append(run_one(label, re, periods, h_dx, args.ranks, args.scheme, args.dx,
                               args.force, args.lattice))
        r = results[-1]
        if "failed" in r:
            log.info("%s FAILED: %s", label, r["failed"])
        else:
            last = r["periods"][-1]
            log.info("%s: Em/E0=%.4f at %.2fT (reference %.4f), %.1f ms/step", label,
                     last["Em_E0"], last["t_T"], last["reference"], r["ms_per_step"])
    name = f"standing_wave_{args.scheme}_n{args.ranks}_dx{args.dx:g}"
    name += "" if args.lattice == "square" else f"_{args.lattice}"
    name += "_long" if args.long else ""
    data = {"commit": git_commit(), "ranks": args.ranks, "results": results}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{name}.json").write_text(json.dumps(data, indent=1))
    lines = [f"summarised at commit {data['commit']}, {args.ranks} ranks, scheme {args.scheme}, "
             f"dx={args.dx}, {args.lattice} lattice; each run's own commit is in the JSON "
             "(run_commit)",
             "", "| run | t/T | Em/E0 | reference | Em/E0 - ref | max over whole periods "
             "\\|Em/E0 - ref\\| | ms/step | particle-steps/s |",
             "|---|---|---|---|---|---|---|---|"]
    for r in results:
        if "failed" in r:
            lines.append(f"| {r['label']} | failed: {r['failed']} | | | | | | |")
            continue
        last = r["periods"][-1]
        if r.get("stopped"):
            lines.append(f"| {r['label']} | {last['t_T']:.2f} (then {r['stopped']}) | "
                         f"{last['Em_E0']:.4f} | {last['reference']:.4f} | "
                         f"{last['Em_E0'] - last['reference']:+.4f} | | | |")
            continue
        worst = max(abs(p["Em_E0"] - p["reference"]) for p in r["periods"])
        lines.append(f"| {r['label']} | {last['t_T']:.2f} | {last['Em_E0']:.4f} | "
                     f"{last['reference']:.4f} | {last['Em_E0'] - last['reference']:+.4f} | "
                     f"{worst:.4f} | {r['ms_per_step']:.1f} | {r['particle_steps_per_s']:.3g} |")
    lines += ["", "Ek peaks (the wave's own energy, every T/2; reference in brackets):", ""]
    for r in results:
        if "failed" not in r:
            lines.append(f"* {r['label']}: " + ", ".join(
                f"{p['t_T']:.2f}T {p['Ek_E0']:.3f} ({p['reference']:.3f})"
                for p in r.get("ek_peaks", []) if abs(p["t_T"] - round(p["t_T"])) < 0.1))
    (RESULTS / f"{name}.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

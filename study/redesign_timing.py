"""ms/step before and after the scheme redesign (issue 13), interleaved in one run.

    python study/redesign_timing.py --before /path/to/checkout-of-d80d923 [--steps 200]
        [--repeats 3] [--ranks 2]

Each scene runs ``--steps`` steps on ``--ranks`` ranks with the code of the ``--before``
checkout (its ``pulph`` first on PYTHONPATH) and with this checkout's, alternating
before/after in every repeat so that machine load hits both alike. Each step is timed on
its own (study/step_timer.py: between barriers, after 10 untimed steps; compilation
excluded); a run gives its median step, and the table the median over the repeats, with
the after/before ratio and each side's fastest run. Results:
study/results/redesign_timing.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = {  # the standing wave at dx = H/100, L = 2 m; the tank at its defaults
    "standing wave, inviscid, ULPH-ESDT 1.35dx": [
        "standing_wave", "scheme=ulph-esdt", "h_dx=1.35"],
    "standing wave, inviscid, ULPH-ESDT Verlet 0.7, 1.35dx": [
        "standing_wave", "scheme=ulph-esdt", "h_dx=1.35", "cfl=0.7", "+integrator=verlet"],
    "standing wave, Re = 2500, ULPH-ESDT 1.35dx": [
        "standing_wave", "scheme=ulph-esdt", "h_dx=1.35", "re=2500"],
    "standing wave, inviscid, delta-plus-SPH 2dx": [
        "standing_wave", "scheme=delta-plus-sph", "h_dx=2"],
    "hydrostatic tank, delta-plus-SPH 2dx": ["hydrostatic_tank"],
    # terms off: the loops of the new code leave them out at compile time, the old one
    # computed the density gradient and the shifting sums and multiplied them by zero
    "standing wave, inviscid, delta-plus-SPH 2dx, delta=0, shifting=0": [
        "standing_wave", "scheme=delta-plus-sph", "h_dx=2", "+delta=0", "+shifting=0"],
}


def git_commit(path: Path) -> str:
    out = subprocess.run(["git", "-C", str(path), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


def once(tree: Path, args, steps, ranks) -> dict:
    """{"median", "min"} ms/step of one run with the pulph of ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree), OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
    cmd = ["mpirun", "-n", str(ranks), "-x", "PYTHONPATH", sys.executable,
           str(ROOT / "study" / "step_timer.py"), str(steps), *args]
    res = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, required=True)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--only", default="", help="scenes whose name contains this")
    ap.add_argument("--tag", default="", help="suffix of the result files")
    a = ap.parse_args()
    scenes = {k: v for k, v in SCENES.items() if a.only in k}
    trees = {"before": a.before.resolve(), "after": ROOT}
    commits = {k: git_commit(v) for k, v in trees.items()}
    for scene in scenes.values():  # compile (and cache) both versions, untimed
        for tree in trees.values():
            once(tree, scene, 1, a.ranks)
    runs = {s: {"before": [], "after": []} for s in scenes}
    for r in range(a.repeats):
        for s, scene in scenes.items():
            for which in (("before", "after") if r % 2 == 0 else ("after", "before")):
                runs[s][which].append(once(trees[which], scene, a.steps, a.ranks))
                print(f"{s}: {which} {runs[s][which][-1]}", flush=True)
    rows = []
    for s in scenes:
        b, f = (statistics.median(x["median"] for x in runs[s][k])
                for k in ("before", "after"))
        bmin, fmin = (min(x["min"] for x in runs[s][k]) for k in ("before", "after"))
        row = {"scene": s, "before_ms": b, "after_ms": f, "ratio": f / b,
               "before_min_ms": bmin, "after_min_ms": fmin, "runs": runs[s]}
        # wall seconds per simulated second: the sides may step with different dt (an
        # integrator or CFL of one side's defaults)
        dts = {k: runs[s][k][0].get("dt") for k in ("before", "after")}
        if all(dts.values()):
            row.update(before_dt=dts["before"], after_dt=dts["after"],
                       before_s_per_s=b / 1e3 / dts["before"],
                       after_s_per_s=f / 1e3 / dts["after"])
            row["ratio_per_s"] = row["after_s_per_s"] / row["before_s_per_s"]
        rows.append(row)
    data = {"commits": commits, "steps": a.steps, "repeats": a.repeats, "ranks": a.ranks,
            "rows": rows}
    out = ROOT / "study" / "results" / ("redesign_timing" + (f"_{a.tag}" if a.tag else ""))
    out.with_suffix(".json").write_text(json.dumps(data, indent=1) + "\n")
    lines = [f"ms/step, {a.ranks} ranks: the median step of {a.steps}, median over "
             f"{a.repeats} interleaved runs (fastest step in brackets); before = "
             f"{commits['before']}, after = {commits['after']}", "",
             "| scene | before | after | after / before | wall s per simulated s, before "
             "/ after (dt) | after / before per simulated s |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['before_ms']:.1f} ({r['before_min_ms']:.1f}) | "
              f"{r['after_ms']:.1f} ({r['after_min_ms']:.1f}) | {r['ratio']:.3f} | "
              + (f"{r['before_s_per_s']:.0f} ({r['before_dt']:.3g} s) / "
                 f"{r['after_s_per_s']:.0f} ({r['after_dt']:.3g} s) | {r['ratio_per_s']:.3f} |"
                 if "ratio_per_s" in r else " | |")
              for r in rows]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

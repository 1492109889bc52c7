"""Neighbour lists kept over several steps against lists made every step, by list skin.

    python study/verlet_lists.py [--skins 0.1 0.2 0.3] [--ranks 2] [--blocks 8]
    mpirun -n R python study/verlet_lists.py --worker --scene NAME --skin S

Each scene runs on ``--ranks`` ranks, one Numba thread each. After 10 untimed steps the
same simulation alternates blocks of 8 steps with the lists kept (``keep_lists``) and made
every step (both sides see the same flow and the same machine load), each step timed
between barriers. A row gives the median ms/step of each side, their ratio, and how many
steps a kept list lasted (the timed kept steps over the builds among them; "≥ n" when none
was made anew). The list skin is
``pulph.simulation.LIST_SKIN`` (the lists are made within 2h LIST_SKIN beyond the step's
radius), set before the simulation is made. Results: study/results/verlet_lists.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.store import code_commit, merged  # noqa: E402

OUT = ROOT / "study" / "results" / "verlet_lists"
SCENES = {  # name: (case, settings, scheme options, untimed steps before the blocks)
    "standing wave H/100, ULPH-ESDT 1.35dx, RK4": (
        "standing_wave", ["dx=0.01", "scheme=ulph-esdt", "h_dx=1.35"], [], 10),
    "standing wave H/100, ULPH-ESDT 1.35dx, Verlet 0.7": (
        "standing_wave", ["dx=0.01", "scheme=ulph-esdt", "h_dx=1.35", "cfl=0.7"],
        ["integrator=verlet"], 10),
    "standing wave H/100, delta-plus-SPH 2dx, RK4": (
        "standing_wave", ["dx=0.01", "scheme=delta-plus-sph", "h_dx=2"], [], 10),
    # the surge along the floor (t about 0.2 s at a/50): the fastest motion per step
    "dam break a/50, ULPH-ESDT, RK4, from t = 0.2 s": (
        "dam_break", ["dx=0.01", "scheme=ulph-esdt"], [], 460),
}


def worker(a) -> None:
    """The blocks of one scene under mpirun; rank 0 prints one JSON line."""
    from mpi4py import MPI

    import pulph.simulation as simulation
    from pulph.case import build_case
    from pulph.warmup import warm_up

    comm = MPI.COMM_WORLD
    warm_up(comm)
    simulation.LIST_SKIN = a.skin
    case_name, sets, opts, settle = SCENES[a.scene]
    case = build_case(case_name, [*sets, "snapshots=0"], opts)
    sim = simulation.Simulation(case, comm, None)
    for _ in range(settle):
        sim.step()
    times = {True: [], False: []}
    steps = {True: 0, False: 0}
    builds = {True: 0, False: 0}
    for block in range(a.blocks):
        keep = block % 2 == 0
        sim.keep_lists = keep
        sim.step()  # the first step of a block makes the lists where keep turns on
        b0 = sim.builds
        for _ in range(8):
            comm.Barrier()
            t0 = time.perf_counter()
            sim.step()
            comm.Barrier()
            times[keep].append(1e3 * (time.perf_counter() - t0))
        steps[keep] += 8
        builds[keep] += sim.builds - b0
    if comm.rank == 0:
        print(json.dumps({
            "scene": a.scene, "skin": a.skin, "ranks": comm.size, "n": sim.n_total,
            "kept_ms": statistics.median(times[True]),
            "fresh_ms": statistics.median(times[False]),
            "kept_steps": steps[True], "kept_builds": builds[True],
            "t_end": sim.t}), flush=True)


def lasts(row) -> str:
    """How many steps a kept list lasted: the timed kept steps over the builds in them."""
    if row["kept_builds"] == 0:
        return f"≥ {row['kept_steps']}"
    return f"{row['kept_steps'] / row['kept_builds']:.1f}"


def write(rows) -> None:
    """study/results/verlet_lists.{json,md}."""
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    lines = ["# Verlet lists: kept against made every step (`python study/verlet_lists.py`)",
             "", "Median ms/step of the steps of each kind, alternating blocks of 8 in one "
             "run; one Numba thread per rank.", "",
             "| scene | list skin | ranks | kept | every step | kept / every step | "
             "steps a list lasts | commit |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | {r['skin']:g} | {r['ranks']} | {r['kept_ms']:.1f} | "
                     f"{r['fresh_ms']:.1f} | {r['kept_ms'] / r['fresh_ms']:.3f} | "
                     f"{lasts(r)} | {r['commit']} |")
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--scene", default=next(iter(SCENES)))
    ap.add_argument("--skin", type=float, default=0.2)
    ap.add_argument("--skins", type=float, nargs="*", default=[0.1, 0.2, 0.3])
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--blocks", type=int, default=8)
    ap.add_argument("--only", default="", help="scenes whose name contains this")
    a = ap.parse_args(argv)
    if a.worker:
        worker(a)
        return
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               NUMBA_NUM_THREADS="1")
    new = []
    for scene in [s for s in SCENES if a.only in s]:
        for skin in a.skins:
            cmd = ["mpirun", "--oversubscribe", "-n", str(a.ranks), sys.executable, __file__,
                   "--worker", "--scene", scene, "--skin", str(skin),
                   "--blocks", str(a.blocks)]
            res = subprocess.run(cmd, cwd=ROOT, env=env, check=True, capture_output=True,
                                 text=True)
            row = json.loads([ln for ln in res.stdout.splitlines() if ln.startswith("{")][-1])
            row["commit"] = code_commit()
            new.append(row)
            write(merged(OUT, new, lambda r: (r["scene"], r["skin"], r["ranks"],
                                              r["commit"])))
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()

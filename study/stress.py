"""The stability stress suite (issue 15): every scene, each scheme at its defaults, two
resolutions, with what a run must show.

    python study/stress.py [--level 1|2|3|both] [--only SCENE ...] [--jobs 2]
                           [--schemes NAME ...] [--option KEY=VALUE ...] [--keep DIR]
    python study/stress.py --table     (rewrite the table and figure from stored rows)

Scenes (t_end in the scene's own time unit): the dam break to t sqrt(g/a) = 10, also
with a block 0.4a high in its way (dam_obstacle) and up a 20-degree slope (dam_slope); an
elliptic drop with a free surface all round (to t = 1 s); Taylor-Green vortices in a
doubly periodic box at Re = 100 and 1000 (to t = 1 s, kinetic-energy decay rate against
the exact 4 nu k^2); the hydrostatic tank to t sqrt(g/H) = 100; the standing wave at
eps = 0.1 for 100 periods, and at eps = 0.2 to 0.5 for 10 periods (wave_eps*: the
steepest standing wave is near eps = 0.2, so the steeper ones break); the sloshing tank
(L = 1 m, H = 0.5 m, lid at 1 m) shaken at its first natural frequency with X0 = 0.01 m
for 10 natural periods. Schemes: delta-plus-SPH (h = 2dx) and ULPH-ESDT (h = 1.35dx, its
tuned defaults). Level 1 is the coarse resolution, level 2 twice as fine; level 3, four
times as fine, exists for the dam break only (a/100). ``--keep DIR`` writes each run's
outputs (diagnostics, snapshots, a checkpoint every 10 minutes of wall time) into
DIR/SCENE_SCHEME_LEVEL, so that a long run that stops can be continued or traced from
its last checkpoint.

Each run, on one rank (``--jobs`` at a time), reports: reached the end or not (when, and
the stop message: where and why); the energy measure (conservative scenes: max |Em/E0 -
1|, dissipative ones: max (Em - Em(0)) / E_scale, which must not be positive); particles
lost (n at start - n at end); wall crossings (a crossing stops the run: 0 or 1); max
|rho/rho0 - 1| over the run (sampled every 20 steps); the steps the force criterion split
(docs/method.md §5.2); wall time; the commit. ``--option`` runs a variant of the
schemes' defaults (scheme options, e.g. ``m_eig_min=1``), reported as its own rows. Results:
study/results/stress.md and .json, written as each run ends (rows of earlier runs are
kept; a rerun replaces its own): stress.md opens with the suite at a glance (each
scene's default runs, per scheme and level: end, or the fraction of t_end reached),
drawn as study/results/stress_suite.png.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.store import code_commit, merged  # noqa: E402

OUT = ROOT / "study" / "results" / "stress"
G = 9.81
SCHEMES = {"delta-plus-sph": ["scheme=delta-plus-sph", "h_dx=2.0"],
           "ulph-esdt": ["scheme=ulph-esdt", "h_dx=1.35"]}


def scene_sets(scene: str, level: int) -> tuple[str, list[str]]:
    """(case name, --set values) of a scene at a level (1 coarse, 2 twice as fine)."""
    f = 2 ** (level - 1)
    return {
        "dam_break": ("dam_break", [f"dx={0.02 / f:g}", f"t_end={10 * math.sqrt(0.5 / G):.6g}"]),
        # walls inside the box (pulph/solids.py): a block in the surge's way, and a slope
        "dam_obstacle": ("dam_break", [f"dx={0.02 / f:g}", "obstacle=0.4",
                                       f"t_end={10 * math.sqrt(0.5 / G):.6g}"]),
        "dam_slope": ("dam_break", [f"dx={0.02 / f:g}", "slope=20",
                                    f"t_end={10 * math.sqrt(0.5 / G):.6g}"]),
        "drop": ("elliptic_drop", [f"dx={0.04 / f:g}", "t_end=1"]),
        "vortex_re100": ("taylor_green", [f"dx={0.02 / f:g}", "re=100", "t_end=1"]),
        "vortex_re1000": ("taylor_green", [f"dx={0.02 / f:g}", "re=1000", "t_end=1"]),
        "tank": ("hydrostatic_tank", [f"dx={0.04 / f:g}", "tg=100"]),
        "wave": ("standing_wave", [f"dx={0.04 / f:g}", "length=1", "periods=100",
                                   "snapshots=0"]),
        # steeper standing waves, up to and past breaking (a standing wave's height
        # cannot exceed about 0.2 of its wavelength: Penney & Price 1952), for 10 periods
        **{f"wave_eps{e:g}": ("standing_wave", [f"dx={0.04 / f:g}", "length=1", f"eps={e:g}",
                                                "periods=10", "snapshots=0"])
           for e in (0.2, 0.3, 0.4, 0.5)},
        # shaken at its first natural frequency: the linear response grows without bound,
        # so the waves steepen, break and reach the lid
        "sloshing": ("sloshing", [f"dx={0.02 / f:g}", "x0=0.01", "omega_ratio=1",
                                  "periods=10", "snapshots=0"]),
    }[scene]


def run_watched(case, every: int = 20, out_dir: Path | None = None,
                checkpoint_s: float = 600.0) -> dict:
    """Run ``case`` on one rank to its end or its stop, watching it every ``every`` steps:
    {"sim", "why" ("end" or the stop message), "n0" (particles at the start), "max_drho"
    (max abs(rho/rho0 - 1)), "mass_min", "mass_max" [kg/m], "wall_s"}. With ``out_dir``,
    the run's outputs go there, with a checkpoint every ``checkpoint_s`` s of wall time."""
    import numpy as np
    from mpi4py import MPI

    from pulph.simulation import Simulation, Unstable

    t0 = time.monotonic()
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    sim = Simulation(case, MPI.COMM_SELF, out_dir)
    last_checkpoint = time.monotonic()
    out = {"sim": sim, "why": "end", "n0": sim.n_total, "max_drho": 0.0,
           "mass_min": float(sim.mass.min()), "mass_max": float(sim.mass.max())}
    try:
        while sim.step_count < sim.n_steps:
            sim.run(min(every, sim.n_steps - sim.step_count), finish=False)
            out["max_drho"] = max(out["max_drho"],
                                  float(np.abs(sim.rho / case.rho0 - 1.0).max()))
            out["mass_min"] = min(out["mass_min"], float(sim.mass.min()))
            out["mass_max"] = max(out["mass_max"], float(sim.mass.max()))
            if out_dir is not None and time.monotonic() - last_checkpoint > checkpoint_s:
                sim.outputs.checkpoint(sim)
                last_checkpoint = time.monotonic()
    except Unstable as e:
        out["why"] = str(e)
    sim.outputs.finish(sim)  # the last diagnostics row (and snapshot with out_dir)
    out["wall_s"] = time.monotonic() - t0
    return out


def one(job) -> dict:
    scene, scheme, level, options, keep = job
    import numpy as np

    from pulph.case import build_case

    name, sets = scene_sets(scene, level)
    case = build_case(name, sets + SCHEMES[scheme], list(options))
    w = run_watched(case, out_dir=None if keep is None
                    else Path(keep) / f"{scene}_{scheme}_{level}")
    sim, why, drho = w["sim"], w["why"], w["max_drho"]
    n0 = w["n0"]
    em = sim.diag.array("mechanical_energy")
    ek = sim.diag.array("kinetic_energy")
    t = sim.diag.array("time")
    e0 = float(sim.e0[0])
    row = {"scene": scene, "scheme": scheme, "level": level, "variant": _variant(options),
           "dx": case.dx,
           "n": int(n0), "t_end": case.t_end, "t": sim.t, "ended": why == "end",
           "why": why, "lost": int(n0 - sim.diag.array("n_particles")[-1]),
           "crossings": int("crossed the" in why), "max_drho": drho,
           "wall_s": w["wall_s"], "split": int(sim.split_steps),
           "max_split": int(sim.max_split), "steps": int(sim.step_count),
           "commit": code_commit()}
    if scene.startswith("dam_"):
        release = 1.5 * case.rho0 * G * 0.5**3
        row["energy"] = float((em - em[0]).max() / release)
        row["energy_what"] = "max (Em-Em0)/release"
    elif scene.startswith("vortex"):
        rate = case.extra["decay_rate"]
        k = np.flatnonzero(t >= 0.5 * t[-1])[0] if len(t) > 2 else len(t) - 1
        measured = -np.log(ek[-1] / ek[k]) / (t[-1] - t[k]) if t[-1] > t[k] else float("nan")
        row["energy"] = float(measured / rate - 1.0)
        row["energy_what"] = "decay rate / exact - 1 (second half)"
    elif scene == "tank":
        scale = case.rho0 * G * 1.0**2 * 2.0
        row["energy"] = float((em - em[0]).max() / scale)
        row["energy_what"] = "max (Em-Em0)/(rho0 g H^2 L)"
    elif scene == "sloshing":  # forced: the forcing's work is not in Em
        eta = sim.diag.array("elevation")
        row["energy"] = float(np.nanmax(np.abs(eta)) / case.params.depth)
        row["energy_what"] = "max abs(eta) at the walls / H"
    elif scene == "drop":
        row["energy"] = float(np.abs(em / e0 - 1.0).max())
        row["energy_what"] = "max |Em/E0 - 1|"
    else:
        row["energy"] = float(1.0 - em[-1] / e0)
        row["energy_what"] = "1 - Em/E0 at the end"
    return row


def _variant(options) -> str:
    return ", ".join(options) or "defaults"


def _key(r):
    return r["scene"], r["scheme"], r["level"], r.get("variant", "defaults")


def _split(r) -> str:
    """Steps the force criterion split, of all, and the most substeps (docs/method.md §5.2)."""
    if "split" not in r:
        return "(no criterion)"
    return f"{r['split']} of {r['steps']}" + (f" (<= {r['max_split']})" if r["split"] else "")


def table(rows) -> list[str]:
    out = ["| scene | scheme | level | dx [m] | particles | reached t / t_end | energy | "
           "lost | crossings | max abs(rho/rho0-1) | split steps | wall [s] | commit |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        reach = f"{r['t']:.3g} / {r['t_end']:.3g}" + ("" if r["ended"] else " (stopped)")
        v = r.get("variant", "defaults")
        name = r["scheme"] + ("" if v == "defaults" else f" ({v})")
        out.append(f"| {r['scene']} | {name} | {r['level']} | {r['dx']:g} | {r['n']} | "
                   f"{reach} | {r['energy']:+.4f} ({r['energy_what']}) | {r['lost']} | "
                   f"{r['crossings']} | {r['max_drho']:.3f} | {_split(r)} | "
                   f"{r['wall_s']:.0f} | {r.get('commit', 'before 3bee0bf')} |")
    return out


SCENES = ["dam_break", "dam_obstacle", "dam_slope", "drop", "vortex_re100", "vortex_re1000",
          "tank", "wave", "wave_eps0.2", "wave_eps0.3", "wave_eps0.4", "wave_eps0.5",
          "sloshing"]
COLUMNS = [(k, lv) for k in SCHEMES for lv in (1, 2)]


def _cell(r) -> str:
    """A summary cell: 'end' or 'stop' and the fraction of t_end reached, then what the run
    lost or crossed, a vortex's decay-rate error, a rise of Em above Em(0) / its scale."""
    if r is None:
        return "not run"
    text = "end" if r["ended"] else f"stop {r['t'] / r['t_end']:.2f}"
    bad = [f"{r[k]} {k}" for k in ("lost", "crossings") if r[k]]
    if r["scene"].startswith("vortex"):  # the decay rate's error, asked within 1 %
        bad.append(f"decay {100 * r['energy']:+.1f} %")
    elif r["energy_what"].startswith("max (Em-Em0)") and r["energy"] > 0.0:  # must not rise
        bad.append(f"Em +{r['energy']:.4f}")
    elif _wave_out(r):
        bad.append(f"Em/E0 {1.0 - r['energy']:+.2f}")  # at the end
    return text + (f" ({', '.join(bad)})" if bad else "")


def summary(rows) -> list[str]:
    """The suite at a glance: each scene's default run per scheme and level (markdown)."""
    pick = {(r["scene"], r["scheme"], r["level"]): r for r in rows
            if r.get("variant", "defaults") == "defaults"}
    head = " | ".join(f"{k} L{lv}" for k, lv in COLUMNS)
    out = [f"| scene | {head} |", "|---|" + "---|" * len(COLUMNS)]
    for scene in SCENES + (["dam_break (a/100)"] if any(r["level"] == 3 for r in rows) else []):
        if scene.endswith("(a/100)"):
            cells = [_cell(pick.get(("dam_break", k, 3))) if lv == 2 else ""
                     for k, lv in COLUMNS]
        else:
            cells = [_cell(pick.get((scene, k, lv))) for k, lv in COLUMNS]
        out.append(f"| {scene} | " + " | ".join(cells) + " |")
    return out


def _short_of(r) -> bool:
    """A run that ended but missed the suite's measure: Em above Em(0) in a dissipative
    flow, a wave's Em outside [0, E0] at the end (_wave_out), or a vortex's decay rate
    more than 1 % off at 100 x 100 particles (level 2)."""
    if r["scene"].startswith("vortex"):
        return r["level"] >= 2 and abs(r["energy"]) > 0.01
    return (r["energy_what"].startswith("max (Em-Em0)") and r["energy"] > 0.0) or _wave_out(r)


def _wave_out(r) -> bool:
    """An inviscid wave whose Em ended outside [0, E0]: above E0 it gained energy, below 0
    the still water's own energy fell (its level sank), neither of which the flow can do."""
    return r["energy_what"] == "1 - Em/E0 at the end" and not 0.0 <= r["energy"] <= 1.0


def figure(rows) -> None:
    """study/results/stress_suite.png: the summary as a coloured grid (green: reached the
    end with 0 lost and 0 crossings; amber: ended but missed its measure, _short_of; red:
    stopped, lost or crossed; grey: not run)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pick = {(r["scene"], r["scheme"], r["level"]): r for r in rows
            if r.get("variant", "defaults") == "defaults"}
    cols = COLUMNS + [(k, 3) for k in SCHEMES]
    fig, ax = plt.subplots(figsize=(8.6, 0.34 * len(SCENES) + 1.1))
    for y, scene in enumerate(SCENES):
        for x, (k, lv) in enumerate(cols):
            r = pick.get((scene, k, lv))
            if lv == 3 and scene != "dam_break":
                continue
            ok = r is not None and r["ended"] and not r["lost"] and not r["crossings"]
            color = "0.85" if r is None else ("#7fc97f" if ok else "#f0766e")
            if ok and _short_of(r):
                color = "#fdc086"
            ax.add_patch(plt.Rectangle((x, y), 0.96, 0.9, color=color))
            ax.text(x + 0.48, y + 0.45, _cell(r).replace("not run", "-"), ha="center",
                    va="center", fontsize=6.5)
    ax.set_xlim(0, len(cols))
    ax.set_ylim(len(SCENES), 0)
    ax.set_xticks([x + 0.48 for x in range(len(cols))])
    ax.set_xticklabels([f"{k.replace('delta-plus-sph', 'δ⁺-SPH').replace('ulph-esdt', 'ULPH-ESDT')}"
                        f"\nlevel {lv}" for k, lv in cols], fontsize=7)
    ax.set_yticks([y + 0.45 for y in range(len(SCENES))])
    ax.set_yticklabels(SCENES, fontsize=7)
    ax.tick_params(length=0)
    for side in ax.spines.values():
        side.set_visible(False)
    ax.set_title("Stress suite at the defaults (python study/stress.py): end or stop "
                 "(fraction of t_end reached); amber: ended, but Em rose, a wave's Em left "
                 "[0, E0] or the vortex's decay is > 1 % off", fontsize=8)
    fig.savefig(OUT.parent / "stress_suite.png", dpi=120, bbox_inches="tight")
    plt.close(fig)


def write(rows) -> None:
    """stress.json (all rows), stress.md (summary and the full table) and the figure."""
    rows.sort(key=lambda r: (r["level"], r["scene"], r["scheme"], r.get("variant", "")))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    lines = ["# Stress suite (`python study/stress.py`)", "",
             "One rank per run, default settings (delta-plus-SPH h = 2dx, RK4 at CFL 1.5; "
             "ULPH-ESDT h = 1.35dx, Stormer-Verlet at CFL 0.6, whose rows of RK4 at 1.0, "
             "the default until then, say integrator=rk4) unless the scheme column names "
             "a variant. Stop messages in "
             "stress.json. Level 1 is the coarse resolution, level 2 twice as fine, "
             "level 3 (the dam break only) four times.", "", "## At the defaults", "",
             *summary(rows), "", "## Every run", "", *table(rows)]
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    figure(rows)
    sys.stdout.write("\n".join(lines) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--level", choices=["1", "2", "3", "both"], default="1")
    ap.add_argument("--only", nargs="*", default=SCENES)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES), choices=list(SCHEMES))
    ap.add_argument("--option", nargs="*", default=[], help="scheme options KEY=VALUE")
    ap.add_argument("--keep", default=None, metavar="DIR",
                    help="write each run's outputs and checkpoints into DIR/SCENE_SCHEME_LEVEL")
    ap.add_argument("--table", action="store_true",
                    help="run nothing: rewrite stress.md and the figure from stress.json")
    a = ap.parse_args(argv)
    path = OUT.with_suffix(".json")
    if a.table:
        write(json.loads(path.read_text()))
        return
    levels = [1, 2] if a.level == "both" else [int(a.level)]
    if 3 in levels and set(a.only) != {"dam_break"}:
        ap.error("level 3 exists for the dam break only: --level 3 --only dam_break")
    jobs = [(s, k, lv, tuple(a.option), a.keep) for lv in levels for s in a.only
            for k in a.schemes]
    # each row is stored as its run ends (read again before each write, so that two
    # invocations at once keep each other's rows): a long suite that is stopped keeps the
    # runs it finished
    with ProcessPoolExecutor(a.jobs) as ex:
        for fut in as_completed([ex.submit(one, j) for j in jobs]):
            write(merged(OUT, [fut.result()], _key))

if __name__ == "__main__":
    main()

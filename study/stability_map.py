"""Stability maps: each scheme on the (h/dx, CFL) plane, on the standing wave and the dam
break at a coarse resolution (issue 15).

    python study/stability_map.py [--scene wave|dam|both] [--schemes NAME ...]
                                  [--jobs 2] [--option KEY=VALUE ...] [--cfl C ...]
    python study/stability_map.py --table   (rewrite the table and figures from stored rows)

Each cell is one run on one rank at the scheme's defaults but for h/dx and the CFL number:

* wave: the paper's standing wave at dx = H/25 (one wavelength, inviscid, 5 periods);
  stable if it reaches 5T; coloured by the largest |Em/E0 - 1| at whole periods;
* dam: the dam break at a/25 to t sqrt(g/a) = 10; stable if it reaches the end; coloured
  by max (Em - Em0) over the energy the column can release (must not be positive).

Results: study/results/stability_map.{md,json} and stability_map_{scene}.png (rows of
earlier runs are kept; a rerun replaces its own).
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
OUT = ROOT / "study" / "results" / "stability_map"
G = 9.81
H_DX = (1.2, 1.35, 1.6, 2.0, 2.5)
CFL = (0.5, 1.0, 1.5, 2.0)
SCHEMES = ("delta-plus-sph", "ulph-esdt")
RELEASE = 1.5 * 1000.0 * G * 0.5**3  # J/m the a = 0.5 m column can release


def cell(job) -> dict:
    import numpy as np

    from pulph.case import build_case
    from study.store import code_commit
    from study.stress import run_watched

    scene, scheme, h_dx, cfl, options = job
    common = [f"scheme={scheme}", f"h_dx={h_dx}", f"cfl={cfl}"]
    if scene == "wave":
        case = build_case("standing_wave", ["dx=0.04", "length=1", "periods=5",
                                            "snapshots=0", *common], list(options))
    else:
        case = build_case("dam_break", ["dx=0.02", f"t_end={10 * math.sqrt(0.5 / G):.6g}",
                                        "snapshots=0", "lattice=hex", *common],
                          list(options))
    w = run_watched(case)
    sim, why = w["sim"], w["why"]
    t, em = sim.diag.array("time"), sim.diag.array("mechanical_energy")
    if scene == "wave":
        period = case.period
        idx = [int(np.argmin(np.abs(t - k * period))) for k in range(1, 6)
               if k * period <= t[-1] + 1e-9 * period]
        err = max((abs(em[i] / em[0] - 1.0) for i in idx), default=float("nan"))
        what = "max abs(Em/E0 - 1) at whole periods"
    else:
        err = float((em - em[0]).max() / RELEASE)
        what = "max (Em - Em0) / release"
    return {"scene": scene, "scheme": scheme, "h_dx": h_dx, "cfl": cfl,
            "variant": ", ".join(options) or "defaults", "t": sim.t, "t_end": case.t_end,
            "ended": why == "end", "why": why, "err": float(err), "err_what": what,
            "max_drho": w["max_drho"], "wall_s": w["wall_s"],
            "crossings": int("crossed the" in why), "commit": code_commit()}


def _key(r):
    return r["scene"], r["scheme"], r["variant"], r["h_dx"], r["cfl"]


def figure(rows, scene):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    groups = sorted({(r["scheme"], r["variant"]) for r in rows if r["scene"] == scene})
    if not groups:
        return
    fig, axes = plt.subplots(1, len(groups), figsize=(4.2 * len(groups), 3.6), squeeze=False)
    errs = [abs(r["err"]) for r in rows if r["scene"] == scene and r["ended"]
            and np.isfinite(r["err"]) and r["err"] != 0]
    lo, hi = (min(errs), max(errs)) if errs else (1e-4, 1.0)
    norm = matplotlib.colors.LogNorm(vmin=lo, vmax=max(hi, lo * 10))
    for ax, (scheme, variant) in zip(axes[0], groups, strict=True):
        sel = [r for r in rows if r["scene"] == scene and r["scheme"] == scheme
               and r["variant"] == variant]
        for r in sel:
            if r["ended"]:
                sc = ax.scatter(r["h_dx"], r["cfl"], c=[max(abs(r["err"]), lo)], norm=norm,
                                cmap="viridis", s=260, marker="s", edgecolors="k")
            else:
                ax.scatter(r["h_dx"], r["cfl"], marker="x", s=120, color="r")
                ax.annotate(f"{r['t'] / r['t_end']:.2f}", (r["h_dx"], r["cfl"]),
                            textcoords="offset points", xytext=(8, 6), fontsize=7,
                            color="r")
        name = scheme + ("" if variant == "defaults" else f" ({variant})")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("h / dx")
        ax.set_ylabel("CFL")
        ax.grid(alpha=0.3)
    if errs:
        fig.colorbar(sc, ax=axes[0].tolist(), label=sel[0]["err_what"] if sel else "")
    title = ("standing wave H/25, 5T" if scene == "wave" else "dam break a/25, t sqrt(g/a) = 10")
    fig.suptitle(f"Stability map, {title}: squares reached the end (colour: error), "
                 "crosses stopped (label: fraction reached)", fontsize=9)
    fig.savefig(OUT.parent / f"stability_map_{scene}.png", dpi=110, bbox_inches="tight")
    plt.close(fig)


def write(rows):
    rows = sorted(rows, key=_key)
    out = ["# Stability maps (`python study/stability_map.py`)", "",
           "One rank per run; the scheme's defaults but for h/dx and CFL (ULPH's "
           "integrator: Stormer-Verlet, RK4 where the row says integrator=rk4). Wave: standing "
           "wave H/25, inviscid, 5T. Dam: dam break a/25, hex lattice, to t sqrt(g/a) = 10.",
           "", "| scene | scheme | h/dx | CFL | reached t / t_end | error | max abs(rho/rho0-1) "
           "| wall [s] | commit |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        name = r["scheme"] + ("" if r["variant"] == "defaults" else f" ({r['variant']})")
        reach = f"{r['t']:.3g} / {r['t_end']:.3g}" + ("" if r["ended"] else " (stopped)")
        out.append(f"| {r['scene']} | {name} | {r['h_dx']:g} | {r['cfl']:g} | {reach} | "
                   f"{r['err']:+.4f} | {r['max_drho']:.3f} | {r['wall_s']:.0f} | "
                   f"{r.get('commit', 'not recorded')} |")
    OUT.with_suffix(".md").write_text("\n".join(out) + "\n")
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")
    for scene in ("wave", "dam"):
        figure(rows, scene)


def main(argv=None):
    from study.store import merged

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", choices=("wave", "dam", "both"), default="both")
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES), choices=list(SCHEMES))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--option", nargs="*", default=[], help="scheme options KEY=VALUE")
    ap.add_argument("--cfl", nargs="*", type=float, default=list(CFL),
                    help="the CFL numbers of the map (default: %(default)s)")
    ap.add_argument("--table", action="store_true",
                    help="run nothing: rewrite the table and the figures from the stored rows")
    a = ap.parse_args(argv)
    if a.table:
        write(json.loads(OUT.with_suffix(".json").read_text()))
        return
    scenes = ("wave", "dam") if a.scene == "both" else (a.scene,)
    jobs = [(sc, s, h, c, tuple(a.option)) for sc in scenes for s in a.schemes for h in H_DX
            for c in a.cfl]
    new = []
    with ProcessPoolExecutor(a.jobs) as ex:
        for r in ex.map(cell, jobs):  # written after each run
            new.append(r)
            print(json.dumps(r), flush=True)
            write(merged(OUT, new, _key))


if __name__ == "__main__":
    main()

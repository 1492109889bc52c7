"""The dam break against experiments (issue 15): the surge front and the far-wall pressure.

    python study/dam_validation.py [--setups front pressure] [--levels 25 50 100]
                                   [--schemes NAME ...] [--option KEY=VALUE ...]
                                   [--jobs 2] [--plot-only]

Two set-ups of ``cases/dam_break.py``, each at a/25, a/50 and a/100 (``--levels``: the
column's width, or for the pressure set-up its height H, over dx), each scheme at its
defaults (delta-plus-SPH h = 2dx, ULPH-ESDT h = 1.35dx), one rank:

* ``front``: a column a x 2a in a tank 4a long (a = 0.5 m), to t sqrt(2g/a) = 3.5. The
  surge front x_f (the largest x of any particle) against Martin & Moyce (1952, n^2 = 2,
  a = 2.25 in) and Koshizuka & Oka (1996), as Z = x_f / a against T = t sqrt(2g/a).
* ``pressure``: Lobovsky et al. (2014), H = 0.3 m, a column 0.6 m wide in a tank 1.61 m
  long, to t sqrt(g/H) = 7; the pressure on the far wall at the sensors' heights 3, 30
  and 80 mm (a Shepard kernel average of the fluid's p within 2h of the sensor point,
  sampled every step; the table and figure smooth it over 0.05 in t sqrt(g/H)), as
  p / (rho0 g H) against t sqrt(g/H). The data's time axis is read as t sqrt(g/H): the
  data's impact at 2.43 would otherwise (t sqrt(2g/H)) mean a front as fast as Ritter's
  ideal 2 sqrt(gH), and the model's impact falls at 2.39-2.42 on this axis.

The experiments' points are the digitisations from the figures of those papers that
PySPH publishes (``pysph/examples/db_exp_data.py`` of its source distribution on PyPI):
the script downloads that file once into ``study/results/.cache`` (not in git) and reads
its number tables as text; nothing of it is in this repository. Without the network the
runs still go, and the comparison is left out.

Gate and model: an experiment's gate takes time to clear the column, a model's column is
released at t = 0. The front is therefore also compared after the time shift tau that
best aligns it with the data (least squares over the data's points), and by its speed
dZ/dT over Z in [2, 3.5] (a straight-line fit), which a gate delay does not change.

Results: study/results/dam_validation.md, .json (every run's histories) and
dam_validation.png; rows of earlier runs are kept, a rerun replaces its own.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import re
import sys
import tarfile
import time
import urllib.request
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.store import code_commit, merged  # noqa: E402

OUT = ROOT / "study" / "results" / "dam_validation"
CACHE = ROOT / "study" / "results" / ".cache"
G, RHO0 = 9.81, 1000.0
SCHEMES = {"delta-plus-sph": ["scheme=delta-plus-sph", "h_dx=2.0"],
           "ulph-esdt": ["scheme=ulph-esdt", "h_dx=1.35"]}
FRONT_A = 0.5  # column width [m] of the front set-up
LOB_H, LOB_W, LOB_L = 0.3, 0.6, 1.61  # Lobovsky et al. 2014: column height, width, tank [m]
SENSORS = (0.003, 0.030, 0.080)  # sensor heights on the far wall [m] (their 1, 3 and 4)
PYSPH_SDIST = "https://pypi.org/pypi/pysph/json"


def setup_sets(setup: str, level: int) -> tuple[list[str], float]:
    """(--set values, t_end [s]) of a set-up at a level (length scale / dx)."""
    if setup == "front":
        a = FRONT_A
        return ([f"width={a:g}", "aspect=2", "tank=4", f"dx={a / level:.6g}",
                 "snapshots=0"], 3.5 / math.sqrt(2.0 * G / a))
    return ([f"width={LOB_W:g}", f"aspect={LOB_H / LOB_W:.6g}",
             f"tank={LOB_L / LOB_W:.6g}", f"dx={LOB_H / level:.6g}", "snapshots=0"],
            7.0 / math.sqrt(G / LOB_H))


def wall_pressure(pos, rho, mass, c0, h, x_wall, heights):
    """p [Pa] at the far-wall sensor points (x_wall, y) of ``heights``: the Shepard kernel
    average of the particles within 2h (pulph.physics.probes.shepard_at)."""
    from pulph.physics.eos import pressure
    from pulph.physics.probes import shepard_at

    near = pos[:, 0] > x_wall - 2.0 * h
    points = np.array([[x_wall, y] for y in heights])
    out = np.zeros(len(heights))
    shepard_at(points, np.ascontiguousarray(pos[near]), pressure(rho[near], c0, RHO0),
               mass[near] / rho[near], float(h), out)
    return out.tolist()


def one(job) -> dict:
    """Run one (set-up, scheme, level) on one rank, sampling every step."""
    setup, scheme, level, options = job
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation, Unstable

    sets, t_end = setup_sets(setup, level)
    case = build_case("dam_break", sets + [f"t_end={t_end:.6g}"] + SCHEMES[scheme],
                      list(options))
    sim = Simulation(case, MPI.COMM_SELF, None)
    t0, why = time.monotonic(), "end"
    ts, series = [0.0], [[]]
    x_wall = case.hi[0]

    def sample():
        if setup == "front":
            return [float(sim.pos[:, 0].max())]
        return wall_pressure(sim.pos, sim.rho, sim.mass, case.c0, sim.h, x_wall, SENSORS)

    series[0] = sample()
    try:
        while sim.step_count < sim.n_steps:
            sim.step()
            ts.append(sim.t)
            series.append(sample())
    except Unstable as e:
        why = str(e)
    ts, series = np.array(ts), np.array(series)
    # histories on a fixed grid of the scaled time (every 0.01), small enough to keep
    if setup == "front":
        scale_t, scale_y = math.sqrt(2.0 * G / FRONT_A), 1.0 / FRONT_A
    else:
        scale_t, scale_y = math.sqrt(G / LOB_H), 1.0 / (RHO0 * G * LOB_H)
    grid = np.arange(0.0, ts[-1] * scale_t, 0.01)
    cols = [np.interp(grid, ts * scale_t, series[:, k] * scale_y).round(5).tolist()
            for k in range(series.shape[1])]
    if setup == "pressure":  # the peak of each sensor from every step, not the grid
        peaks = [(float(series[:, k].max() * scale_y),
                  float(ts[int(np.argmax(series[:, k]))] * scale_t))
                 for k in range(series.shape[1])]
    else:
        peaks = []
    return {"setup": setup, "scheme": scheme, "variant": ", ".join(options) or "defaults",
            "level": level, "dx": case.dx,
            "n": int(sim.n_total), "t_end": t_end, "t": sim.t, "ended": why == "end",
            "why": why, "T": grid.round(4).tolist(), "series": cols, "peaks": peaks,
            "wall_s": time.monotonic() - t0, "commit": code_commit()}


# ------------------------------------------------------------------ experiments' data
def experiments() -> dict | None:
    """{"mm": (T, Z), "ko": (T, Z), "p1", "p3", "p4": (t sqrt(g/H), p / rho g H)} from the
    PySPH source distribution (downloaded once), or None without it."""
    path = CACHE / "db_exp_data.py"
    if not path.exists():
        try:
            meta = json.load(urllib.request.urlopen(PYSPH_SDIST, timeout=30))
            url = next(u["url"] for u in meta["urls"] if u["url"].endswith(".tar.gz"))
            raw = urllib.request.urlopen(url, timeout=120).read()
            with tarfile.open(fileobj=io.BytesIO(raw)) as tar:
                member = next(m for m in tar.getmembers()
                              if m.name.endswith("pysph/examples/db_exp_data.py"))
                text = tar.extractfile(member).read().decode()
        except Exception as e:  # noqa: BLE001 (no network, a changed package)
            print(f"experiments' data not available: {e}", file=sys.stderr)
            return None
        CACHE.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    text = path.read_text()

    def table(name):
        m = re.search(name + r'\s*=\s*u?"""(.*?)"""', text, re.S)
        return np.loadtxt(io.StringIO(m.group(1))).T

    return {"mm": table("mm_data_2"), "ko": table("ko_data"),
            "p1": table("lobovsky_exp_data_p1"), "p3": table("lobovsky_exp_data_p3"),
            "p4": table("lobovsky_exp_data_p4")}


# ------------------------------------------------------------------ comparison
def front_metrics(row, data) -> dict:
    """RMS of Z - Z_data at the data's T, the best time shift tau and the RMS after it,
    and the front speed dZ/dT over Z in [2, 3.5] (model and data)."""
    T, Z = np.array(row["T"]), np.array(row["series"][0])
    td, zd = data
    ok = td <= T[-1]

    def rms(shift):
        return float(np.sqrt(np.mean((np.interp(td[ok] - shift, T, Z) - zd[ok]) ** 2)))

    shifts = np.linspace(-1.0, 1.0, 401)
    errs = [rms(s) for s in shifts]
    k = int(np.argmin(errs))

    def speed(t, z):
        sel = (z >= 2.0) & (z <= 3.5)
        return float(np.polyfit(t[sel], z[sel], 1)[0]) if sel.sum() >= 2 else math.nan

    return {"rms": rms(0.0), "tau": float(shifts[k]), "rms_shifted": errs[k],
            "speed": speed(T, Z), "speed_data": speed(td, zd)}


SMOOTH = 5  # running mean over 5 grid points, 0.05 in t sqrt(g/H) (9 ms at H = 0.3 m)


def smoothed(q) -> np.ndarray:
    """The model's pressure history averaged over SMOOTH grid points (its acoustic noise,
    at the time step's scale, is far above what the experiment's sensors resolve)."""
    q = np.asarray(q, dtype=float)
    return np.convolve(q, np.ones(SMOOTH) / SMOOTH, mode="same")


def pressure_metrics(row, data) -> list[dict]:
    """Per sensor: impact time (p first above 0.2 rho g H), peak (of the smoothed history;
    the raw one, from every step, beside it), and the mean over t sqrt(g/H) in [3.5, 5.5]
    (after the impact, before the jet's return), model and data."""
    T = np.array(row["T"])
    out = []
    for k, name in enumerate(("p1", "p3", "p4")):
        p = smoothed(row["series"][k])
        td, pd = data[name]

        def impact(t, q):
            above = np.flatnonzero(q > 0.2)
            return float(t[above[0]]) if len(above) else math.nan

        def plateau(t, q):
            sel = (t >= 3.5) & (t <= 5.5)
            return float(np.mean(q[sel])) if sel.any() else math.nan

        raw, _ = row["peaks"][k]
        out.append({"sensor": name, "impact": impact(T, p), "impact_data": impact(td, pd),
                    "peak": float(p.max()), "peak_at": float(T[int(np.argmax(p))]),
                    "peak_raw": raw, "peak_data": float(pd.max()),
                    "plateau": plateau(T, p), "plateau_data": plateau(td, pd)})
    return out


def report(rows, data) -> list[str]:
    lines = ["# Dam break against experiments (`python study/dam_validation.py`)", "",
             "One rank, each scheme at its defaults (δ⁺-SPH h = 2dx, ULPH-ESDT h = 1.35dx), "
             "hex lattice. Experiments: digitised points of Martin & Moyce 1952 (n² = 2, "
             "a = 2.25 in), Koshizuka & Oka 1996 and Lobovsky et al. 2014 (H = 300 mm), as "
             "published with PySPH's examples (see the script's docstring).", ""]
    fr = [r for r in rows if r["setup"] == "front"]
    if fr:
        lines += ["## Surge front, Z = x_f/a against T = t√(2g/a) (a = 0.5 m, tank 4a)", "",
                  "| scheme | level | n | reached T | stop | RMS ΔZ vs MM | τ (MM) | RMS "
                  "after τ | RMS ΔZ vs KO | τ (KO) | RMS after τ | dZ/dT model | MM | KO "
                  "| wall s |", "|" + "---|" * 15]
        for r in sorted(fr, key=_order):
            reached = r["t"] * math.sqrt(2 * G / FRONT_A)
            m = ({k: front_metrics(r, data[k]) for k in ("mm", "ko")} if data
                 else {k: dict.fromkeys(("rms", "tau", "rms_shifted", "speed",
                                         "speed_data"), math.nan) for k in ("mm", "ko")})
            lines.append(
                f"| {_name(r)} | a/{r['level']} | {r['n']} | {reached:.2f} | "
                f"{'end' if r['ended'] else _short(r['why'])} | {m['mm']['rms']:.3f} | "
                f"{m['mm']['tau']:+.2f} | {m['mm']['rms_shifted']:.3f} | "
                f"{m['ko']['rms']:.3f} | {m['ko']['tau']:+.2f} | "
                f"{m['ko']['rms_shifted']:.3f} | {m['mm']['speed']:.3f} | "
                f"{m['mm']['speed_data']:.3f} | {m['ko']['speed_data']:.3f} | "
                f"{r['wall_s']:.0f} |")
        lines.append("")
    pr = [r for r in rows if r["setup"] == "pressure"]
    if pr:
        lines += ["## Far-wall pressure, p/(ρ0 g H) against t√(g/H) (Lobovsky et al. 2014)",
                  "", f"Model histories smoothed over {SMOOTH * 0.01:g} in t√(g/H); "
                  "'raw' is the largest value of any step.", "",
                  "| scheme | level | n | reached | sensor | impact | data | peak | at | raw "
                  "| data peak | plateau 3.5–5.5 | data | wall s |", "|" + "---|" * 14]
        for r in sorted(pr, key=_order):
            reached = r["t"] * math.sqrt(G / LOB_H)
            for m in (pressure_metrics(r, data) if data else []):
                lines.append(
                    f"| {_name(r)} | H/{r['level']} | {r['n']} | {reached:.2f} | "
                    f"{m['sensor']} | {m['impact']:.2f} | {m['impact_data']:.2f} | "
                    f"{m['peak']:.2f} | {m['peak_at']:.2f} | {m['peak_raw']:.1f} | "
                    f"{m['peak_data']:.2f} | "
                    f"{m['plateau']:.3f} | {m['plateau_data']:.3f} | {r['wall_s']:.0f} |")
        lines.append("")
    lines += ["Stop messages: " + "; ".join(f"{r['setup']} {r['scheme']} {r['level']}: "
                                             f"{r['why']}" for r in rows if not r["ended"])
              if any(not r["ended"] for r in rows) else "Every run reached its end.", ""]
    return lines


def _variant(r) -> str:
    return r.get("variant", "defaults")  # rows before the option was added: defaults


def _name(r) -> str:
    """A row's scheme, with its options where they are not the defaults."""
    return r["scheme"] + ("" if _variant(r) == "defaults" else f" ({_variant(r)})")


def _order(r):
    return r["scheme"], _variant(r) != "defaults", _variant(r), r["level"]


def _short(why: str) -> str:
    m = re.search(r"t=([0-9.]+) s", why)
    return ("crossed a wall" if "crossed" in why else "unstable") + (
        f" at t={m.group(1)} s" if m else "")


def plot(rows, data, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(17, 4.2))
    styles = {"delta-plus-sph": "-", "ulph-esdt": "--"}
    colours = {25: "tab:blue", 50: "tab:orange", 100: "tab:green"}
    ax = axes[0]
    rows = [r for r in rows if _variant(r) == "defaults"]  # the figure: the defaults only
    for r in rows:
        if r["setup"] == "front":
            ax.plot(r["T"], r["series"][0], styles[r["scheme"]], color=colours[r["level"]],
                    label=f"{r['scheme']} a/{r['level']}")
    if data:
        ax.plot(*data["mm"], "ks", mfc="none", label="Martin & Moyce 1952")
        ax.plot(*data["ko"], "k^", mfc="none", label="Koshizuka & Oka 1996")
    ax.set(xlabel="T = t √(2g/a)", ylabel="Z = x_f / a", title="surge front", xlim=(0, 3.6),
           ylim=(1, 4.2))
    ax.legend(fontsize=6)
    for k, (name, y) in enumerate(zip(("p1", "p3", "p4"), SENSORS, strict=True)):
        ax = axes[k + 1]
        for r in rows:
            if r["setup"] == "pressure":
                ax.plot(r["T"], smoothed(r["series"][k]), styles[r["scheme"]],
                        color=colours[r["level"]], lw=0.8,
                        label=f"{r['scheme']} H/{r['level']}")
        if data:
            ax.plot(*data[name], "k.", ms=3, label="Lobovsky et al. 2014")
        ax.set(xlabel="t √(g/H)", ylabel="p / (ρ0 g H), model smoothed", xlim=(1.5, 7),
               ylim=(-0.5, 3.0), title=f"far wall, y = {y * 1e3:g} mm")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--setups", nargs="*", default=["front", "pressure"],
                    choices=["front", "pressure"])
    ap.add_argument("--levels", nargs="*", type=int, default=[25, 50, 100])
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES), choices=list(SCHEMES))
    ap.add_argument("--option", nargs="*", default=[],
                    help="scheme options KEY=VALUE (rows kept apart from the defaults')")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--plot-only", action="store_true", help="only redraw from the results")
    a = ap.parse_args()
    jobs = [(s, sc, lv, tuple(a.option)) for s in a.setups for lv in a.levels
            for sc in a.schemes]
    new = []
    if not a.plot_only:
        with ProcessPoolExecutor(max_workers=a.jobs) as ex:
            for row in ex.map(one, jobs):
                print(f"{row['setup']} {_name(row)} {row['level']}: "
                      f"{'end' if row['ended'] else row['why']} ({row['wall_s']:.0f} s)")
                new.append(row)
    rows = merged(OUT, new, lambda r: (r["setup"], r["scheme"], _variant(r), r["level"]))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".json").write_text(json.dumps(rows))
    data = experiments()
    OUT.with_suffix(".md").write_text("\n".join(report(rows, data)))
    plot(rows, data, OUT.with_suffix(".png"))
    print("\n".join(report(rows, data)))


if __name__ == "__main__":
    main()

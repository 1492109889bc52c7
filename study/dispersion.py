"""The standing wave's period against linear dispersion at several depths (issue 15).

    python study/dispersion.py [--schemes NAME ...] [--only LABEL ...] [--jobs 2]
                               [--option KEY=VALUE ...] [--ka 0.03]

A small-amplitude inviscid standing wave (wavelength 1 m, one wavelength, periodic sides,
k A = 0.03 so that the nonlinear frequency shift, of order (k A)^2 / 8, stays near 1e-4)
at still-water depths H = 0.125, 0.25, 0.5, 1 (the paper's) and 2 m, that is kH = pi/4 to
4 pi, each scheme at its defaults, one rank, 5 periods. dx = lambda/50, and H/25 where that
is finer; the paper's depth also at lambda/100.

The period is measured from the elevation probe at the tank's middle antinode, eta(t)
sampled 100 times per period: its mean over the run is taken off, its zero crossings are
found by linear interpolation, and the period is twice the least-squares slope of the
crossing times against their count. It is compared with

* T0 = 2 pi / omega0, omega0^2 = g k tanh(kH), the incompressible linear relation, and
* Tc, the linear period of the weakly compressible fluid the schemes solve (sound speed
  c0 = 10 sqrt(gH), hydrostatic density at rest; ``compressible_omega``). The part of
  T/T0 - 1 that Tc/T0 - 1 explains is the model's compressibility, not the
  discretisation.

Results: study/results/dispersion.md and .json (rows of earlier runs are kept; a rerun
replaces its own). ``--option`` runs a variant of the schemes' defaults (scheme options,
e.g. ``m_iso=0``), reported as rows of its own; ``--ka`` another steepness (the paper's
wave, 2A/H = 0.1 at H = 1 m, has k A = 0.314, where the nonlinear shift is of order 1 %).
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
OUT = ROOT / "study" / "results" / "dispersion"
G = 9.81
KA = 0.03  # k A, the wave's steepness measure
PERIODS = 5
SAMPLES = 100  # elevation samples per period
SCHEMES = {"delta-plus-sph": ["scheme=delta-plus-sph", "h_dx=2.0"],
           "ulph-esdt": ["scheme=ulph-esdt", "h_dx=1.35"]}
# label: (depth H [m], dx [m])
RUNS = {"H=0.125": (0.125, 0.005), "H=0.25": (0.25, 0.01), "H=0.5": (0.5, 0.02),
        "H=1": (1.0, 0.02), "H=1, dx=0.01": (1.0, 0.01), "H=2": (2.0, 0.02)}


def compressible_omega(k: float, depth: float, c0: float, g: float = G) -> float:
    """omega [rad/s] of the linear standing wave of wavenumber k [1/m] in the fluid the
    schemes solve: p = c0^2 (rho - rho0), hydrostatic at rest, depth H [m] over a free-slip
    bottom. With the perturbations ~ exp(i(kx - omega t)), q = rho_b v and p' the pressure,

        dq/dy = i (omega^2/c0^2 - k^2) p / omega,   dp/dy = i omega q - beta p,
        q(0) = 0,   p(H) = i g q(H) / omega        (beta = g / c0^2),

    (the background density drops out but for its surface value rho0), whose solution gives

        omega^2 = g (s - beta^2/(4s)) sinh(sH) / (cosh(sH) - beta sinh(sH) / (2s)),
        s^2 = beta^2/4 + k^2 - omega^2/c0^2,

    solved by fixed-point iteration; c0 -> infinity gives omega^2 = g k tanh(kH)."""
    beta = g / (c0 * c0)
    w = math.sqrt(g * k * math.tanh(k * depth))
    for _ in range(200):
        s = math.sqrt(0.25 * beta * beta + k * k - w * w / (c0 * c0))
        th = math.tanh(s * depth)
        w_new = math.sqrt(g * (s - 0.25 * beta * beta / s) * th / (1.0 - 0.5 * beta * th / s))
        if abs(w_new - w) < 1e-15 * w:
            break
        w = w_new
    return w


def measured_period(t, eta) -> tuple[float, int]:
    """Period [s] from the zero crossings of eta(t) - mean(eta), and the crossing count.
    t : float64[n] [s]; eta : float64[n] [m]."""
    import numpy as np

    from study.metrics import crossing_period

    return crossing_period(t, eta - np.nanmean(eta))


def run(job) -> dict:
    from pulph.case import build_case
    from study.store import code_commit
    from study.stress import run_watched

    scheme, label, options, ka = job
    depth, dx = RUNS[label]
    amp = ka / (2.0 * math.pi)  # A [m] for lambda = 1 m
    case = build_case("standing_wave", [f"depth={depth:g}", f"dx={dx:g}", "length=1",
                                        f"eps={2 * amp / depth:.6g}", f"periods={PERIODS}",
                                        f"samples={SAMPLES}", "snapshots=0",
                                        *SCHEMES[scheme]], list(options))
    w = run_watched(case)
    sim, why = w["sim"], w["why"]
    t = sim.diag.array("time")
    eta = sim.diag.array("elevation")[:, 0]
    period, crossings = measured_period(t, eta)
    k = case.extra["k"]
    t0 = 2.0 * math.pi / case.extra["omega"]
    tc = 2.0 * math.pi / compressible_omega(k, depth, case.c0)
    return {"scheme": scheme, "variant": ", ".join(options) or "defaults", "ka": ka,
            "label": label,
            "depth": depth, "dx": dx, "kH": k * depth,
            "n": w["n0"], "ended": why == "end", "why": why, "T": period, "T0": t0,
            "Tc": tc, "crossings": crossings, "err": period / t0 - 1.0,
            "err_c": period / tc - 1.0, "comp": tc / t0 - 1.0, "wall_s": w["wall_s"],
            "commit": code_commit()}


def write(rows):
    order = list(RUNS)
    out = ["# Standing-wave period against linear dispersion (`python study/dispersion.py`)",
           "", f"Inviscid, k A = {KA} unless the run says, one wavelength (1 m), {PERIODS} "
           "periods, one rank. "
           "T from the zero crossings of the middle probe's elevation; T0 from omega^2 = "
           "g k tanh(kH); Tc the same for the weakly compressible fluid (c0 = 10 sqrt(gH)).",
           "", "| scheme | run | kH | particles | T [s] | T0 [s] | T/T0 - 1 | Tc/T0 - 1 | "
           "T/Tc - 1 | crossings | wall [s] | commit |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (*_key(r)[:2], _key(r)[3], order.index(r["label"]))):
        stop = "" if r["ended"] else " (stopped)"
        v = _key(r)[1]
        name = r["scheme"] + ("" if v == "defaults" else f" ({v})")
        ka = "" if _key(r)[3] == KA else f", kA={_key(r)[3]:g}"
        run = r["label"] + ("" if "dx=" in r["label"] else f", dx={r['dx']:g}")
        out.append(f"| {name} | {run}{ka}{stop} | {r['kH']:.3f} | "
                   f"{r['n']} | {r['T']:.5f} | {r['T0']:.5f} | {100 * r['err']:+.3f} % | "
                   f"{100 * r['comp']:+.3f} % | {100 * r['err_c']:+.3f} % | {r['crossings']} | "
                   f"{r['wall_s']:.0f} | {r.get('commit', 'not recorded')} |")
    out += [f"* {r['scheme']} ({_key(r)[1]}) {r['label']}: {r['why']}" for r in rows
            if not r["ended"]]
    OUT.with_suffix(".md").write_text("\n".join(out) + "\n")
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")


def main():
    from study.store import merged

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES), choices=list(SCHEMES))
    ap.add_argument("--only", nargs="*", default=None, help="run labels, e.g. 'H=0.25'")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--option", nargs="*", default=[], help="scheme options KEY=VALUE")
    ap.add_argument("--ka", type=float, default=KA, help="steepness k A")
    a = ap.parse_args()
    labels = a.only or list(RUNS)
    new = []
    with ProcessPoolExecutor(a.jobs) as ex:
        futs = [ex.submit(run, (s, lab, tuple(a.option), a.ka)) for s in a.schemes
                for lab in labels]
        for f in futs:  # written after each run, so a stopped study keeps what it has
            new.append(f.result())
            print(json.dumps(new[-1]), flush=True)
            write(merged(OUT, new, _key))


def _key(r):
    return r["scheme"], r.get("variant", "defaults"), r["label"], r.get("ka", KA)


if __name__ == "__main__":
    main()

"""The seed paper's study: Figure 3, Table 1 and the error-against-cost grid (issue 4).

Parts (``python -m study paper --part ...``):

* ``fig3``: Ek/E0 and Em/E0 over 10 periods at Re = 500, 2500 and inviscid for
  ulph-esdt h = 1.35dx, delta-plus-sph h = 1.35dx and h = 2dx, dx = H/100, 2 ranks,
  and the linear viscous reference. One wavelength with periodic sides (L = lambda =
  1 m): the paper's L = 2 m tank holds two copies of the same periodic flow (measured:
  equal to 4 digits at every period, docs/ulph_study.md Part 5) at twice the cost.
* ``table1``: wall time of the first 100 and 1000 steps of ulph-esdt h = 1.35dx and
  delta-plus-sph h = 2dx in the paper's tank (L = 2 m, dx = H/100) on 1 and 2 ranks,
  the ratio, and the wall time per simulated period.
* ``errorcost``: {ulph-esdt, ulph, delta-plus-sph} x h/dx {1.35, 1.6, 2.0} x dx {H/25,
  H/50, H/100} at Re = 2500 and inviscid, 5 periods, L = 1 m, 2 ranks: wall time per
  period, max over whole periods of |Em/E0 - reference| and the Ek-peak phase error;
  a log-log figure with each scheme's Pareto front, a table and convergence orders.

Outputs go to ``study/results/paper/`` (PNG, CSV, Markdown, JSON), each naming the
commits of the runs it shows.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from study.runner import RESULTS, Spec, _reference, wave_period

INF = math.inf
FIG3_RE = (500.0, 2500.0, INF)
FIG3_SCHEMES = (("ulph-esdt", 1.35), ("delta-plus-sph", 1.35), ("delta-plus-sph", 2.0))
EC_SCHEMES = ("ulph-esdt", "ulph", "delta-plus-sph")
EC_H = (1.35, 1.6, 2.0)
EC_DX = (0.04, 0.02, 0.01)
EC_RE = (2500.0, INF)
EC_PERIODS = 5.0
TABLE1 = (("ulph-esdt", 1.35), ("delta-plus-sph", 2.0))


def fig3_specs() -> list[Spec]:
    return [Spec(s, h, 0.01, re, periods=10.0) for re in FIG3_RE for s, h in FIG3_SCHEMES]


def table1_specs() -> list[Spec]:
    return [Spec(s, h, 0.01, INF, length=2.0, ranks=n, steps=k, samples=1)
            for n in (1, 2) for s, h in TABLE1 for k in (100, 1000)]


def errorcost_specs() -> list[Spec]:
    # coarse first, so that the cheap cells fill the table before the expensive ones; at
    # each dx the paper's two schemes before plain ulph, which a time budget leaves out first
    order = ("ulph-esdt", "delta-plus-sph", "ulph")
    return [Spec(s, h, dx, re, periods=EC_PERIODS) for dx in sorted(EC_DX, reverse=True)
            for s in order for re in EC_RE for h in EC_H]


def _re_label(re: float) -> str:
    return "inviscid" if math.isinf(re) else f"Re = {re:g}"


def _commits(summaries) -> list[str]:
    return sorted({s.get("commit", "?") for s in summaries})


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_fig3(res: dict[str, dict]) -> list[Path]:
    """Figure 3 a-c (PNG) and its data (CSV of each run's curves)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.9), sharey=True)
    T = wave_period()
    rows, used = [], []
    for ax, re in zip(axes, FIG3_RE, strict=True):
        rt, rek, rem, _ = _reference(re, 10.5 * T)
        ax.plot(rt / T, rek, color="k", lw=0.5, ls=":")
        ax.plot(rt / T, rem, color="k", lw=1.0, ls="--", label="linear theory")
        for c, (s, h) in enumerate(FIG3_SCHEMES):
            r = res.get(Spec(s, h, 0.01, re, periods=10.0).key)
            if not r or "curves" not in r:
                continue
            used.append(r)
            cv = r["curves"]
            lab = f"{s} h={h:g}dx" + ("" if r["status"] == "ok" else " (stopped)")
            ax.plot(cv["t_T"], cv["ek"], color=f"C{c}", lw=0.6, alpha=0.7)
            ax.plot(cv["t_T"], cv["em"], color=f"C{c}", lw=1.3, label=lab)
            for t, ek, em in zip(cv["t_T"], cv["ek"], cv["em"], strict=True):
                rows.append((_re_label(re), s, h, t, ek, em))
        ax.set_title(f"({'abc'[FIG3_RE.index(re)]}) {_re_label(re)}", fontsize=10)
        ax.set_xlabel("t / T")
        ax.set_xlim(0, 10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("$E_m/E_0$ (thick), $E_k/E_0$ (thin)")
    axes[0].set_ylim(0.0, 1.02)
    axes[-1].legend(fontsize=7, loc="lower left")
    fig.suptitle("Standing wave, dx = H/100, 2 ranks; commits "
                 + ", ".join(_commits(used)), fontsize=8)
    fig.tight_layout()
    png = RESULTS / "fig3.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    # the zoom on Em, where the schemes differ
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.4), sharey=True)
    for ax, re in zip(axes, FIG3_RE, strict=True):
        rt, _, rem, _ = _reference(re, 10.5 * T)
        ax.plot(rt / T, rem, color="k", lw=1.0, ls="--", label="linear theory")
        for c, (s, h) in enumerate(FIG3_SCHEMES):
            r = res.get(Spec(s, h, 0.01, re, periods=10.0).key)
            if r and "curves" in r:
                ax.plot(r["curves"]["t_T"], r["curves"]["em"], color=f"C{c}", lw=1.2,
                        label=f"{s} h={h:g}dx")
        ax.set_title(_re_label(re), fontsize=10)
        ax.set_xlabel("t / T")
        ax.set_xlim(0, 10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("$E_m/E_0$")
    axes[-1].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    zoom = RESULTS / "fig3_em.png"
    fig.savefig(zoom, dpi=100)
    plt.close(fig)
    data = RESULTS / "fig3.csv"
    with data.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["# commits " + " ".join(_commits(used))])
        w.writerow(["case", "scheme", "h_dx", "t_T", "Ek_E0", "Em_E0"])
        w.writerows(rows)
    return [png, zoom, data]


def write_table1(res: dict[str, dict]) -> list[Path]:
    """Table 1 (Markdown and JSON)."""
    T = wave_period()
    out = {"commits": [], "rows": []}
    used = []  # the summaries this table shows: it names their commits only
    lines = ["| ranks | scheme | h/dx | 100 steps [s] | 1000 steps [s] | ms/step (1000) "
             "| dt [s] | wall per period [s] |", "|---|---|---|---|---|---|---|---|"]
    per = {}
    for n in (1, 2):
        for s, h in TABLE1:
            a = res.get(Spec(s, h, 0.01, INF, length=2.0, ranks=n, steps=100, samples=1).key)
            b = res.get(Spec(s, h, 0.01, INF, length=2.0, ranks=n, steps=1000, samples=1).key)
            if not a or not b or "wall_s" not in a or "wall_s" not in b:
                lines.append(f"| {n} | {s} | {h:g} | not run | | | | |")
                continue
            used += [a, b]
            wpp = b["wall_s"] / b["steps"] * T / b["dt"]
            per[(n, s)] = (a["wall_s"], b["wall_s"], wpp)
            out["rows"].append({"ranks": n, "scheme": s, "h_dx": h, "wall_100": a["wall_s"],
                                "wall_1000": b["wall_s"], "dt": b["dt"],
                                "wall_per_period": wpp, "commit": b["commit"],
                                "threads": b.get("threads_per_rank")})
            lines.append(f"| {n} | {s} | {h:g} | {a['wall_s']:.2f} | {b['wall_s']:.1f} | "
                         f"{b['ms_per_step']:.1f} | {b['dt']:.3g} | {wpp:.1f} |")
    lines += ["", "| ranks | ratio 100 steps | ratio 1000 steps | ratio per period |",
              "|---|---|---|---|"]
    for n in (1, 2):
        u, d = per.get((n, "ulph-esdt")), per.get((n, "delta-plus-sph"))
        if u and d:
            r = [u[i] / d[i] for i in range(3)]
            out[f"ratio_n{n}"] = r
            lines.append(f"| {n} | {r[0]:.2f} | {r[1]:.2f} | {r[2]:.2f} |")
    out["commits"] = _commits(used)
    threads = sorted({f"{r['ranks']} rank(s): {r['threads']} Numba thread(s) per rank"
                      for r in out["rows"] if r.get("threads")})
    head = ["ulph-esdt h = 1.35dx against delta-plus-sph h = 2dx, L = 2 m, dx = H/100 "
            "(20 000 particles), inviscid; wall time of the stepping (Numba compilation "
            "excluded); " + ("; ".join(threads) or "threads not recorded")
            + " (Open MPI binds each rank to a core). Commits: "
            + ", ".join(out["commits"]) + ". The paper's ratio is 0.87.", ""]
    md = RESULTS / "table1.md"
    md.write_text("\n".join(head + lines) + "\n")
    js = RESULTS / "table1.json"
    js.write_text(json.dumps(out, indent=1) + "\n")
    return [md, js]


def pareto(points):
    """Indices of the points (cost, error) not dominated by a cheaper, better one,
    sorted by cost."""
    idx = sorted(range(len(points)), key=lambda i: points[i][0])
    front, best = [], math.inf
    for i in idx:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def convergence_order(dxs, errs):
    """Least-squares slope of log(error) against log(dx) (NaN with < 2 finite points)."""
    pts = [(math.log(d), math.log(e)) for d, e in zip(dxs, errs, strict=True)
           if e is not None and math.isfinite(e) and e > 0]
    if len(pts) < 2:
        return float("nan")
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def write_errorcost(res: dict[str, dict]) -> list[Path]:
    """The error-cost table (Markdown, CSV), figure (PNG) and convergence orders."""
    plt = _plt()
    cells = []
    for sp in errorcost_specs():
        r = res.get(sp.key)
        cell = {"scheme": sp.scheme, "h_dx": sp.h_dx, "dx": sp.dx, "re": sp.re}
        if r is None:
            cell["note"] = "not run (left out by the time budget)"
        elif r.get("status", "").startswith("failed"):
            cell["note"] = r["status"]
        else:
            cell.update(wall_per_period=r["wall_per_period_s"], em_error=r["em_error"],
                        phase_error=r["phase_error"], peak_error=r.get("peak_error"),
                        commit=r["commit"],
                        n_particles=r["n_particles"])
            if r["status"] != "ok":
                cell["note"] = f"unstable at t = {r['stopped_t_T']:.2f}T: {r['status']}"
            elif r.get("from_longer_run"):
                cell["note"] = f"first {EC_PERIODS:g}T of {r['from_longer_run']}"
        cells.append(cell)
    csv_path = RESULTS / "errorcost.csv"
    cols = ["scheme", "h_dx", "dx", "re", "n_particles", "wall_per_period", "em_error",
            "phase_error", "peak_error", "commit", "note"]
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for c in cells:
            w.writerow({k: c.get(k, "") for k in cols})
    lines = [f"Standing wave, L = 1 m, {EC_PERIODS:g} periods, 2 ranks. Em error = max over "
             "whole periods of |Em/E0 - linear reference|; phase error = max over the Ek "
             "peaks of |t_peak - t_peak,ref| / T; peak error = max over the Ek peaks of "
             "|Ek_peak - Ek_peak,ref| (the wave's own energy: Em also holds what has left "
             "the wave, and a settling column lowers it). Commits: "
             + ", ".join(sorted({c['commit'] for c in cells if 'commit' in c})), "",
             "| case | scheme | h/dx | dx | wall/period [s] | Em error | phase error | "
             "peak error | note |", "|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        if "em_error" in c:
            lines.append(f"| {_re_label(c['re'])} | {c['scheme']} | {c['h_dx']:g} | "
                         f"H/{round(1 / c['dx'])} | {c['wall_per_period']:.1f} | "
                         f"{c['em_error']:.4f} | {c['phase_error']:.4f} | "
                         f"{c['peak_error']:.4f} | {c.get('note', '')} |")
        else:
            lines.append(f"| {_re_label(c['re'])} | {c['scheme']} | {c['h_dx']:g} | "
                         f"H/{round(1 / c['dx'])} | | | | | {c['note']} |")
    lines += ["", "Convergence order (slope of log error against log dx over the dx run), "
              "Em error / phase error / Ek-peak error, and the number of dx it rests on:", "",
              "| case | scheme | h/dx | Em | phase | Ek peak | dx run |",
              "|---|---|---|---|---|---|---|"]
    orders = []
    for re in EC_RE:
        for s in EC_SCHEMES:
            for h in EC_H:
                sel = [c for c in cells if c["scheme"] == s and c["h_dx"] == h
                       and c["re"] == re and "em_error" in c and not c.get("note", "")
                       .startswith("unstable")]
                dxs = [c["dx"] for c in sel]
                oe = convergence_order(dxs, [c["em_error"] for c in sel])
                op = convergence_order(dxs, [c["phase_error"] for c in sel])
                ok = convergence_order(dxs, [c.get("peak_error") for c in sel])
                orders.append({"re": re, "scheme": s, "h_dx": h, "em": oe, "phase": op,
                               "peak": ok, "points": len(sel)})
                lines.append(f"| {_re_label(re)} | {s} | {h:g} | {oe:.2f} | {op:.2f} | "
                             f"{ok:.2f} | {len(sel)} |")
    md = RESULTS / "errorcost.md"
    md.write_text("\n".join(lines) + "\n")
    (RESULTS / "errorcost_orders.json").write_text(json.dumps(orders, indent=1) + "\n")
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.5), sharex=True)
    marks = {1.35: "o", 1.6: "s", 2.0: "^"}
    for col, re in enumerate(EC_RE):
        for row, (key, name) in enumerate((("em_error", "max |Em/E0 - ref|"),
                                           ("phase_error", "Ek-peak phase error / T"))):
            ax = axes[row, col]
            for k, s in enumerate(EC_SCHEMES):
                sel = [c for c in cells if c["scheme"] == s and c["re"] == re
                       and key in c and c[key] > 0 and math.isfinite(c[key])]
                for c in sel:
                    ax.loglog(c["wall_per_period"], c[key], marks[c["h_dx"]], color=f"C{k}",
                              ms=5, mfc="none")
                pts = [(c["wall_per_period"], c[key]) for c in sel]
                fr = pareto(pts)
                if fr:
                    ax.loglog([pts[i][0] for i in fr], [pts[i][1] for i in fr], "-",
                              color=f"C{k}", lw=1.0, label=s)
            ax.set_title(f"{_re_label(re)}: {name}", fontsize=9)
            ax.grid(alpha=0.3, which="both")
            if row == 1:
                ax.set_xlabel("wall time per period [s], 2 ranks")
    axes[0, 0].legend(fontsize=7, title="line: Pareto front; o 1.35, s 1.6, ^ 2.0 h/dx",
                      title_fontsize=7)
    fig.tight_layout()
    png = RESULTS / "errorcost.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return [md, csv_path, png]


def _last_peak(r: dict, re: float):
    """(t/T, Ek/E0, reference Ek/E0 peak) of the run's last Ek peak, or None."""
    from study.metrics import ek_peaks

    cv = r.get("curves")
    if not cv:
        return None
    T = wave_period()
    pk = ek_peaks(np.asarray(cv["t_T"]) * T, np.asarray(cv["ek"]), floor=0.01)
    if not len(pk):
        return None
    t, ek = pk[-1]
    rt, rek, _, _ = _reference(re, t + T)
    near = np.abs(rt - t) < 0.25 * T
    return t / T, float(ek), float(rek[near].max())


def write_claims(res: dict[str, dict]) -> list[Path]:
    """The numbers behind each of the paper's four claims (Markdown), from the Figure 3
    runs, Table 1 and the error-cost cells that exist."""
    lines = ["Numbers for the paper's claims, from the summaries in `runs/` (commits in each).",
             "", "Figure 3 runs (dx = H/100, L = 1 m, 2 ranks, 10T): max over whole periods of "
             "|Em/E0 - reference|, and the last Ek peak against the reference's:", "",
             "| case | scheme | h/dx | max \\|Em/E0 - ref\\| | Em/E0 - ref at the end | "
             "last Ek peak (t/T) | reference peak | max \\|Ek peak - ref\\| | phase error "
             "[T] |", "|---|---|---|---|---|---|---|---|---|"]
    for re in FIG3_RE:
        for s, h in FIG3_SCHEMES:
            r = res.get(Spec(s, h, 0.01, re, periods=10.0).key)
            if not r or "whole_periods" not in r:
                lines.append(f"| {_re_label(re)} | {s} | {h:g} | not run | | | | | |")
                continue
            end = r["whole_periods"][-1]
            pk = _last_peak(r, re)
            pk_txt = f"{pk[1]:.3f} ({pk[0]:.2f}) | {pk[2]:.3f}" if pk else " | "
            lines.append(f"| {_re_label(re)} | {s} | {h:g} | {r['em_error']:.4f} | "
                         f"{end['Em_E0'] - end['reference']:+.4f} ({end['t_T']:.2f}T) | "
                         f"{pk_txt} | {r.get('peak_error', float('nan')):.4f} | "
                         f"{r['phase_error']:.4f} |")
    for metric, name in (("em_error", "max |Em/E0 - ref|"),
                         ("peak_error", "max |Ek peak - ref| (the wave's own energy)")):
        lines += ["", f"Cheapest error-cost cell (5T, wall time per period on 2 ranks) of each "
                  f"scheme reaching a given {name}:", "",
                  "| case | tolerance | scheme | cell | wall/period [s] | error |",
                  "|---|---|---|---|---|---|"]
        for re in EC_RE:
            for tol in (0.05, 0.02, 0.01):
                for s in EC_SCHEMES:
                    best = None
                    for sp in errorcost_specs():
                        r = res.get(sp.key)
                        if (sp.scheme != s or sp.re != re or not r or r.get("status") != "ok"
                                or not r.get(metric, math.nan) <= tol):
                            continue
                        if best is None or (r["wall_per_period_s"]
                                            < best[1]["wall_per_period_s"]):
                            best = (sp, r)
                    if best is None:
                        lines.append(f"| {_re_label(re)} | {tol:g} | {s} | no cell run reaches it "
                                     "| | |")
                    else:
                        sp, r = best
                        lines.append(f"| {_re_label(re)} | {tol:g} | {s} | h={sp.h_dx:g}dx, "
                                     f"H/{round(1 / sp.dx)} | {r['wall_per_period_s']:.1f} | "
                                     f"{r[metric]:.4f} |")
    md = RESULTS / "claims.md"
    md.write_text("\n".join(lines) + "\n")
    return [md]

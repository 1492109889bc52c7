"""Does ULPH-ESDT need CFL 1.0? Errors and cost at CFL 1.0, 1.25 and 1.5 (not a test).

    python study/cfl_screen.py [--dx 0.02 0.01] [--cfl 1.25 1.5] [--force]

pulph runs ULPH at CFL 1.0 (the study too, STUDY_CFL), against 1.5 for delta-plus-SPH;
that factor is most of why a ULPH-ESDT period costs more than a delta-plus-SPH one at the
same dx (README, Table 1). This screen shows 1.5 is safe for the standing wave (the
default stays 1.0: the dam break blows up at 1.5, docs Part 7). This runs the error-cost cell
(standing wave, one wavelength, 5T, 2 ranks, h = 1.35dx, Re = 2500 and inviscid) at
larger CFL numbers through the study's runner (`study.runner`, summaries reused
from study/results/paper/runs/; CFL 1.0 is the error-cost grid's own cell) and writes
study/results/cfl_screen.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.runner import Spec, execute  # noqa: E402

OUT = ROOT / "study" / "results"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, nargs="+", default=[0.02])
    ap.add_argument("--cfl", type=float, nargs="+", default=[1.25, 1.5])
    ap.add_argument("--force", action="store_true")
    a = ap.parse_args(argv)
    rows = []
    for dx in a.dx:
        for re in (2500.0, math.inf):
            for cfl in (0.0, *a.cfl):
                spec = Spec("ulph-esdt", 1.35, dx, re, periods=5.0, cfl=cfl)
                s = execute(spec, force=a.force and cfl != 0.0)
                rows.append({"dx": dx, "re": re, "cfl": cfl or 1.0, "key": spec.key,
                             "status": s.get("status"), "commit": s.get("commit"),
                             "wall_per_period_s": s.get("wall_per_period_s"),
                             "em_error": s.get("em_error"), "phase_error": s.get("phase_error"),
                             "peak_error": s.get("peak_error"),
                             "stopped_t_T": s.get("stopped_t_T")})
                print(f"{spec.key}: {s.get('status')} Em error {s.get('em_error')}", flush=True)
    lines = ["ULPH-ESDT, h = 1.35dx, standing wave L = 1 m, 5T, 2 ranks; errors as in the "
             "error-cost grid (max over whole periods). Commits: "
             + ", ".join(sorted({r["commit"] for r in rows if r["commit"]})) + ".", "",
             "| dx | case | CFL | s per period | Em error | phase error [T] | Ek-peak error "
             "| status |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        case = "inviscid" if math.isinf(r["re"]) else f"Re = {r['re']:g}"
        ok = r["em_error"] is not None and r["status"] == "ok"
        nums = (f"{r['wall_per_period_s']:.1f} | {r['em_error']:.4f} | {r['phase_error']:.4f} | "
                f"{r['peak_error']:.4f}") if ok else " | | | "
        status = r["status"] if r["status"] == "ok" else (
            f"{r['status']} (at {r['stopped_t_T']:.2f}T)" if r.get("stopped_t_T")
            else r["status"])
        lines.append(f"| H/{1 / r['dx']:.0f} | {case} | {r['cfl']:g} | {nums} | {status} |")
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "cfl_screen.md").write_text("\n".join(lines) + "\n")
    (OUT / "cfl_screen.json").write_text(json.dumps(rows, indent=1, default=str) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

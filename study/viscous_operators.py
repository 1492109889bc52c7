"""How well the viscous operators dissipate the Taylor-Green vortex on the particles the run
has at time t (issue 15: ULPH-ESDT's vortex decays 3.7 % too slowly at 100 x 100).

    python study/viscous_operators.py [--levels 1 2] [--times 0 0.5] [--schemes NAME ...]

For each scheme at its defaults, the Re = 100 vortex of the stress suite (L = 1 m, level 1
dx = L/50, level 2 L/100) is run on one rank to t; on the particles it has then, each
operator L below is applied to a velocity field u, and the dissipation it gives,
D = sum_i V_i u_i . (L u)_i, is compared with the exact one, sum_i V_i u_i . (lap u)_i
= -2 k^2 sum_i V_i |u_i|^2 (k = 2 pi / L). D / D_exact - 1 is the error of the kinetic
energy's decay rate the operator alone would make. Two fields:

* the exact vortex at the particles' positions: the operator's consistency on that
  particle set;
* the run's own particle velocities, scaled to the exact field's norm: the same plus the
  dissipation of the particle noise the flow carries (its short waves are damped at
  nu q^2 with q up to pi/dx, so a noise of 0.5 % of the velocity can cost several %).

Operators (V_j = m_j / rho_j, W the Wendland C2 kernel, h the scheme's, r = r_j - r_i,
M_i = sum_j W V_j r (x) r, A_i the blended inverse of docs/method.md §2.3, theta = 0.5):

* ``mc_ulph``: Monaghan-Cleary with the ULPH weight, 8 sum_j (u_ji . r / r^2) W Abar r V_j,
  Abar = (A_i + A_j) / 2 (ULPH-ESDT's default, docs/method.md §2.6);
* ``mc_kernel``: Monaghan-Cleary with the kernel gradient, 8 sum_j (u_ji . r / r^2)
  grad W V_j (delta-plus-SPH's);
* ``lap_ulph``: the ULPH Laplacian 2d / tr(M_i) sum_j W u_ji V_j (``viscous=laplacian``);
* ``lap_ulph_g``: the same with u_ji - G_i r, G_i = sum_j W u_ji (x) M_i^-1 r V_j: exact for
  quadratic fields where M_i is isotropic;
* ``lap_4th``: u_ji - G_i r weighted by W (r^T B_i r) / r^2 V_j, with B_i solving
  sum_j W V_j (r^T B r) / r^2 r (x) r = 2 I: exact for quadratic fields on any particle set
  with enough neighbours (a fourth-moment correction, after Fatehi & Manzari 2011).

Results: study/results/viscous_operators.md and .json.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
OUT = ROOT / "study" / "results" / "viscous_operators"
OPERATORS = ("mc_ulph", "mc_kernel", "lap_ulph", "lap_ulph_g", "lap_4th")


def kernel(r, h):
    """(W [1/m^2], F = -W'/r [1/m^4]) of pulph's kernel at the distances r [m]."""
    from pulph.physics.kernel import f_c2, w_c2

    return np.vectorize(w_c2)(r, h), np.vectorize(f_c2)(r, h)


def pairs_periodic(pos, reach, length):
    """(i, j, r_ji [n_pairs, 2]) of all pairs closer than reach in a periodic box."""
    out_i, out_j, out_r = [], [], []
    for a in range(0, len(pos), 500):
        d = pos[None, :, :] - pos[a:a + 500, None, :]
        d -= length * np.round(d / length)
        r2 = (d**2).sum(-1)
        ii, jj = np.nonzero((r2 < reach**2) & (r2 > 0.0))
        out_i.append(ii + a)
        out_j.append(jj)
        out_r.append(d[ii, jj])
    return np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_r)


def operators(pos, vol, h, u, length=1.0, theta=0.5):
    """{name: (L u) float64[n, 2]} of the operators above on the particle set."""
    n = len(pos)
    i, j, o = pairs_periodic(pos, 2.0 * h, length)
    r = np.hypot(o[:, 0], o[:, 1])
    w_, f_ = kernel(r, h)
    w = w_ * vol[j]
    m = np.zeros((n, 2, 2))
    np.add.at(m, i, w[:, None, None] * o[:, :, None] * o[:, None, :])
    minv = np.linalg.inv(m)
    tr = np.trace(m, axis1=1, axis2=2)
    a = (1.0 - theta) * minv + theta * (2.0 / tr)[:, None, None] * np.eye(2)
    uji = u[j] - u[i]
    pij = (uji * o).sum(1) / r**2

    def total(terms):
        s = np.zeros((n, 2))
        np.add.at(s, i, terms)
        return s

    g = w[:, None] * np.einsum("pab,pb->pa", 0.5 * (a[i] + a[j]), o)
    out = {"mc_ulph": total(8.0 * pij[:, None] * g),
           "mc_kernel": total(8.0 * pij[:, None] * (f_ * vol[j])[:, None] * o),
           "lap_ulph": total(w[:, None] * uji) * (4.0 / tr)[:, None]}
    e = np.einsum("pab,pb->pa", minv[i], o)
    grad = np.zeros((n, 2, 2))
    np.add.at(grad, i, w[:, None, None] * uji[:, :, None] * e[:, None, :])
    rem = uji - np.einsum("pab,pb->pa", grad[i], o)
    out["lap_ulph_g"] = total(w[:, None] * rem) * (4.0 / tr)[:, None]
    # fourth-moment weights: rows (11, 12, 22) of sum W V (r^T B r)/r^2 r (x) r = 2 I
    rr = np.stack([o[:, 0]**2, o[:, 0] * o[:, 1], o[:, 1]**2], 1)
    coef = np.stack([rr[:, 0], 2.0 * rr[:, 1], rr[:, 2]], 1) / r[:, None]**2
    t4 = np.zeros((n, 3, 3))
    np.add.at(t4, i, w[:, None, None] * rr[:, :, None] * coef[:, None, :])
    b = np.linalg.solve(t4, np.tile([2.0, 0.0, 2.0], (n, 1))[:, :, None])[:, :, 0]
    out["lap_4th"] = total((w * (coef * b[i]).sum(1))[:, None] * rem)
    return out


def measure(scheme: str, level: int, t: float) -> dict:
    """One row: the vortex of ``level`` run with ``scheme`` to ``t`` [s] on one rank, and
    each operator's D / D_exact - 1 on its particles for both fields."""
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation
    from study.store import code_commit
    from study.stress import SCHEMES

    dx = 0.02 / 2 ** (level - 1)
    case = build_case("taylor_green", [f"dx={dx:g}", "re=100", f"t_end={max(t, 1e-3):g}",
                                       *SCHEMES[scheme]], [])
    sim = Simulation(case, MPI.COMM_SELF, None)
    if t > 0.0:
        sim.run(sim.n_steps, finish=False)
    pos, vol = sim.pos.copy(), sim.mass / sim.rho
    k = 2.0 * math.pi
    exact = np.stack([-np.cos(k * pos[:, 0]) * np.sin(k * pos[:, 1]),
                      np.sin(k * pos[:, 0]) * np.cos(k * pos[:, 1])], 1)
    vel = sim.vel * math.sqrt((exact**2).sum() / (sim.vel**2).sum())
    noise = float(np.sqrt(((vel - exact * (vel * exact).sum() / (exact**2).sum())**2).sum()
                          / (vel**2).sum()))
    row = {"scheme": scheme, "level": level, "dx": dx, "t": sim.t, "n": len(pos),
           "noise": noise,
           "commit": code_commit()}
    h = case.scheme.options.h_dx * dx
    for field, u in (("exact", exact), ("particles", vel)):
        ops = operators(pos, vol, h, u)
        d_exact = float((vol[:, None] * u * (-2.0 * k * k * u)).sum())
        row[field] = {name: float((vol[:, None] * u * ops[name]).sum()) / d_exact - 1.0
                      for name in OPERATORS}
    return row


def write(rows) -> None:
    rows = sorted(rows, key=lambda r: (r["scheme"], r["level"], r["t"]))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1) + "\n")
    head = " | ".join(OPERATORS)
    lines = ["# Viscous operators on the Taylor-Green particles "
             "(`python study/viscous_operators.py`)", "",
             "Re 100 vortex of the stress suite, each scheme at its defaults, one rank, run "
             "to t; the dissipation each operator gives on the particles of time t, "
             "D / D_exact - 1, for the exact vortex at those positions and for the run's "
             "own velocities (scaled to the same norm). noise: the part of the run's "
             "velocity not along the vortex, over its norm.", "",
             f"| scheme | level | t [s] | noise | field | {head} | commit |",
             "|---|---|---|---|---|" + "---|" * len(OPERATORS) + "---|"]
    for r in rows:
        for field in ("exact", "particles"):
            vals = " | ".join(f"{r[field][o]:+.4f}" for o in OPERATORS)
            lines.append(f"| {r['scheme']} | {r['level']} | {r['t']:.3f} | {r['noise']:.4f} "
                         f"| {field} | {vals} | {r['commit']} |")
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    sys.stdout.write("\n".join(lines) + "\n")


def main():
    from study.store import merged

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", nargs="*", type=int, default=[1, 2])
    ap.add_argument("--times", nargs="*", type=float, default=[0.0, 0.5])
    ap.add_argument("--schemes", nargs="*", default=["ulph-esdt", "delta-plus-sph"])
    a = ap.parse_args()
    for s in a.schemes:
        for lv in a.levels:
            for t in a.times:
                write(merged(OUT, [measure(s, lv, t)],
                             lambda r: (r["scheme"], r["level"], round(r["t"], 2))))


if __name__ == "__main__":
    main()

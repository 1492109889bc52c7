"""Grid-scale noise and lattice disorder near the free surface, from a run's snapshots.

For every snapshot of a standing-wave run (docs/ulph_study.md Part 4) this prints

* ``noise``: the kinetic energy of the velocity left after a local linear least-squares
  fit over neighbours within ``--radius`` (default 4 dx), in units of E0 = rho g A^2 L / 4,
  summed over the particles above y = 0.7 H. A smooth wave gives ~0; grid-scale motion
  does not.
* ``sd_W``: the standard deviation of the kernel sum sum_j W_ij dx^2 (h as in the run) over
  the particles 3-6 dx below the local surface. An ordered lattice gives ~0 whatever its
  strain; clumps and gaps raise it.

Usage: python study/lattice_order.py RUN_DIR [RUN_DIR ...]

Brute-force neighbour search in chunks (numpy only): about 10 s per snapshot of the
one-wavelength box at dx = H/100.
"""

from __future__ import annotations

import argparse
import glob
import json
import math

import h5py
import numpy as np

from pulph.physics.kernel import w_c2

# the solver's own kernel, W(r, h) [1/m^2], applied elementwise
wendland_c2 = np.vectorize(w_c2, otypes=[float])


def analyse(path, cfg, h, radius_dx):
    dx, depth, length = cfg["dx"], cfg["depth"], cfg["length"]
    e0 = 1000.0 * 9.81 * (0.5 * cfg["eps"] * depth) ** 2 * length / 4.0
    with h5py.File(path, "r", locking=False) as f:
        p, u, t = f["position"][()], f["velocity"][()], float(f.attrs["time"])
    mass = 1000.0 * depth * length / len(p)
    col = np.floor(p[:, 0] / (2 * dx)).astype(int)
    top = np.full(col.max() + 1, -np.inf)
    np.maximum.at(top, col, p[:, 1])
    below = (top[col] - p[:, 1]) / dx
    rows = np.flatnonzero(p[:, 1] > 0.7 * depth)
    noise = 0.0
    ksum = []
    rad = radius_dx * dx
    for c in range(0, len(rows), 400):
        idx = rows[c:c + 400]
        d = p[None, :, :] - p[idx, None, :]
        d[..., 0] -= length * np.round(d[..., 0] / length)  # periodic in x
        r2 = (d ** 2).sum(-1)
        for k, i in enumerate(idx):
            js = np.flatnonzero(r2[k] < rad * rad)
            a = np.column_stack([np.ones(len(js)), d[k, js, 0], d[k, js, 1]])
            coef = np.linalg.lstsq(a, u[js], rcond=None)[0]
            noise += 0.5 * mass * float(((u[i] - coef[0]) ** 2).sum())
            if 3.0 <= below[i] < 6.0:
                ksum.append(wendland_c2(np.sqrt(r2[k][r2[k] < 4 * h * h]), h).sum() * dx * dx)
    return t, noise / e0, float(np.std(ksum)) if ksum else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--radius", type=float, default=4.0, help="fit radius in dx")
    args = ap.parse_args()
    for run in args.runs:
        with h5py.File(f"{run}/diagnostics.h5", "r", locking=False) as f:
            config = json.loads(f.attrs["config"])
        cfg = config["params"]
        g, k = 9.81, 2 * math.pi / cfg["wavelength"]
        period = 2 * math.pi / math.sqrt(g * k * math.tanh(k * cfg["depth"]))
        print(run)
        for snap in sorted(glob.glob(f"{run}/snapshot_*.h5")):
            t, noise, sd = analyse(snap, cfg, config["h"], args.radius)
            print(f"  t/T = {t / period:5.2f}  noise/E0 = {noise:.4f}  sd_W = {sd:.4f}")


if __name__ == "__main__":
    main()

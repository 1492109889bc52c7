"""Finding the state to resume a run from, and the history it had written up to it.

A run folder holds ``snapshot_NNNNN.h5`` files and, when checkpoints are on, one
``checkpoint.h5`` (the same layout, overwritten in place by an atomic rename). Each of
them carries, besides the fields of :mod:`pulph.io.snapshot`, the root attributes a
resumed run needs to continue exactly where the writer was:

=========  ================  =====  ============================================
time       float64           s      simulated time
step       int               -      steps taken
config     str (JSON)        -      resolved case, parameters and scheme
wall       float64           s      cumulative stepping wall time
e0         float64[3]        J/m    (Ek, Ep, Ec) at t = 0: Em is measured from them
y0         float64[probes]   m      surface height at the probes at t = 0
bounds     float64[ranks+1]  m      slab bounds of the writer (reused on as many ranks)
=========  ================  =====  ============================================

Everything here is local (rank 0 reads, the caller broadcasts); no MPI.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path

import h5py
import numpy as np

from pulph.io.snapshot import verify_snapshot

log = logging.getLogger(__name__)

CHECKPOINT = "checkpoint.h5"
RESUME_ATTRS = ("time", "step", "config", "wall", "e0", "y0", "bounds")
_SNAPSHOT = re.compile(r"snapshot_(\d{5})\.h5$")


class NoState(ValueError):
    """The folder holds no state a run can resume from."""


def _attrs(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        return {k: f.attrs[k] for k in f.attrs}


def snapshots(run_dir: Path) -> list[tuple[str, float, int, int]]:
    """(file name, time [s], step, n_particles) of every complete snapshot, by number."""
    out = []
    for p in sorted(Path(run_dir).glob("snapshot_*.h5")):
        if not _SNAPSHOT.match(p.name):
            continue
        with h5py.File(p, "r") as f:
            out.append((p.name, float(f.attrs["time"]), int(f.attrs["step"]),
                        int(f["id"].shape[0])))
    return out


def latest_state(run_dir: Path) -> Path:
    """The resumable file of ``run_dir`` with the most steps (the checkpoint wins a tie)
    whose data verify (io/snapshot.verify_snapshot); a newer file that does not is
    skipped with a warning naming it.

    Raises NoState, naming what is missing or what was tried, when there is none.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise NoState(f"run folder {run_dir} does not exist")
    # each file is opened once here (its attributes only), not again through snapshots()
    candidates = [p for p in sorted(run_dir.glob("snapshot_*.h5")) if _SNAPSHOT.match(p.name)]
    if (run_dir / CHECKPOINT).exists():
        candidates.append(run_dir / CHECKPOINT)
    ranked, tried = [], []
    for p in candidates:
        try:
            a = _attrs(p)
        except OSError as e:
            tried.append(f"{p.name} cannot be opened ({e})")
            continue
        if not all(k in a for k in RESUME_ATTRS):
            continue  # written before pulph recorded what a restart needs
        ranked.append((int(a["step"]), p.name == CHECKPOINT, p))
    # the newest first (the checkpoint wins a tie); the first whose data verify is used
    for _, _, p in sorted(ranked, key=lambda r: (r[0], r[1]), reverse=True):
        problem = verify_snapshot(p)
        if problem is None:
            for t in tried:
                log.warning("skipped %s", t)
            return p
        tried.append(problem)
    if tried:
        raise NoState(f"no valid state in {run_dir}; tried: " + "; ".join(tried))
    raise NoState(f"no resumable state in {run_dir}: it needs {CHECKPOINT} or a "
                  "snapshot_NNNNN.h5 written by this version of pulph")


def read_state_attrs(path: Path) -> dict:
    """The root attributes of a state file, with ``config`` parsed to a dict."""
    a = _attrs(path)
    a["config"] = json.loads(a["config"])
    return a


def history(diag_path: Path, t_max: float, columns) -> dict[str, list]:
    """Rows of a diagnostics file with time <= t_max, as lists per column.

    ``elevation`` rows are lists of probe values. A missing file gives empty lists.
    """
    rows = {k: [] for k in columns}
    if not Path(diag_path).exists():
        return rows
    with h5py.File(diag_path, "r") as f:
        keep = np.asarray(f["time"][()]) <= t_max
        for k in columns:
            if k in f:
                rows[k] = [v.tolist() if np.ndim(v) else v.item()
                           for v in np.asarray(f[k][()])[keep]]
    return rows


def config_differences(stored: dict, current: dict,
                       ignore=("ranks", "box", "period")) -> list[str]:
    """Keys (dotted for nested dicts) whose values differ between two configs. The rank
    count may change on a resume; the box and period follow from the parameters (and are
    absent from files of older versions)."""
    out = []
    for k in sorted(set(stored) | set(current)):
        if k in ignore:
            continue
        a, b = stored.get(k), current.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += [f"{k}.{d}" for d in config_differences(a, b, ())]
        elif a != b:
            out.append(k)
    return out

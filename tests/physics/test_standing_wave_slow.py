"""Issue 2 acceptance runs (slow: about 8 min each on 2 cores; `pytest -m slow`).

delta-plus-SPH, dx = H/100, h = 2dx, 2 ranks, against the linear initial-value reference
of docs/method.md §8.1 (inviscid: Em = E0).
"""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
T = 2 * math.pi / math.sqrt(9.81 * 2 * math.pi * math.tanh(2 * math.pi))


def _run(tmp_path, re, periods):
    out = tmp_path / "run"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    subprocess.run(["mpirun", "-n", "2", sys.executable, "-m", "pulph", "standing_wave",
                    "--set", f"re={re}", "--set", f"periods={periods}", "--set", "snapshots=0",
                    "--out", str(out)], cwd=ROOT, env=env, check=True, capture_output=True)
    with h5py.File(out / "diagnostics.h5") as f:
        t, em = f["time"][()], f["mechanical_energy"][()]
        assert json.loads(f.attrs["config"])["ranks"] == 2
    return float(np.interp(periods * T, t, em) / em[0])


@pytest.mark.slow
@pytest.mark.parametrize("re,periods,target,tol", [
    ("inf", 5, None, None),  # Em/E0 >= 0.95
    ("2500", 5, 0.4738, 0.03),
    ("500", 1, 0.5017, 0.03),
])
def test_standing_wave_energy_against_reference(tmp_path, re, periods, target, tol):
    ratio = _run(tmp_path, re, periods)
    if target is None:
        assert ratio >= 0.95, ratio
    else:
        assert abs(ratio - target) <= tol, ratio

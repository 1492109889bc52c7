"""The diagnostics file ``diagnostics.h5``: 1-D time series written by rank 0.

Datasets (all float64 except ``n_particles``, one row per sample):

=====================  ======  ==================================================
time                   s       simulated time
kinetic_energy         J/m     E_k = sum 1/2 m |u|^2
potential_energy       J/m     E_p = sum m g y (relative to y = 0)
compressible_energy    J/m     E_c = sum m c0^2 [ln(rho/rho0) + rho0/rho - 1]
mechanical_energy      J/m     E_k + (E_p - E_p(0)) + (E_c - E_c(0))
n_particles            -       particles, counted over the ranks at each sample
total_mass             kg/m    sum m over the ranks at each sample
wall_time              s       cumulative seconds spent stepping (JIT excluded)
elevation              m       float64[samples, probes], free-surface elevation
                               eta = Y(t) - Y(0) at each probe (physics/probes.py);
                               attribute ``probe_x`` [m]; only when the case has probes
=====================  ======  ==================================================

Root attributes: ``config``, the resolved parameters as a JSON string; ``e0``, (Ek, Ep,
Ec) at t = 0 [J/m]; ``E0`` = Em(0) = Ek(0) [J/m], the normalisation of the tools.

The file is rewritten whole under a temporary name and moved into place
(``os.replace``), so a reader, or a run stopped at any moment, always finds a
valid file holding every sample written so far. The run writes it at least every two
seconds of wall time and before every snapshot and checkpoint (outputs.py).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import h5py
import numpy as np

from pulph.io import OutputError, check_space, h5_file, writing

COLUMNS = {
    "time": ("s", "simulated time"),
    "kinetic_energy": ("J/m", "sum 1/2 m |u|^2"),
    "potential_energy": ("J/m", "sum m g y"),
    "compressible_energy": ("J/m", "sum m c0^2 [ln(rho/rho0) + rho0/rho - 1]"),
    "mechanical_energy": ("J/m", "Ek + (Ep - Ep(0)) + (Ec - Ec(0))"),
    "n_particles": ("1", "number of particles, counted over the ranks at each sample"),
    "total_mass": ("kg/m", "sum m over the ranks at each sample (it changes only by "
                   "round-off, also with the ULPH mass flux)"),
    "wall_time": ("s", "cumulative wall time spent stepping, JIT compilation excluded"),
}


class Diagnostics:
    """Accumulate samples (on every rank, cheaply) and write them from rank 0."""

    def __init__(self, path: Path | None, config_json: str, is_root: bool,
                 min_interval: float = 2.0, probes=(), e0=(0.0, 0.0, 0.0)):
        self.path = Path(path) if path is not None else None
        self.e0 = np.asarray(e0, dtype=np.float64)  # (Ek, Ep, Ec) at t = 0 [J/m]
        self.config_json = config_json
        self.is_root = is_root
        self.probes = np.asarray(probes, dtype=np.float64)
        self.rows: dict[str, list] = {k: [] for k in self._columns()}
        self.min_interval = min_interval
        self._last = 0.0

    def _columns(self):
        return [*COLUMNS, "elevation"] if len(self.probes) else list(COLUMNS)

    def append(self, **values) -> None:
        for k in self._columns():
            self.rows[k].append(values[k])
        if time.monotonic() - self._last > self.min_interval:
            self.flush()

    def array(self, name: str) -> np.ndarray:
        return np.asarray(self.rows[name])

    def flush(self) -> None:
        """Write the whole file atomically (rank 0 only; local, not collective)."""
        self._last = time.monotonic()
        if not self.is_root or self.path is None:
            return
        tmp = self.path.with_name(self.path.name + ".tmp")
        space = check_space(self.path, 8 * len(self.rows["time"]) * (len(self.rows) + len(
            self.probes)) + len(self.config_json))
        if space:
            raise OutputError(space)
        with writing(self.path, tmp):
            self._write(tmp)
            os.replace(tmp, self.path)

    def _write(self, tmp: Path) -> None:
        with h5_file(tmp, "w") as f:
            f.attrs["config"] = self.config_json
            # the normalisation: (Ek, Ep, Ec) at t = 0 and E0 = Em(0) = Ek(0) [J/m], kept
            # with the rows so that a file that starts later (a resume) still has it
            f.attrs["e0"] = self.e0
            f.attrs["E0"] = float(self.e0[0])
            for k, (unit, desc) in COLUMNS.items():
                dtype = np.int64 if k == "n_particles" else np.float64
                d = f.create_dataset(k, data=np.asarray(self.rows[k], dtype=dtype))
                d.attrs["unit"] = unit
                d.attrs["description"] = desc
            if len(self.probes):
                e = np.asarray(self.rows["elevation"], dtype=np.float64)
                d = f.create_dataset("elevation", data=e.reshape(-1, len(self.probes)))
                d.attrs["unit"] = "m"
                d.attrs["description"] = "free-surface elevation Y(t) - Y(0) at each probe"
                d.attrs["probe_x"] = self.probes


def read_diagnostics(path) -> dict:
    """All datasets of a diagnostics file as NumPy arrays, plus ``config`` (str) and, with
    probes, ``probe_x`` [m]."""
    with h5py.File(path, "r") as f:
        out = {k: f[k][()] for k in f}
        out["config"] = f.attrs["config"]
        if "E0" in f.attrs:
            out["E0"] = float(f.attrs["E0"])
        if "elevation" in f:
            out["probe_x"] = f["elevation"].attrs["probe_x"]
    return out

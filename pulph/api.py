"""The Python API: build a case, run it and read its results back, from a script or a
notebook, without glue::

    import pulph

    res = pulph.run("standing_wave", re=2500, scheme="ulph-esdt", periods=2)
    res.diagnostics["mechanical_energy"] / res.diagnostics["E0"]   # numpy arrays
    res.snapshot(t=1.0)["position"]                                 # float64[n, 2] [m]
    res.plot()                                                      # history.png
    res.view(field="speed")                                         # a picture of the end

    old = pulph.open_run("runs/standing_wave-20261218-101500")      # an earlier run

``run`` takes the case's parameters as keywords (``python -m pulph CASE --params`` lists
them; the same names and units as ``--set``) and the scheme's options as ``options``
(those of ``--scheme``). It runs on the ranks the script was started with (serially, or
under ``mpirun -n N python script.py``, where every rank calls it) and writes the same
output folder as the command line, so its results are the command line's, bit for bit.
Bad input raises :class:`pulph.config.ConfigError` (a ValueError) before anything is
written; a run that stops (unstable, a stop signal, an output that cannot be written)
raises :class:`RunError`, whose ``result`` still reads what the run wrote.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pulph.config import ConfigError

STATUS = {3: "stopped as unstable (or a particle crossed a wall)",
          4: "stopped by a signal, with a checkpoint to resume from",
          5: "stopped because an output could not be written"}


class RunError(RuntimeError):
    """A run that did not reach its end; ``status`` is the command line's exit status
    (3, 4 or 5, see STATUS) and ``result`` the :class:`Result` of what it wrote (None if
    it wrote no diagnostics)."""

    def __init__(self, message: str, status: int, result: Result | None):
        super().__init__(message)
        self.status, self.result = status, result


class Result:
    """A run's output folder, read back as numpy arrays. Local: no MPI, any rank."""

    def __init__(self, run_dir):
        self.dir = Path(run_dir)
        if not (self.dir / "diagnostics.h5").is_file():
            raise ConfigError(f"no diagnostics.h5 in {self.dir}; give a run's output folder")

    def __repr__(self) -> str:
        return f"pulph.Result({str(self.dir)!r})"

    @property
    def config(self) -> dict:
        """The run's resolved case, parameters and scheme (the stored JSON, as a dict)."""
        return json.loads(self.diagnostics["config"])

    @property
    def diagnostics(self) -> dict:
        """Column name -> float64[samples] (time [s], kinetic_energy, potential_energy,
        compressible_energy, mechanical_energy [J/m], n_particles, total_mass [kg/m],
        wall_time [s]; with probes, elevation float64[samples, probes] [m] and probe_x
        [m]); ``E0`` [J/m], the normalisation Em(0) = Ek(0); ``config`` (JSON text).
        Read anew on each access (a run still writing adds rows)."""
        from pulph.io.diagnostics import read_diagnostics

        return read_diagnostics(self.dir / "diagnostics.h5")

    def snapshots(self) -> list[tuple[float, int]]:
        """(time [s], step) of every snapshot, in time order."""
        from pulph.view import snapshot_list

        return [(t, step) for _, t, step in snapshot_list(self.dir)]

    def snapshot(self, t: float | None = None, step: int | None = None) -> dict:
        """The snapshot nearest to time ``t`` [s], or that of ``step``, else the last:
        id, position [m], velocity [m/s], density [kg/m^3], mass [kg/m], pressure [Pa],
        class (pulph/io/snapshot.py), sorted by id, and ``time``, ``step``."""
        from pulph.io.snapshot import load_snapshot
        from pulph.view import pick, snapshot_list

        if t is not None and step is not None:
            raise ConfigError("give t or step, not both")
        path, _, _ = pick(snapshot_list(self.dir), () if t is None else (t,),
                          () if step is None else (step,))[0]
        snap = load_snapshot(path)
        attrs = snap.pop("attrs")
        order = np.argsort(snap["id"], kind="stable")
        out = {k: v[order] for k, v in snap.items()}
        out["time"], out["step"] = float(attrs["time"]), int(attrs["step"])
        return out

    def plot(self, out=None) -> Path:
        """The energy (and elevation) history against the reference, as a PNG (default
        DIR/history.png); ``python -m pulph plot``."""
        from pulph.plot import plot_run

        return plot_run(self.dir, out)

    def view(self, field: str = "pressure", t: float | None = None,
             step: int | None = None, out=None) -> Path:
        """A picture of one snapshot (default the last); ``python -m pulph view``."""
        from pulph.view import render

        return render(self.dir, field=field, times=() if t is None else (t,),
                      steps=() if step is None else (step,), out=out)[0]

    def movie(self, out, field: str = "pressure", every: int = 1, fps: float = 8.0) -> Path:
        """A GIF or MP4 of the snapshots; ``python -m pulph view --movie``."""
        from pulph.view import movie

        return movie(self.dir, out, field=field, every=every, fps=fps)

    def to_xarray(self):
        """The diagnostics as an ``xarray.Dataset`` on the coordinate ``time`` [s] (needs
        xarray, which pulph does not depend on)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("Result.to_xarray needs xarray (pip install xarray); "
                              "Result.diagnostics gives the same columns as numpy "
                              "arrays") from None
        from pulph.io.diagnostics import COLUMNS

        d = self.diagnostics
        data = {k: ("time", d[k], {"units": unit, "description": desc})
                for k, (unit, desc) in COLUMNS.items() if k in d and k != "time"}
        coords = {"time": ("time", d["time"], {"units": "s"})}
        if "elevation" in d:
            data["elevation"] = (("time", "probe"), d["elevation"], {"units": "m"})
            coords["probe_x"] = ("probe", d["probe_x"], {"units": "m"})
        return xr.Dataset(data, coords=coords,
                          attrs={"E0": d.get("E0", np.nan), "config": d["config"]})


def open_run(run_dir) -> Result:
    """The :class:`Result` of an existing run folder."""
    return Result(run_dir)


def run(case: str, *, steps: int | None = None, out=None, options: dict | None = None,
        overwrite: bool = False, checkpoint_minutes: float = 0.0,
        progress_every: float = 10.0, comm=None, **params) -> Result:
    """Build ``case`` (a name in cases/ or a case file's path) with the parameters
    ``params`` and scheme ``options``, run it to its end (or ``steps`` steps) into ``out``
    (default runs/CASE-TIMESTAMP) and return its :class:`Result`. Collective over
    ``comm`` (default MPI.COMM_WORLD: every rank the script runs on calls it).

    The same as ``python -m pulph CASE --set K=V ... --scheme K=V ... --out OUT``."""
    from mpi4py import MPI

    from pulph import driver
    from pulph.case import build_case

    comm = MPI.COMM_WORLD if comm is None else comm
    if steps is not None and steps < 0:
        raise ConfigError(f"steps={steps} must be >= 0")
    built = build_case(case, params, options or {})
    out = driver.default_out(built, comm) if out is None else Path(out)
    status = driver.run(built, comm, out, steps, checkpoint_minutes=checkpoint_minutes,
                        overwrite=overwrite, progress_every=progress_every)
    result = Result(out) if (out / "diagnostics.h5").is_file() else None
    if status != 0:
        raise RunError(f"the run in {out} {STATUS.get(status, f'ended with status {status}')}",
                       status, result)
    return result

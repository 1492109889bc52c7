"""A peer in the same run: PySPH's 2-D dam break beside pulph's, at the same particle count.

    python study/peer_pysph.py [--t-end 0.1] [--cores 1 2] [--repeats 2] [--venv DIR]
    python study/peer_pysph.py --setup          # only make (or check) PySPH's environment
    python study/peer_pysph.py --table          # redraw peer_pysph.md from the stored rows
    mpirun -n R python study/peer_pysph.py --worker --scheme S --t-end T

PySPH is never a pulph dependency: ``--setup`` (and every run, when it is missing) makes
a virtual environment of its own, by default ``.pysph_venv`` in the repository root (not
in git), and installs PySPH 1.0b2 there from PyPI with the build tools it needs
(Cython < 3.1, compyle, cyarray, mako; its C++ is compiled with OpenMP at the first run).

The scene is PySPH's example ``dam_break_2d`` as it ships (Gomez-Gesteira et al. 2010): a
water column 1 m wide and 2 m high in a 4 m tank, c0 = 10 sqrt(2 g H) = 62.6 m/s, h =
1.3dx, two layers of boundary particles, at dx = 0.02 m: 5151 fluid and 2452 boundary
particles. PySPH runs it with its EDAC scheme (``--pysph-scheme edac``, the default here:
Ramachandran and Puri's entropically damped artificial compressibility, quintic spline, a
fixed dt = 0.125 h / c0). The example's default scheme, WCSPH (Tait equation, adaptive
dt), does not get through this resolution: its time step falls from 5e-5 to 1e-9 s by t =
0.066 s and the run stalls there (PySPH 1.0b2, here; at the example's own dx = 0.03 m it
runs). ``--pysph-scheme wcsph`` runs it anyway. pulph runs its own dam break at the same
sizes (``width=1 aspect=2 tank=4 dx=0.02``: 4968 fluid particles, mirror walls), δ⁺-SPH at
h = 2dx and ULPH-ESDT at h = 1.35dx, each at its defaults. Both run from rest to
``--t-end`` simulated seconds with no output, on 1 and 2 cores: PySPH with OpenMP threads
(``--openmp``, OMP_NUM_THREADS), pulph on MPI ranks with one Numba thread each. The runs
alternate in every repeat so that machine load hits all alike; the row of a run is the
median over the repeats.

Reported per run: the wall time of the time loop (PySPH's "Run took", which leaves out its
setup and the compilation; pulph's timed after warm-up and construction), steps and force
evaluations (PySPH: calls of its acceleration evaluation; pulph: calls of the scheme's
rates, the force-split substeps included), and from them: particle-steps per second
(fluid particles x steps / wall), force evaluations per second per core (fluid particles
x evaluations / wall / cores; PySPH's boundary particles also cost it work, which this
does not credit) and wall time per simulated second. Results in
study/results/peer_pysph.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.store import code_commit, merged  # noqa: E402

OUT = ROOT / "study" / "results" / "peer_pysph"
VENV = ROOT / ".pysph_venv"
PYSPH = "PySPH==1.0b2"
BUILD = ["numpy", "cython<3.1", "mako", "setuptools", "wheel", "compyle", "pytools", "beaker"]
DX = 0.02
PULPH_SETS = ["width=1", "aspect=2", "tank=4", f"dx={DX:g}", "snapshots=0"]
SCHEMES = {"delta-plus-sph": 2.0, "ulph-esdt": 1.35}
ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def setup(venv: Path) -> Path:
    """The python of an environment with PySPH (made when missing); raises with pip's
    message when it cannot be made."""
    py = venv / "bin" / "python"
    if py.exists() and subprocess.run([str(py), "-c", "import pysph"],
                                      capture_output=True).returncode == 0:
        return py
    print(f"making {venv} with {PYSPH} (a few minutes)", flush=True)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = [str(py), "-m", "pip", "install", "-q"]
    subprocess.run([*pip, *BUILD], check=True)
    # they import numpy and Cython at build time: no isolated build environment
    subprocess.run([*pip, "--no-build-isolation", "cyarray", PYSPH], check=True)
    return py


def run_pysph(py: Path, cores: int, t_end: float, scheme: str) -> dict:
    """One PySPH run of dam_break_2d, no output: wall of the time loop, steps, evaluations."""
    with tempfile.TemporaryDirectory(prefix="pysph_peer_") as d:
        cmd = [str(py), "-m", "pysph.examples.dam_break_2d", "--dx", f"{DX:g}", "--openmp",
               "--disable-output", "--tf", f"{t_end:g}", "--scheme", scheme, "-d", d]
        env = {**os.environ, "OMP_NUM_THREADS": str(cores)}
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=d)
        if p.returncode != 0:
            raise RuntimeError(f"PySPH failed ({p.returncode}): {p.stderr[-2000:]}")
        wall = float(re.search(r"Run took: ([0-9.]+) secs", p.stdout).group(1))
        fluid = int(re.search(r"fluid: (\d+)", p.stdout).group(1))
        boundary = int(re.search(r"boundary: (\d+)", p.stdout).group(1))
        prof = (Path(d) / "dam_break_2d" / "profile_info.csv")
        if not prof.exists():
            prof = next(Path(d).rglob("profile_info.csv"))
        calls = {}
        for line in prof.read_text().splitlines()[1:]:
            _, level, fn, n, _t = line.split(",")
            if level == "0":
                calls[fn] = int(n)
        steps = calls["Integrator.stage1"]  # one call a step in PySPH's integrators
        evals = calls["acceleration_eval_0"] + calls.get("Integrator.initial_acceleration", 0)
    return {"code": "PySPH 1.0b2", "scheme": f"{scheme.upper()} (h = 1.3dx)",
            "cores": cores, "fluid": fluid, "boundary": boundary, "steps": steps,
            "evals": evals, "wall": wall, "t": t_end}


def run_pulph(scheme: str, cores: int, t_end: float) -> dict:
    """One pulph run on ``cores`` ranks (study/peer_pysph.py --worker)."""
    cmd = ["mpirun", "-n", str(cores), sys.executable, str(Path(__file__).resolve()), "--worker",
           "--scheme", scheme, "--t-end", f"{t_end:g}"]
    env = {**os.environ, **ENV, "NUMBA_NUM_THREADS": "1"}
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    lines = [x for x in p.stdout.splitlines() if x.startswith("{")]
    if p.returncode != 0 or not lines:
        raise RuntimeError(f"pulph failed ({p.returncode}): {p.stderr[-2000:]}")
    return {**json.loads(lines[-1]), "cores": cores}


def worker(a) -> None:
    """Rank 0 prints one JSON line: the run's wall, steps and force evaluations."""
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.schemes.options import step_cfl
    from pulph.simulation import Simulation
    from pulph.warmup import warm_up

    comm = MPI.COMM_WORLD
    warm_up(comm)
    sets = [*PULPH_SETS, f"scheme={a.scheme}", f"h_dx={SCHEMES[a.scheme]:g}",
            f"t_end={a.t_end:g}"]
    sim = Simulation(build_case("dam_break", sets), comm, None)
    evals = [0]
    inner = sim.scheme.rates

    def counted(*args, **kwargs):
        evals[0] += 1
        return inner(*args, **kwargs)

    sim.scheme.rates = counted
    comm.Barrier()
    t0 = time.perf_counter()
    while sim.step_count < sim.n_steps:
        sim.step()
    comm.Barrier()
    wall = time.perf_counter() - t0
    if comm.rank == 0:
        o = sim.scheme.options
        sys.stdout.write(json.dumps({
            "code": f"pulph {code_commit()}", "scheme": f"{a.scheme} h = {o.h_dx:g}dx, "
            f"{sim.scheme.integrator_name} CFL {step_cfl(o):g}", "fluid": sim.n_total,
            "boundary": 0, "steps": sim.step_count, "evals": evals[0], "wall": wall,
            "t": sim.t}) + "\n")


def derived(r: dict) -> dict:
    """The row's rates from its counts."""
    return {**r, "particle_steps_per_s": r["fluid"] * r["steps"] / r["wall"],
            "evals_per_s_core": r["fluid"] * r["evals"] / r["wall"] / r["cores"],
            "wall_per_sim_s": r["wall"] / r["t"], "dt": r["t"] / r["steps"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", action="store_true", help="one pulph run (under mpirun)")
    ap.add_argument("--scheme", default="delta-plus-sph", choices=list(SCHEMES))
    ap.add_argument("--t-end", type=float, default=0.1, help="simulated time [s]")
    ap.add_argument("--cores", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--venv", type=Path, default=VENV)
    ap.add_argument("--pysph-scheme", default="edac", choices=["edac", "wcsph"])
    ap.add_argument("--setup", action="store_true", help="make the PySPH environment only")
    ap.add_argument("--table", action="store_true", help="redraw the table")
    a = ap.parse_args(argv)
    if a.worker:
        return worker(a)
    if a.table:
        return write(json.loads(OUT.with_suffix(".json").read_text()))
    py = setup(a.venv)
    if a.setup:
        print(f"PySPH is in {a.venv}")
        return None
    runs = [("pysph", None, c) for c in a.cores]
    runs += [("pulph", s, c) for c in a.cores for s in SCHEMES]
    got = {k: [] for k in runs}
    for rep in range(a.repeats):
        for k in runs:
            what, scheme, cores = k
            r = (run_pysph(py, cores, a.t_end, a.pysph_scheme) if what == "pysph"
                 else run_pulph(scheme, cores, a.t_end))
            got[k].append(derived(r))
            print(f"repeat {rep + 1}: {_line(got[k][-1])}", flush=True)
    rows = []
    for rs in got.values():
        mid = statistics.median(r["wall"] for r in rs)
        med = dict(min(rs, key=lambda r: abs(r["wall"] - mid)))  # the run of median wall
        med.update(repeats=len(rs), walls=[r["wall"] for r in rs], commit=code_commit(),
                   t_end=a.t_end)
        rows.append(med)
    write(merged(OUT, rows, key=lambda r: (r["code"].split()[0], r["scheme"], r["cores"],
                                          r["t_end"])))


def _line(r) -> str:
    return (f"{r['code']:14s} {r['scheme'][:38]:38s} {r['cores']} core(s): "
            f"{r['steps']} steps, {r['evals']} evaluations, {r['wall']:.1f} s; "
            f"{r['particle_steps_per_s']:.3g} particle-steps/s, "
            f"{r['evals_per_s_core']:.3g} evaluations/s/core, "
            f"{r['wall_per_sim_s']:.0f} s per simulated s")


def write(rows) -> None:
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    lines = ["# pulph beside PySPH (`python study/peer_pysph.py`)", "",
             "PySPH's example dam_break_2d at dx = 0.02 m (5151 fluid and 2452 boundary "
             "particles) and pulph's dam break of the "
             "same sizes (4968 fluid particles, mirror walls, each scheme at its defaults), "
             "from rest to t_end, no output, alternated in each repeat; the run of median "
             "wall time. Evaluations per second per core count fluid particles only.", "",
             "| code | scheme | cores | fluid (+ boundary) | t_end [s] | steps | dt [s] | "
             "evaluations | wall [s] | particle-steps/s | evaluations/s/core | "
             "wall s per simulated s | commit |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['code']} | {r['scheme']} | {r['cores']} | {r['fluid']}"
            + (f" (+ {r['boundary']})" if r["boundary"] else "")
            + f" | {r['t_end']:g} | {r['steps']} | {r['dt']:.3g} | {r['evals']} | "
            f"{r['wall']:.1f} | {r['particle_steps_per_s']:.3g} | "
            f"{r['evals_per_s_core']:.3g} | {r['wall_per_sim_s']:.0f} | {r['commit']} |")
    OUT.with_suffix(".md").write_text("\n".join(lines) + "\n")
    figure(rows)


def figure(rows) -> None:
    """study/results/peer_pysph.png: wall time per simulated second and force evaluations
    per second per core, each code and scheme on 1 and 2 cores (the newest rows)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    newest = {}
    for r in rows:
        newest[(r["code"].split()[0], r["scheme"], r["cores"])] = r
    runs = sorted({(c, s) for c, s, _ in newest})
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    width = 0.38
    for ax, key, label in ((axes[0], "wall_per_sim_s", "wall s per simulated s"),
                           (axes[1], "evals_per_s_core", "force evaluations / s / core")):
        for k, cores in enumerate((1, 2)):
            vals = [newest.get((c, s, cores), {}).get(key, 0.0) for c, s in runs]
            ax.bar([i + (k - 0.5) * width for i in range(len(runs))], vals, width,
                   label=f"{cores} core{'s' if cores > 1 else ''}")
        ax.set_xticks(range(len(runs)))
        ax.set_xticklabels([f"{c}\n{s.split(',')[0]}" for c, s in runs], fontsize=7)
        ax.set_ylabel(label)
        ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend()
    fig.suptitle("2-D dam break, about 5 000 fluid particles: pulph beside PySPH", fontsize=10)
    fig.tight_layout()
    fig.savefig(OUT.with_suffix(".png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()

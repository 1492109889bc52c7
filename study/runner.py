"""Run standing-wave configurations under mpirun, summarise them, reuse what is done.

A :class:`Spec` names one run (scheme, h/dx, dx, Re, periods, length, ranks, steps).
:func:`execute` runs it as ``mpirun -n RANKS python -m pulph standing_wave ...`` (the
launcher is ``$PULPH_BENCH_LAUNCHER`` when set, e.g. ``srun``) into
``runs/bench/paper/<key>/`` (not in git) and writes its summary, with the commit that
produced it, to ``study/results/paper/runs/<key>.json`` (in git; small). A summary that
exists is reused unless ``force``; so is a longer run of the same configuration (a 5T
cell reads the first 5 periods of a 10T run). A run that goes unstable keeps its
diagnostics; its summary says when it stopped.
"""

from __future__ import annotations

import functools
import json
import logging
import math
import os
import re
import shlex
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from study.metrics import energy_error, peak_error, phase_error

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "study" / "results" / "paper"
SUMMARIES = RESULTS / "runs"
RUNS = ROOT / "runs" / "bench" / "paper"
G, H = 9.81, 1.0

log = logging.getLogger("study")

# wall seconds per particle-step on 2 ranks of this machine at h = 1.35dx (the Figure 3
# runs, session 6), scaled by (h/dx)^2 for the neighbour count; only for ETAs
# the CFL number every run of the study was made at (the ULPH default was 1.0 until
# session 7; passing it explicitly keeps the stored runs reproducible)
STUDY_CFL = {"ulph-esdt": 1.0, "ulph": 1.0, "delta-plus-sph": 1.5}
# and the integrator (ULPH's default became Stormer-Verlet at CFL 0.6 after the study)
STUDY_INTEGRATOR = "rk4"
COST_PER_PARTICLE_STEP = {"ulph-esdt": 2.8e-6, "ulph": 2.7e-6, "delta-plus-sph": 2.15e-6}
STEP_OVERHEAD = 1.5e-3  # s per step: exchanges, reductions, Python


@dataclass(frozen=True)
class Spec:
    """One standing-wave run. re = inf is inviscid; steps = 0 runs to ``periods``."""

    scheme: str
    h_dx: float
    dx: float
    re: float
    periods: float = 10.0
    length: float = 1.0
    ranks: int = 2
    steps: int = 0
    samples: int = 40
    cfl: float = 0.0  # 0 = the study's CFL of the scheme, STUDY_CFL (no mark in the key)

    @property
    def key(self) -> str:
        re = "inv" if math.isinf(self.re) else f"re{self.re:g}"
        run = f"{self.steps}steps" if self.steps else f"{self.periods:g}T"
        cfl = f"_cfl{self.cfl:g}" if self.cfl and self.cfl != STUDY_CFL[self.scheme] else ""
        return (f"{self.scheme}_h{self.h_dx:g}_dx{self.dx:g}_{re}_L{self.length:g}_{run}"
                f"_n{self.ranks}{cfl}")

    def args(self) -> list[str]:
        sets = {"scheme": self.scheme, "h_dx": self.h_dx, "dx": self.dx,
                "re": "inf" if math.isinf(self.re) else self.re, "periods": self.periods,
                "length": self.length, "samples": self.samples, "snapshots": 0}
        sets["cfl"] = self.cfl_used()  # explicit: the study does not follow the defaults
        out = ["standing_wave"]
        for k, v in sets.items():
            out += ["--set", f"{k}={v}"]
        out += ["--scheme", f"integrator={STUDY_INTEGRATOR}"]
        if self.steps:
            out += ["--steps", str(self.steps)]
        return out

    def cfl_used(self) -> float:
        return self.cfl or STUDY_CFL[self.scheme]

    def particles(self) -> int:
        return int(round(self.length / self.dx) * round(H / self.dx))

    def period(self) -> float:
        return wave_period()

    def n_steps(self) -> int:
        """Steps of the run, with the solver's own time step (c0 = 10 sqrt(gH) as the
        standing-wave case sets it)."""
        from pulph.physics.timestep import time_step

        nu = 0.0 if math.isinf(self.re) else H * math.sqrt(G * H) / self.re
        dt = time_step(self.cfl_used(), self.h_dx * self.dx,
                       10.0 * math.sqrt(G * H), nu, G)
        return self.steps or int(math.ceil(self.periods * self.period() / dt))

    def estimate_seconds(self) -> float:
        per = COST_PER_PARTICLE_STEP[self.scheme] * (self.h_dx / 1.35) ** 2
        per_step = per * self.particles() * 2 / self.ranks + STEP_OVERHEAD
        return self.n_steps() * per_step + 15.0  # + start-up


def wave_period() -> float:
    """Inviscid period T [s] of the standing wave (wavelength 1 m, depth H)."""
    k = 2.0 * math.pi
    return 2.0 * math.pi / math.sqrt(G * k * math.tanh(k * H))


def launcher() -> list[str]:
    """The MPI launcher: $PULPH_BENCH_LAUNCHER (e.g. "srun" in a job), else Open MPI's
    mpirun with --oversubscribe (3 ranks on a 2-core laptop)."""
    return shlex.split(os.environ.get("PULPH_BENCH_LAUNCHER", "mpirun --oversubscribe"))


def git_commit() -> str:
    """HEAD's short hash, with "+dirty" when tracked files differ from it."""
    try:
        head = subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       text=True).strip()
        dirty = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", "pulph", "cases"],
                               cwd=ROOT).returncode != 0
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def load_summary(spec: Spec, longer=()) -> dict | None:
    """The stored summary of ``spec``, or of a longer run of the same configuration
    (10 or 20 periods, or those of the specs ``longer``), trimmed to spec.periods; or
    None."""
    path = SUMMARIES / f"{spec.key}.json"
    if path.exists():
        return refresh(json.loads(path.read_text()))
    if spec.steps:
        return None
    for p in sorted({10.0, 20.0, *(o.periods for o in longer)}):
        if p > spec.periods:
            longer = SUMMARIES / f"{replace(spec, periods=p).key}.json"
            if longer.exists():
                return trim(json.loads(longer.read_text()), spec.periods)
    return None


def refresh(summary: dict) -> dict:
    """The summary with its error measures recomputed from its curves (so that stored runs
    follow the current definitions in metrics.py), and the Numba threads per rank from the
    run's log where the summary predates that field."""
    log_file = RUNS / summary["key"] / "stdout.txt"
    if "threads_per_rank" not in summary and log_file.exists():
        m = re.search(r"(\d+) Numba thread", log_file.read_text())
        summary["threads_per_rank"] = int(m.group(1)) if m else None
    c = summary.get("curves")
    if c and summary.get("status") == "ok":
        summary.update(_metrics({k: np.asarray(v) for k, v in c.items()}, summary["re"],
                                summary["spec"]["periods"]))
    return summary


def trim(summary: dict, periods: float) -> dict:
    """A summary's metrics recomputed over its first ``periods`` periods."""
    out = dict(summary)
    c = summary.get("curves")
    if not c or summary.get("stopped_t_T", math.inf) < periods:
        return out
    t_T = np.asarray(c["t_T"])
    # the samples fall on whole steps, not on whole periods: keep the one nearest to it
    keep = t_T <= periods + 0.6 * float(np.median(np.diff(t_T)))
    out.update(_metrics({k: np.asarray(v)[keep] for k, v in c.items()}, summary["re"],
                        periods))
    out["periods"] = periods
    out["from_longer_run"] = summary["key"]
    return out


def _reference(re: float, t_end: float):
    """Linear reference (t [s], Ek/E0, Em/E0, eta/A) to at least t_end (in whole periods,
    cached: every run of a Re shares one solve)."""
    return _reference_periods(float(re), int(math.ceil(t_end / wave_period())) + 1)


@functools.lru_cache(maxsize=16)
def _reference_periods(re: float, periods: int):
    from pulph.reference import linear_ivp

    k = 2.0 * math.pi
    nu = 0.0 if math.isinf(re) else H * math.sqrt(G * H) / re
    return linear_ivp(k, H, nu, 0.05 * H, periods * wave_period(), G)


def _metrics(curves: dict, re: float, periods: float) -> dict:
    """Errors of the curves (t_T, ek, em in E0) against the linear reference."""
    t_T = np.asarray(curves["t_T"])
    T = wave_period()
    rt, rek, rem, _ = _reference(re, (t_T[-1] + 1.0) * T)
    worst, rows = energy_error(t_T * T, np.asarray(curves["em"]), rt, rem, T, periods)
    ph = phase_error(t_T * T, np.asarray(curves["ek"]), rt, rek, T)
    pk = peak_error(t_T * T, np.asarray(curves["ek"]), rt, rek, T)
    return {"em_error": worst, "phase_error": ph, "peak_error": pk,
            "whole_periods": [{"t_T": round(float(a), 4), "Em_E0": round(float(b), 6),
                               "reference": round(float(c), 6)} for a, b, c in rows]}


def summarise(spec: Spec, out: Path, status: str, commit: str) -> dict:
    """The summary of a finished (or stopped) run folder."""
    from pulph.io.diagnostics import read_diagnostics

    d = read_diagnostics(out / "diagnostics.h5")
    cfg = json.loads(d["config"])
    t, em, ek, wall = d["time"], d["mechanical_energy"], d["kinetic_energy"], d["wall_time"]
    T = spec.period()
    steps = int(round(t[-1] / cfg["dt"]))
    s = {"key": spec.key, "spec": asdict(spec), "re": spec.re, "commit": commit,
         "status": status, "n_particles": int(d["n_particles"][-1]), "dt": cfg["dt"],
         "steps": steps, "wall_s": float(wall[-1]),
         "ms_per_step": 1e3 * float(wall[-1]) / max(steps, 1),
         "wall_per_period_s": float(wall[-1]) / max(t[-1] / T, 1e-12),
         "t_end_T": float(t[-1] / T)}
    if status != "ok":
        s["stopped_t_T"] = float(t[-1] / T)
    curves = {"t_T": np.round(t / T, 5), "ek": np.round(ek / em[0], 6),
              "em": np.round(em / em[0], 6)}
    if "elevation" in d:
        curves["eta"] = np.round(d["elevation"][:, 0] / (0.05 * H), 5)
    if not spec.steps:
        s.update(_metrics(curves, spec.re, spec.periods))
        s["curves"] = {k: v.tolist() for k, v in curves.items()}
    return s


def execute(spec: Spec, force: bool = False) -> dict:
    """Run ``spec`` unless its summary (or a longer run's) exists; return the summary."""
    if not force:
        have = load_summary(spec)
        if have is not None:
            return have
    out = RUNS / spec.key
    out.mkdir(parents=True, exist_ok=True)
    cmd = [*launcher(), "-n", str(spec.ranks), sys.executable, "-m", "pulph", *spec.args(),
           "--out", str(out), "--overwrite"]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    commit = git_commit()
    t0 = time.monotonic()
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    (out / "stdout.txt").write_text(res.stdout + res.stderr)
    if res.returncode not in (0, 3) or not (out / "diagnostics.h5").exists():
        last = (res.stderr.strip().splitlines() or ["no output"])[-1]
        s = {"key": spec.key, "spec": asdict(spec), "re": spec.re, "commit": commit,
             "status": f"failed (exit {res.returncode}): {last}"}
    else:
        status = "ok" if res.returncode == 0 else (res.stderr.strip().splitlines()
                                                   or ["unstable"])[-1]
        s = summarise(spec, out, status, commit)
        m = re.search(r"(\d+) Numba thread", res.stdout + res.stderr)
        s["threads_per_rank"] = int(m.group(1)) if m else None
    s["elapsed_s"] = round(time.monotonic() - t0, 1)
    SUMMARIES.mkdir(parents=True, exist_ok=True)
    tmp = SUMMARIES / f".{spec.key}.json.tmp"
    tmp.write_text(json.dumps(s, indent=None, separators=(",", ":")) + "\n")
    os.replace(tmp, SUMMARIES / f"{spec.key}.json")
    return s


def covered(spec: Spec, specs: list[Spec]) -> bool:
    """Whether a longer run of the same configuration is among ``specs`` (its summary
    will serve ``spec``)."""
    return not spec.steps and any(
        o.periods > spec.periods and replace(o, periods=spec.periods) == spec for o in specs)


def run_plan(specs: list[Spec], force: bool, budget_s: float) -> dict[str, dict]:
    """Execute specs in order, within ``budget_s`` of estimated new work (0 = no limit);
    log one progress line per run with its estimate and the plan's ETA. Returns the
    summaries by key (skipped runs absent)."""
    todo = [s for s in specs if (force or load_summary(s) is None) and not covered(s, specs)]
    n_cov = sum(1 for s in specs if covered(s, specs) and (force or load_summary(s) is None))
    est = {s.key: s.estimate_seconds() for s in todo}
    chosen, total = [], 0.0
    for s in todo:
        if budget_s and total + est[s.key] > budget_s:
            continue
        chosen.append(s)
        total += est[s.key]
    skipped = [s for s in todo if s not in chosen]
    log.info("%d runs: %d done before, %d read from a longer run of the plan, %d to run "
             "(estimated %.0f min), %d left out by the budget", len(specs),
             len(specs) - len(todo) - n_cov, n_cov, len(chosen), total / 60, len(skipped))
    for s in skipped:
        log.info("  left out (budget): %s, estimated %.0f min", s.key, est[s.key] / 60)
    out, left = {}, total
    for i, s in enumerate(specs):
        if s in skipped or (s not in chosen and load_summary(s, specs) is None):
            continue  # left out, or covered by a longer run that was left out
        if s not in chosen:  # done before, or read from a longer run
            out[s.key] = load_summary(s, specs)
            continue
        log.info("[%d/%d] running %s (estimated %.1f min; plan ETA %.0f min)", i + 1,
                 len(specs), s.key, est[s.key] / 60, left / 60)
        left -= est[s.key]
        r = out[s.key] = execute(s, force=True)
        err = r.get("em_error")
        log.info("[%d/%d] %s: %s, %.1f min, Em error %s", i + 1, len(specs), s.key,
                 r.get("status"), r.get("elapsed_s", 0) / 60,
                 "-" if err is None else f"{err:.4f}")
    return out

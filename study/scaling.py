"""Strong scaling here (1 -> 2 ranks, ranks against threads) and a model of the halo and
message volume for more ranks, checked against runs of 2, 3 and 4 ranks.

    python study/scaling.py [--strong] [--messages] [--repeats 3] [--steps 100]
    mpirun -n R python study/scaling.py --worker [--scheme S] [--steps N] [--opt ...]

``--strong`` times the standing wave at dx = H/100 (20 088 particles) with
study/step_timer.py on 1 rank, 2 ranks (one Numba thread each) and 1 rank with 2 threads,
alternating the three in every repeat; a row gives the median over the repeats of each
run's median step, and the efficiency T(1) / (2 T(2)).

``--messages`` runs the same scene for ``--steps`` steps on 2, 3 and 4 ranks
(oversubscribed beyond 2) with every call of the communicator counted (a proxy that
forwards to it): point-to-point messages and bytes of the halo exchanges (Sendrecv to a
neighbour, not to MPI.PROC_NULL), the migrations (Alltoallv to other ranks) and the
collectives, per rank and step. The model (docs/results.md, "Scaling"): with slabs along
x every rank has two faces (periodic x), and receives the rows within the halo radius R_h
of each, h = 2 lambda R_h, lambda = N / L_x the particles per metre of x; a step sends
W doubles per halo row in E exchanges (2 messages each), both fixed by the scheme and
measured at 2 ranks; so the bytes per rank and step are 8 W h at every rank count, while
the owned rows fall as N / P. Results: study/results/scaling.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from study.store import code_commit, merged  # noqa: E402

OUT = ROOT / "study" / "results" / "scaling"
SCENES = {  # name: step_timer's arguments (the case, KEY=VALUE, +scheme option)
    "ULPH-ESDT 1.35dx, RK4": ["standing_wave", "scheme=ulph-esdt", "h_dx=1.35"],
    "ULPH-ESDT 1.35dx, Verlet 0.7": ["standing_wave", "scheme=ulph-esdt", "h_dx=1.35",
                                     "cfl=0.7", "+integrator=verlet"],
    "delta-plus-SPH 2dx, RK4": ["standing_wave", "scheme=delta-plus-sph", "h_dx=2"],
}
ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
       "OMPI_MCA_rmaps_base_oversubscribe": "1"}


class Counted:
    """A communicator that counts what passes through it, and forwards every call."""

    def __init__(self, comm):
        self._comm = comm
        self.msgs = Counter()
        self.bytes = Counter()

    def __getattr__(self, name):
        return getattr(self._comm, name)

    def Sendrecv(self, sendbuf, dest, sendtag=0, recvbuf=None, source=0, recvtag=0):
        from mpi4py import MPI

        if dest != MPI.PROC_NULL:
            kind = "halo: counts" if sendbuf.nbytes == 8 and sendbuf.dtype.kind == "i" \
                else "halo: rows"
            self.msgs[kind] += 1
            self.bytes[kind] += sendbuf.nbytes
        return self._comm.Sendrecv(sendbuf, dest=dest, sendtag=sendtag, recvbuf=recvbuf,
                                   source=source, recvtag=recvtag)

    def Alltoallv(self, sendspec, recvspec):
        buf, (counts, _), _ = sendspec
        rank = self._comm.Get_rank()
        per = buf.nbytes // max(int(sum(counts)), 1) if len(buf) else 0
        others = [c for r, c in enumerate(counts) if r != rank and c > 0]
        self.msgs["migration"] += len(others)
        self.bytes["migration"] += per * int(sum(others))
        return self._comm.Alltoallv(sendspec, recvspec)

    def _collective(self, name, fn, *args, **kwargs):
        self.msgs[f"collective: {name}"] += 1
        return fn(*args, **kwargs)

    def Allreduce(self, *args, **kwargs):
        return self._collective("Allreduce", self._comm.Allreduce, *args, **kwargs)

    def allreduce(self, *args, **kwargs):
        return self._collective("allreduce", self._comm.allreduce, *args, **kwargs)

    def allgather(self, *args, **kwargs):
        return self._collective("allgather", self._comm.allgather, *args, **kwargs)

    def Alltoall(self, *args, **kwargs):
        return self._collective("Alltoall", self._comm.Alltoall, *args, **kwargs)

    def Barrier(self):
        return self._collective("Barrier", self._comm.Barrier)

    def bcast(self, *args, **kwargs):
        return self._collective("bcast", self._comm.bcast, *args, **kwargs)


def worker(a) -> None:
    """Count one run's messages (rank 0 prints one JSON line of every rank's counts)."""
    from mpi4py import MPI

    from pulph.case import build_case
    from pulph.simulation import Simulation
    from pulph.warmup import warm_up

    world = MPI.COMM_WORLD
    warm_up(world)
    args = SCENES[a.scene]
    sets = [x for x in args[1:] if not x.startswith("+")]
    opts = [x[1:] for x in args[1:] if x.startswith("+")]
    comm = Counted(world)
    sim = Simulation(build_case(args[0], [*sets, "snapshots=0"], opts), comm, None)
    for _ in range(10):
        sim.step()
    comm.msgs.clear()
    comm.bytes.clear()
    b0 = sim.builds
    for _ in range(a.steps):
        sim.step()
    halo = sim.nb.plan.n_recv
    mine = {"msgs": dict(comm.msgs), "bytes": dict(comm.bytes), "n_own": len(sim.ids),
            "halo_rows": halo, "builds": sim.builds - b0}
    every = world.gather(mine, root=0)
    if world.rank == 0:
        print(json.dumps({"scene": a.scene, "ranks": world.size, "steps": a.steps,
                          "n": sim.n_total, "length": float(sim.case.hi[0] - sim.case.lo[0]),
                          "halo_radius": sim.radius, "per_rank": every}), flush=True)


def run(cmd, env):
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{res.stderr[-2000:]}")
    return json.loads([ln for ln in res.stdout.splitlines() if ln.startswith("{")][-1])


def strong(a) -> list[dict]:
    """Interleaved 1-rank, 2-rank and 1-rank-2-thread runs of each scene."""
    rows = []
    layouts = {"1 rank": (1, 1), "2 ranks": (2, 1), "1 rank, 2 threads": (1, 2)}
    for scene, args in SCENES.items():
        got = {k: [] for k in layouts}
        for _ in range(a.repeats):
            for name, (ranks, threads) in layouts.items():
                env = dict(os.environ, **ENV, NUMBA_NUM_THREADS=str(threads))
                # Open MPI binds a rank to one core: a threaded rank must not be bound
                bind = ["--bind-to", "none"] if threads > 1 else []
                cmd = ["mpirun", *bind, "-n", str(ranks), sys.executable,
                       str(ROOT / "study" / "step_timer.py"), str(a.steps), *args]
                got[name].append(run(cmd, env)["median"])
        med = {k: statistics.median(v) for k, v in got.items()}
        rows.append({"kind": "strong", "scene": scene, "ms": med, "runs": got,
                     "efficiency": med["1 rank"] / (2.0 * med["2 ranks"]),
                     "commit": code_commit()})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def messages(a) -> list[dict]:
    """Counted runs on 2, 3 and 4 ranks, each scene."""
    rows = []
    env = dict(os.environ, **ENV, NUMBA_NUM_THREADS="1")
    for scene in SCENES:
        for ranks in (2, 3, 4):
            cmd = ["mpirun", "-n", str(ranks), sys.executable, __file__, "--worker",
                   "--scene", scene, "--steps", str(a.msg_steps)]
            row = run(cmd, env)
            row.update(kind="messages", commit=code_commit())
            rows.append(row)
            print(scene, ranks, "ranks done", flush=True)
    return rows


def per_step(row, key, kinds=None):
    """Rank-mean messages or bytes per step of the kinds (all when None)."""
    vals = []
    for r in row["per_rank"]:
        d = r[key]
        vals.append(sum(v for k, v in d.items() if kinds is None or k in kinds))
    return statistics.mean(vals) / row["steps"]


def tables(rows) -> list[str]:
    out = ["# Scaling (`python study/scaling.py`)", ""]
    strong_rows = [r for r in rows if r["kind"] == "strong"]
    if strong_rows:
        out += ["## Strong scaling here: the standing wave at H/100, 20 088 particles", "",
                "Median ms/step (median over the interleaved repeats of each run's median "
                "step of 100).", "",
                "| scene | 1 rank | 2 ranks | 1 rank, 2 threads | efficiency T1 / (2 T2) | "
                "2 ranks / (1 rank, 2 threads) | commit |", "|---|---|---|---|---|---|---|"]
        for r in strong_rows:
            m = r["ms"]
            out.append(f"| {r['scene']} | {m['1 rank']:.1f} | {m['2 ranks']:.1f} | "
                       f"{m['1 rank, 2 threads']:.1f} | {r['efficiency']:.2f} | "
                       f"{m['2 ranks'] / m['1 rank, 2 threads']:.2f} | {r['commit']} |")
        out.append("")
    msg_rows = [r for r in rows if r["kind"] == "messages"]
    if msg_rows:
        out += ["## Messages and bytes per rank and step, against the model", "",
                "Rank means. Halo rows: received per rank at the last step. Model: "
                "h = 2 (N / L_x) R_h halo rows; bytes = 8 W h with W, the doubles per halo "
                "row a step sends, taken from the 2-rank run of the scene.", "",
                "| scene | ranks | owned rows | halo rows | model h | halo messages | "
                "halo kB | model kB | migration kB | collectives | builds | commit |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for scene in dict.fromkeys(r["scene"] for r in msg_rows):
            mine = sorted([r for r in msg_rows if r["scene"] == scene],
                          key=lambda r: r["ranks"])
            ref = mine[0]
            ref_rows = statistics.mean(x["halo_rows"] for x in ref["per_rank"])
            w = per_step(ref, "bytes", {"halo: rows"}) / (8.0 * ref_rows)
            for r in mine:
                owned = statistics.mean(x["n_own"] for x in r["per_rank"])
                halo = statistics.mean(x["halo_rows"] for x in r["per_rank"])
                model_h = 2.0 * r["n"] / r["length"] * r["halo_radius"]
                coll = per_step(r, "msgs", {k for x in r["per_rank"] for k in x["msgs"]
                                            if k.startswith("collective")})
                builds = statistics.mean(x["builds"] for x in r["per_rank"])
                out.append(
                    f"| {scene} | {r['ranks']} | {owned:.0f} | {halo:.0f} | {model_h:.0f} | "
                    f"{per_step(r, 'msgs', {'halo: rows', 'halo: counts'}):.1f} | "
                    f"{per_step(r, 'bytes', {'halo: rows'}) / 1e3:.1f} | "
                    f"{8.0 * w * model_h / 1e3:.1f} | "
                    f"{per_step(r, 'bytes', {'migration'}) / 1e3:.2f} | {coll:.1f} | "
                    f"{builds / r['steps']:.2f} | {r['commit']} |")
        out.append("")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--scene", default=next(iter(SCENES)))
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--msg-steps", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--strong", action="store_true")
    ap.add_argument("--messages", action="store_true")
    ap.add_argument("--table", action="store_true", help="redraw the tables")
    a = ap.parse_args(argv)
    if a.worker:
        worker(a)
        return
    new = []
    if a.strong:
        new += strong(a)
    if a.messages:
        new += messages(a)
    rows = merged(OUT, new, lambda r: (r["kind"], r["scene"], r.get("ranks", 0),
                                       r["commit"]))
    OUT.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    OUT.with_suffix(".md").write_text("\n".join(tables(rows)))
    print("\n".join(tables(rows)))


if __name__ == "__main__":
    main()

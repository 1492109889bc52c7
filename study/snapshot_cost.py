"""What the snapshot digests cost: write time with and without, and the verification.

    mpirun -n 2 python study/snapshot_cost.py [--repeats 10] [--dx 0.01]

The standing wave (L = 2 m, ULPH-ESDT 1.35dx, as the main job) is built once; its initial
state is written ``--repeats`` times with the digests and as often without, alternating,
into a temporary folder; rank 0 then times ``verify_snapshot`` on one file. Medians.
Results: study/results/snapshot_cost.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from mpi4py import MPI

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pulph.case import build_case  # noqa: E402
from pulph.io.snapshot import verify_snapshot, write_snapshot  # noqa: E402
from pulph.outputs import Outputs  # noqa: E402
from pulph.simulation import Simulation  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--dx", type=float, default=0.01)
    a = ap.parse_args()
    comm = MPI.COMM_WORLD
    sim = Simulation(build_case("standing_wave", [f"dx={a.dx}", "scheme=ulph-esdt",
                                                  "h_dx=1.35"]), comm, None)
    tmp = comm.bcast(tempfile.mkdtemp() if comm.rank == 0 else None, root=0)
    times = {True: [], False: []}
    for r in range(2 * a.repeats):
        with_digest = r % 2 == 0
        comm.Barrier()
        t0 = time.perf_counter()
        write_snapshot(Path(tmp) / f"s{int(with_digest)}.h5", comm, Outputs.state_fields(sim),
                       Outputs.state_attrs(sim), with_digest=with_digest)
        times[with_digest].append(time.perf_counter() - t0)
    if comm.rank == 0:
        v = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            assert verify_snapshot(Path(tmp) / "s1.h5") is None
            v.append(time.perf_counter() - t0)
        w1, w0 = statistics.median(times[True]), statistics.median(times[False])
        data = {"particles": sim.n_total, "ranks": comm.size, "repeats": a.repeats,
                "write_with_s": w1, "write_without_s": w0, "verify_s": statistics.median(v)}
        out = ROOT / "study" / "results" / "snapshot_cost"
        out.with_suffix(".json").write_text(json.dumps(data, indent=1) + "\n")
        text = (f"Snapshot of {sim.n_total} particles on {comm.size} ranks, median of "
                f"{a.repeats}: written in {1e3 * w1:.1f} ms with the digests, "
                f"{1e3 * w0:.1f} ms without ({1e3 * (w1 - w0):+.1f} ms); verifying one "
                f"file (rank 0, before a resume) {1e3 * statistics.median(v):.1f} ms.\n")
        out.with_suffix(".md").write_text(text)
        sys.stdout.write(text)


if __name__ == "__main__":
    main()

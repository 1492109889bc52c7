"""The README's pictures of the flow, made with ``python -m pulph view`` (issue 18).

    python study/pictures.py [--ranks 2] [--force] [--only dam_break standing_wave]

Two runs of the paper's method (ULPH-ESDT at its defaults, h = 1.35dx) on ``--ranks``
ranks, into runs/pictures/ (not in git; reused unless ``--force``):

* ``dam_break``: the a x 2a column (a = 0.5 m) at dx = a/50 to t = 1.5 s, a snapshot
  every 0.05 s; pictures of the speed at t = 0.3 s (the surge), 0.6 s (the run-up on the
  far wall) and 1.2 s (the plunging jet back onto the flow), and a GIF of every
  second snapshot;
* ``standing_wave``: the paper's wave at dx = H/50, one wavelength, inviscid, to 1T, a
  snapshot every T/8; the vertical velocity v at t = 0, T/4 and T/2 (the water rises at
  the troughs and sinks at the crests, stands still at the largest elevation, T/4, and
  flows back; one colour scale for the three).

The pictures go to study/results/pictures/ (in git: each under 300 kB; the GIF as well,
when under 1 MB), drawn by pulph.view exactly as the command would draw them.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from study.runner import launcher  # noqa: E402

OUT = ROOT / "study" / "results" / "pictures"
RUNS = ROOT / "runs" / "pictures"
log = logging.getLogger("study")

# name -> (case arguments, (field, times [s] or periods), movie every k-th snapshot)
SCENES = {
    "dam_break": (["--set", "scheme=ulph-esdt", "--set", "h_dx=1.35", "--set", "dx=0.01",
                   "--set", "t_end=1.5", "--set", "snapshots=0.05"],
                  ("speed", (0.3, 0.6, 1.2)), 2),
    "standing_wave": (["--set", "scheme=ulph-esdt", "--set", "h_dx=1.35", "--set",
                       "dx=0.02", "--set", "length=1", "--set", "periods=1", "--set",
                       "snapshots=0.125"],
                      ("v", (0.0, 0.25, 0.5)), 0),
}
GIF_LIMIT = 1_000_000  # bytes: a larger GIF stays out of git (written to runs/ instead)


def run(name: str, ranks: int, force: bool) -> Path:
    """The run of scene ``name`` (made if missing or ``force``); its folder."""
    out = RUNS / name
    if (out / "diagnostics.h5").is_file() and any(out.glob("snapshot_*.h5")) and not force:
        log.info("%s: reusing %s", name, out)
        return out
    args, _, _ = SCENES[name]
    cmd = [*launcher(), "-n", str(ranks), sys.executable, "-m", "pulph", name, *args,
           "--out", str(out), "--overwrite", "--progress", "60"]
    log.info("%s: %s", name, " ".join(cmd))
    RUNS.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    subprocess.run(cmd, cwd=ROOT, env=env, check=True)
    return out


def pictures(name: str, run_dir: Path) -> list[Path]:
    """The scene's three pictures and its movie, drawn with pulph.view."""
    from pulph import view
    from pulph.io.snapshot import load_snapshot

    _, (field, when), every = SCENES[name]
    OUT.mkdir(parents=True, exist_ok=True)
    frames = view.snapshot_list(run_dir)
    period = None
    if name == "standing_wave":  # the times are in periods
        period = json.loads(load_snapshot(frames[0][0], names=())["attrs"]["config"])["period"]
    times = [t * period if period else t for t in when]
    # one colour scale for the three, as in the movie: the pictures compare
    chosen = view.pick(frames, times)
    snaps = [load_snapshot(p) for p, _, _ in chosen]
    spacing = view.spacing_of(json.loads(snaps[0]["attrs"]["config"]), snaps[0]["position"])
    clim = view.limits(field, [view.field_values(s, field, spacing) for s in snaps])
    written = []
    for k, t in enumerate(times):
        written += view.render(run_dir, field=field, times=(t,), clim=clim,
                               out=OUT / f"{name}_{field}_{k + 1}.png")
    if every:
        gif = view.movie(run_dir, RUNS / f"{name}_{field}.gif", field=field, every=every,
                         fps=6.0, dpi=64)
        if gif.stat().st_size < GIF_LIMIT:
            os.replace(gif, OUT / gif.name)
            gif = OUT / gif.name
        written.append(gif)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--force", action="store_true", help="run again even if runs exist")
    ap.add_argument("--only", nargs="*", default=list(SCENES), choices=list(SCENES))
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s",
                        datefmt="%H:%M:%S")
    for name in a.only:
        for path in pictures(name, run(name, a.ranks, a.force)):
            log.info("wrote %s (%.0f kB)", path, path.stat().st_size / 1e3)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Bad input ends every rank quickly, non-zero, with one line naming the problem."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MPIRUN = ["mpirun", "--oversubscribe", "-n"]


def run(args, ranks=None, timeout=30):
    cmd = [sys.executable, "-m", "pulph", *args]
    if ranks:
        cmd = [*MPIRUN, str(ranks), *cmd]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                          env=env)


@pytest.mark.parametrize(
    "args,ranks,needle",
    [
        (["nope"], None, "unknown case 'nope'; valid: dam_break, hydrostatic_tank, standing_wave"),
        (["standing_wave", "--set", "dxx=1"], None, "unknown parameter 'dxx'"),
        (["standing_wave", "--set", "dx=0"], None, "dx=0.0 is out of range"),
        (["standing_wave", "--set", "dx=-0.01"], 2, "out of range"),
        (["standing_wave", "--set", "dx=0.2", "--dry-run"], 3,
         "3 ranks is too many for this domain"),
        (["standing_wave", "--bogus"], None, "unrecognized arguments: --bogus"),
        (["standing_wave", "--scheme", "m_prim=0"], None,
         "unknown parameter 'm_prim'; valid: name,"),
        (["standing_wave", "--scheme", "vicinity_shift=up"], 2, "choose one of chi, tangent"),
        (["standing_wave", "--scheme", "cfl=0"], None, "cfl=0.0 is out of range"),
    ],
)
def test_bad_input_fails_fast_with_one_line(args, ranks, needle):
    res = run(args, ranks)
    assert res.returncode != 0
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("pulph: error")]
    assert len(lines) == 1, res.stderr
    assert needle in lines[0]


def test_list_and_dry_run():
    res = run(["--list"])
    assert res.returncode == 0 and "standing_wave" in res.stdout
    res = run(["standing_wave", "--set", "dx=0.05", "--dry-run"])
    assert res.returncode == 0, res.stderr
    assert "rank 0: x in [0.0000, 2.0000)" in res.stdout
    assert "exchange grad rho, du" in res.stdout


def test_an_exception_on_one_rank_ends_every_rank():
    res = run([str(ROOT / "tests" / "data" / "raises_on_rank1.py")], ranks=2, timeout=60)
    assert res.returncode != 0
    assert "deliberate failure on rank 1" in res.stderr


def test_plot_writes_a_png_of_a_run(tmp_path):
    out = tmp_path / "run"
    res = run(["standing_wave", "--set", "dx=0.05", "--set", "length=1", "--steps", "20",
               "--out", str(out)], timeout=120)
    assert res.returncode == 0, res.stderr
    res = run(["plot", str(out)])
    assert res.returncode == 0, res.stderr
    png = out / "history.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size < 300_000
    res = run(["plot", str(tmp_path / "missing")])
    assert res.returncode == 2 and "no diagnostics.h5" in res.stderr

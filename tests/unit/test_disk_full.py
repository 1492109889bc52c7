"""A full disk (issue 14, finding 5): the run stops with one line and exit status 5, leaves
no temporary file, and every file it wrote before stays valid. Needs root (a small tmpfs);
skipped with the reason elsewhere."""

import os
import subprocess

import pytest

from tests.unit.test_cli import run


@pytest.fixture(params=["200k", "600k", "900k"])
def small_disk(tmp_path, request):
    """A tmpfs of a few sizes: the disk fills at a different write each time (the first
    snapshot, the diagnostics, a later snapshot)."""
    mnt = tmp_path / "full"
    mnt.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={request.param}", "tmpfs",
                          str(mnt)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


@pytest.mark.parametrize("ranks", [None, 2])
def test_a_full_disk_is_one_line_and_leaves_valid_files(small_disk, ranks):
    import h5py

    out = small_disk / "run"
    res = run(["standing_wave", "--set", "dx=0.05", "--set", "length=1", "--set",
               "periods=2", "--set", "snapshots=0.1", "--out", str(out)], ranks=ranks,
              timeout=120)
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("pulph:")]
    assert res.returncode == 5 and len(lines) == 1, res.stderr
    assert "No space left on device" in lines[0] and "Traceback" not in res.stderr
    assert not list(out.glob("*.tmp"))
    for p in out.glob("*.h5"):
        with h5py.File(p, "r") as f:
            assert len(f.keys()) > 0


def test_the_space_check_names_what_is_needed(tmp_path):
    from pulph.io import check_space

    assert check_space(tmp_path / "a.h5", 1000) is None
    msg = check_space(tmp_path / "a.h5", 1 << 60)
    assert msg.startswith(f"cannot write {tmp_path / 'a.h5'}: No space left on device (it "
                          "needs about") and "kB are free" in msg


UNCHECKED = """import runpy, sys
import pulph.io.diagnostics as d, pulph.io.snapshot as s
s.check_space = d.check_space = lambda *a: None  # meet the full disk inside HDF5
sys.argv = ["pulph", *sys.argv[1:]]
runpy.run_module("pulph", run_name="__main__")
"""


def test_a_disk_that_fills_inside_hdf5_is_one_line_too(small_disk):
    """Without the space check the disk fills in the middle of an HDF5 write or at its
    close (which HDF5 1.10 cannot recover from): still exit 5, one line, no crash at exit,
    no temporary file."""
    import sys

    from tests.unit.test_cli import ROOT

    out = small_disk / "run"
    res = subprocess.run([sys.executable, "-c", UNCHECKED, "standing_wave", "--set",
                          "dx=0.05", "--set", "length=1", "--set", "periods=2", "--set",
                          "snapshots=0.1", "--out", str(out)], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("pulph:")]
    assert res.returncode == 5 and len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr and "Segmentation" not in res.stderr
    assert not list(out.glob("*.tmp"))

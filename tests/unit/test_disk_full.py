"""A full disk (issue 14, finding 5): the run stops with one line and exit status 5, leaves
no temporary file, and every file it wrote before stays valid. Needs root (a 600 kB tmpfs);
skipped with the reason elsewhere."""

import os
import subprocess

import pytest

from tests.unit.test_cli import run


@pytest.fixture
def small_disk(tmp_path):
    mnt = tmp_path / "full"
    mnt.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=600k", "tmpfs", str(mnt)],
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

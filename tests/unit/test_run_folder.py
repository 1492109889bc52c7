"""The output folder (issue 14, findings 1 and 2): nothing of an earlier run is deleted
before the command is validated, or at all without --overwrite; one run at a time holds a
folder; a bad --out is one line, exit 2."""

import json
import os
import socket

from tests.unit.test_cli import run

SMALL = ["standing_wave", "--set", "dx=0.05", "--set", "length=1", "--steps", "3"]


def _state(out):
    """name -> bytes of the run's files (the lock excluded)."""
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.name != ".pulph.lock"}


def _one_error_line(res):
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("pulph: error")]
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    return lines[0]


def test_an_earlier_run_is_kept_unless_overwrite(tmp_path):
    out = tmp_path / "run"
    assert run([*SMALL, "--out", str(out)], timeout=60).returncode == 0
    before = _state(out)
    assert "checkpoint.h5" not in before and "snapshot_00000.h5" in before
    line = _one_error_line(run([*SMALL, "--out", str(out)], timeout=60))
    assert f"--resume {out}" in line and "--overwrite" in line
    assert _state(out) == before
    # a command refused for another reason (too many ranks) touches nothing either
    bad = run(["standing_wave", "--set", "dx=0.2", "--out", str(out), "--overwrite"], ranks=3)
    assert "3 ranks is too many" in _one_error_line(bad) and _state(out) == before
    res = run([*SMALL, "--set", "eps=0.05", "--out", str(out), "--overwrite"], timeout=60)
    assert res.returncode == 0, res.stderr
    assert _state(out) != before and not (out / ".pulph.lock").exists()  # released


def test_a_folder_in_use_is_refused_and_a_dead_holder_taken_over(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    lock = out / ".pulph.lock"
    holder = {"host": socket.gethostname(), "pid": os.getpid(), "since": "now"}
    lock.write_text(json.dumps(holder))  # held by a live process (this test)
    line = _one_error_line(run([*SMALL, "--out", str(out)], timeout=60))
    assert f"in use by the run of pid {os.getpid()}" in line and str(lock) in line
    assert json.loads(lock.read_text()) == holder and not (out / "diagnostics.h5").exists()
    holder["pid"] = 2**22 + 12345  # beyond any pid here: a run that has ended
    lock.write_text(json.dumps(holder))
    res = run([*SMALL, "--out", str(out)], timeout=60)
    assert res.returncode == 0, res.stderr
    assert "taking over the lock" in res.stderr and not lock.exists()


def test_an_out_that_is_a_file_is_one_line(tmp_path):
    f = tmp_path / "plain"
    f.write_text("not a folder")
    assert "is a file, not a folder" in _one_error_line(run([*SMALL, "--out", str(f)]))
    assert f.read_text() == "not a folder"


def test_a_resume_without_diagnostics_says_so_and_keeps_the_normalisation(tmp_path):
    """Finding 4: the rows then start at the resume point, but Em/E0 is still by the E0
    of t = 0 (stored in the state and written into the new file)."""
    import h5py

    out = tmp_path / "run"
    base = ["standing_wave", "--set", "dx=0.05", "--set", "length=1", "--set", "periods=1",
            "--out", str(out)]
    assert run(base, timeout=60).returncode == 0
    with h5py.File(out / "diagnostics.h5") as f:
        e0 = float(f.attrs["E0"])
        assert e0 == f["kinetic_energy"][0] and e0 > 0
    (out / "diagnostics.h5").unlink()
    res = run(["--resume", str(out), "--set", "periods=2"], timeout=60)
    assert res.returncode == 0, res.stderr
    assert "diagnostics.h5 is missing: the history before t=" in res.stderr
    with h5py.File(out / "diagnostics.h5") as f:
        assert float(f.attrs["E0"]) == e0 and f["time"][0] > 0.5  # rows from the resume
        em_end = f["mechanical_energy"][-1] / e0
    table = [ln for ln in res.stdout.splitlines() if ln.strip().startswith("2.00")]
    assert len(table) == 1 and abs(float(table[0].split()[2]) - em_end) < 1e-4, res.stdout


def _states(out):
    return sorted(out.glob("snapshot_*.h5"))


def test_resume_skips_a_changed_damaged_or_truncated_state_and_says_which(tmp_path):
    """Finding 3: the newest state is checked against its digests before a resume; one
    that fails is named and the newest valid one is used; with none valid the resume is
    refused with the list of what it tried."""
    import h5py
    import numpy as np

    out = tmp_path / "run"
    base = ["standing_wave", "--set", "dx=0.05", "--set", "length=1", "--set", "periods=0.5",
            "--set", "snapshots=0.25", "--out", str(out)]
    assert run(base, timeout=60).returncode == 0
    snaps = _states(out)
    assert len(snaps) == 3
    with h5py.File(snaps[-1], "r+") as f:  # a plausible value, written through HDF5
        f["velocity"][5, 0] = 0.5
    res = run(["--resume", str(out), "--set", "periods=0.6"], timeout=60)
    assert res.returncode == 0, res.stderr
    assert f"skipped {snaps[-1]}: velocity rows" in res.stderr
    assert f"resumed from {snaps[-2]}" in res.stderr
    # damaged bytes in the middle of the newest file, then a truncated one
    newest = _states(out)[-1]
    raw = bytearray(newest.read_bytes())
    mid = len(raw) // 2
    raw[mid:mid + 256] = np.random.default_rng(1).integers(0, 256, 256, np.uint8).tobytes()
    newest.write_bytes(bytes(raw))
    for p in _states(out)[:-1]:
        p.write_bytes(p.read_bytes()[: 1000])  # every other state truncated
    res = run(["--resume", str(out), "--set", "periods=0.7"], timeout=60)
    line = [ln for ln in res.stderr.splitlines() if ln.startswith("pulph: error")]
    assert res.returncode == 2 and len(line) == 1, res.stderr
    assert "no valid state in" in line[0] and "cannot be opened" in line[0]


def test_two_runs_on_one_folder_the_second_is_refused(tmp_path):
    """A real concurrent run: while the first steps, the second names it and exits 2."""
    import subprocess
    import sys
    import time

    from tests.unit.test_cli import ROOT

    out = tmp_path / "run"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    first = subprocess.Popen([sys.executable, "-m", "pulph", "standing_wave", "--set",
                              "dx=0.05", "--set", "periods=500", "--out", str(out)],
                             cwd=ROOT, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while not (out / "snapshot_00001.h5").exists():
            assert first.poll() is None and time.monotonic() - t0 < 60
            time.sleep(0.2)
        line = _one_error_line(run([*SMALL, "--out", str(out), "--overwrite"], timeout=60))
        assert f"in use by the run of pid {first.pid}" in line
        assert first.poll() is None  # the first run goes on
    finally:
        first.terminate()
        first.communicate(timeout=60)
    assert (out / "checkpoint.h5").exists() and not (out / ".pulph.lock").exists()


def test_an_out_that_cannot_be_made_is_one_line():
    line = _one_error_line(run([*SMALL, "--out", "/proc/pulph-cannot-be-here"]))
    assert "cannot use /proc/pulph-cannot-be-here as the output folder" in line


def test_kill_9_of_one_rank_then_resume(tmp_path):
    """One rank killed outright (no handler runs): mpirun ends the job, every file left is
    readable, the dead run's lock is taken over and --resume finishes from the newest
    valid state with a consistent history."""
    import signal
    import subprocess
    import sys
    import time

    import h5py
    import numpy as np

    from tests.unit.test_cli import MPIRUN, ROOT

    out = tmp_path / "run"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    job = subprocess.Popen([*MPIRUN, "2", sys.executable, "-m", "pulph", "standing_wave",
                            "--set", "dx=0.05", "--set", "length=1", "--set", "periods=500",
                            "--set", "snapshots=0.25", "--out", str(out)], cwd=ROOT, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not (out / "snapshot_00003.h5").exists():
        assert job.poll() is None and time.monotonic() - t0 < 90
        time.sleep(0.2)
    ranks = subprocess.run(["pgrep", "-f", "-P", str(job.pid), "pulph"], capture_output=True,
                           text=True).stdout.split()
    assert len(ranks) == 2, ranks
    os.kill(int(ranks[1]), signal.SIGKILL)
    job.communicate(timeout=90)
    assert job.returncode != 0
    for p in out.glob("*.h5"):
        with h5py.File(p, "r"):
            pass
    res = run(["--resume", str(out), "--steps", "5"], timeout=90)
    assert res.returncode == 0, res.stderr
    assert "taking over the lock" in res.stderr and not (out / ".pulph.lock").exists()
    assert "history before" not in res.stderr, res.stderr
    with h5py.File(out / "diagnostics.h5") as f:
        gaps = np.diff(f["time"][()])
    # every sample is there: the diagnostics reach each state file before it is written,
    # so the resumed state never lies beyond the rows on disk (the last row may be closer)
    assert np.all(gaps > 0) and gaps.max() < 1.01 * np.median(gaps), gaps

"""The PBS templates (jobs/pbs_*.sh) outside PBS: the walltime arithmetic, and the
standing-wave job stopped by its own early SIGUSR1 with a checkpoint (exit 4), then
submitted again with the same OUT, which resumes the run."""

import os
import subprocess
from pathlib import Path

import h5py
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("text,seconds", [("01:02:03", 3723), ("1:30", 90), ("45", 45),
                                          ("100:00:00", 360000), ("00:08:09", 489)])
def test_walltime_seconds(text, seconds):
    res = subprocess.run(["bash", "-c", f"source jobs/pbs_signal.sh; walltime_seconds {text}"],
                         cwd=ROOT, capture_output=True, text=True, check=True)
    assert int(res.stdout) == seconds


def test_the_pbs_job_checkpoints_before_its_walltime_and_resumes(tmp_path):
    out = tmp_path / "wave"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               PBS_O_WORKDIR=str(ROOT), PBS_JOBID="1234.server", OUT=str(out), RANKS="2",
               MPIEXEC="mpirun --oversubscribe",
               # the compiled loops of the other tests (a cold cache takes minutes)
               NUMBA_CACHE_DIR=os.environ.get("NUMBA_CACHE_DIR",
                                              str(ROOT / "pulph" / "__pycache__")),
               PULPH_ARGS="--set dx=0.05 --set periods=500",
               # SIGUSR1 70 s before a 90 s walltime: about 20 s into the job, past the
               # start-up, so that the checkpoint is of some steps
               PULPH_WALLTIME="00:01:30", PULPH_SIGNAL_MARGIN="70")
    first = subprocess.run(["bash", "jobs/pbs_standing_wave.sh"], cwd=ROOT, env=env,
                           capture_output=True, text=True, timeout=120)
    assert first.returncode == 4, first.stdout + first.stderr
    assert "SIGUSR1 to" in first.stderr and "pulph: stopped by SIGUSR1" in first.stderr
    with h5py.File(out / "checkpoint.h5") as f:
        step1 = int(f.attrs["step"])
    second = subprocess.run(["bash", "jobs/pbs_standing_wave.sh"], cwd=ROOT, env=env,
                            capture_output=True, text=True, timeout=120)
    assert second.returncode == 4, second.stdout + second.stderr
    assert "resum" in second.stderr.lower()
    with h5py.File(out / "checkpoint.h5") as f:
        assert int(f.attrs["step"]) > step1  # it went on from the first job's state

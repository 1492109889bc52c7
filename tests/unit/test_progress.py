"""The progress line (pulph/progress.py): fraction done, time, rate and ETA, also after a
resume, where the steps before the checkpoint count for the fraction but not the rate."""

import io
import os
import re
import subprocess
import sys
from pathlib import Path

from pulph.progress import Progress, clock_text

ROOT = Path(__file__).resolve().parents[2]


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_clock_text():
    assert clock_text(0) == "0:00:00"
    assert clock_text(3723.4) == "1:02:03"
    assert clock_text(90061) == "1 d 1:01:01"
    assert clock_text(float("nan")) == "?" and clock_text(-1) == "?"


def test_a_resumed_run_counts_from_its_checkpoint(caplog):
    clock = Clock()
    p = Progress(first=559, last=1209, t_end=2.0, every=10.0, clock=clock, tty=False)
    clock.now += 2.0  # 10 steps in 2 s: 0.2 s a step
    assert p.update(569, 0.95) is None  # not due yet (every 10 s)
    clock.now += 8.5  # 10.5 s after the start, still at step 569 ... then step 610
    with caplog.at_level("INFO", logger="pulph"):
        text = p.update(610, 1.01)
    # 51 steps in 10.5 s of this invocation: 0.206 s a step, 599 steps left -> 123 s
    assert text.startswith("step 610/1209 (50.5 %)  t=1.01/2 s  206 ms/step  ETA 0:02:03")
    assert text in caplog.text
    clock.now += 5.0
    assert p.update(620, 1.02) is None  # the next line is 10 s after this one


def test_on_a_terminal_the_line_is_redrawn_in_place():
    clock, out = Clock(), io.StringIO()
    p = Progress(first=0, last=100, t_end=1.0, clock=clock, stream=out, tty=True)
    for step in range(1, 4):
        clock.now += 0.6
        p.update(step, step / 100)
    p.close()
    text = out.getvalue()
    assert text.count("\r") == 3 and text.endswith("\n") and text.count("\n") == 1
    assert "step 3/100 (3.0 %)" in text


def test_a_disabled_progress_is_silent():
    out = io.StringIO()
    p = Progress(first=0, last=10, t_end=1.0, enabled=False, stream=out, tty=True)
    assert p.update(5, 0.5) is None
    p.close()
    assert out.getvalue() == ""


def test_the_resumed_command_line_reports_the_whole_run(tmp_path):
    """Today's progress after --resume: the step of the whole run over its last step, and
    an ETA; the first line after the resume is past the checkpoint's step."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out = tmp_path / "run"

    def pulph(*args):
        return subprocess.run([sys.executable, "-m", "pulph", *args], cwd=ROOT, env=env,
                              capture_output=True, text=True, timeout=120)

    res = pulph("standing_wave", "--set", "dx=0.05", "--set", "length=1", "--set",
                "periods=1", "--out", str(out))
    assert res.returncode == 0, res.stderr
    done = int(re.search(r"finished (\d+) steps", res.stdout).group(1))
    res = pulph("--resume", str(out), "--set", "periods=2", "--progress", "0.05")
    assert res.returncode == 0, res.stderr
    total = int(re.search(r"finished (\d+) steps", res.stdout).group(1))
    lines = re.findall(r"step (\d+)/(\d+) \(([\d.]+) %\).* ETA (\d+:\d\d:\d\d)", res.stderr)
    assert lines, res.stderr
    for step, last, pct, _ in lines:
        assert done < int(step) <= int(last) == total
        assert abs(float(pct) - 100.0 * int(step) / total) < 0.051

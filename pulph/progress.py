"""The progress of a run: fraction done, simulated time, step rate and time left.

Rank 0 reports. In a log file or a batch job's output (stderr not a terminal) it is one
``logging`` line every ``every`` seconds of wall time; on a terminal it is one line
rewritten in place (a carriage return) twice a second, ended by a newline when the run
ends. No MPI here: the caller decides which rank reports.

The rate and the time left count only the steps of this invocation, from the step it
started at (a resumed run starts at its checkpoint's step), so a resume reports the
fraction of the whole run and a time left measured at its own speed.
"""

from __future__ import annotations

import logging
import math
import sys
import time

log = logging.getLogger("pulph")

TTY_EVERY = 0.5  # s of wall time between redraws of the terminal line


def clock_text(seconds: float) -> str:
    """``H:MM:SS`` (or ``D d H:MM:SS``) of a non-negative duration [s]; ``?`` if unknown."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    d, s = divmod(s, 86400)
    h, s = divmod(s, 3600)
    m, s = divmod(s, 60)
    return (f"{d} d " if d else "") + f"{h}:{m:02d}:{s:02d}"


class Progress:
    """Progress of the steps ``first`` .. ``last`` of a run that ends at ``t_end`` [s].

    first : the step this invocation starts at (0, or a checkpoint's step);
    last : the step it will stop at (the run's last step, or first + --steps);
    every : seconds of wall time between log lines (non-terminal);
    stream : where the terminal line goes (default sys.stderr); tty : whether it is a
    terminal (default: stream.isatty()); clock : a monotonic clock [s] (tests pass one).
    """

    def __init__(self, *, first: int, last: int, t_end: float, every: float = 10.0,
                 enabled: bool = True, stream=None, tty: bool | None = None,
                 clock=time.monotonic):
        self.first, self.last, self.t_end = int(first), max(int(last), int(first)), t_end
        self.every, self.enabled, self.clock = every, enabled, clock
        self.stream = sys.stderr if stream is None else stream
        if tty is None:
            tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.tty = tty and enabled
        self.start = clock()
        self.last_report = self.start
        self.drawn = False  # a terminal line is on screen without its newline

    def line(self, step: int, t: float) -> str:
        """The progress text at ``step`` (simulated time ``t`` [s])."""
        total = max(self.last, 1)
        done = step - self.first
        elapsed = self.clock() - self.start
        rate = elapsed / done if done > 0 else math.nan  # s of wall time per step
        left = (self.last - step) * rate
        return (f"step {step}/{self.last} ({100.0 * step / total:.1f} %)  "
                f"t={t:.4g}/{self.t_end:.4g} s  "
                + (f"{rate * 1e3:.3g} ms/step  " if done > 0 else "")
                + f"ETA {clock_text(left)}")

    def update(self, step: int, t: float) -> str | None:
        """After each step: report if due. Returns the text reported, or None."""
        if not self.enabled:
            return None
        now = self.clock()
        if now - self.last_report < (TTY_EVERY if self.tty else self.every):
            return None
        self.last_report = now
        text = self.line(step, t)
        if self.tty:
            self.stream.write("\r" + text.ljust(79))
            self.stream.flush()
            self.drawn = True
        else:
            log.info("%s", text)
        return text

    def close(self) -> None:
        """End the terminal line (so later output starts on a line of its own)."""
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False

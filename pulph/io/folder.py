"""The run folder: claimed by one run at a time, and never emptied behind the user's back.

:func:`claim` runs after the whole command is validated (the case built, the ranks
checked) and before anything is written. Rank 0 creates the folder if needed and takes an
exclusive lock (``.pulph.lock``, created with O_EXCL: host, pid and start time of the
holder); a folder that holds an earlier run's state is refused unless the run resumes it
or was told ``--overwrite``. Every rank gets the same verdict, as a ConfigError (exit 2).
"""

from __future__ import annotations

import datetime
import json
import logging
import os
import socket
from pathlib import Path

from pulph.config import ConfigError

log = logging.getLogger(__name__)

LOCK = ".pulph.lock"
# what a run writes: an earlier run's state is any of these
STATE_FILES = ("diagnostics.h5", "checkpoint.h5", "snapshots.xdmf")
STATE_GLOBS = ("snapshot_*.h5", "*.h5.tmp")


def earlier_state(out: Path) -> list[Path]:
    """The files of an earlier run in ``out`` (sorted)."""
    found = [out / n for n in STATE_FILES if (out / n).exists()]
    for g in STATE_GLOBS:
        found += out.glob(g)
    return sorted(set(found))


def _alive(pid: int) -> bool:
    """Whether process ``pid`` of this host still runs (a zombie does not: a rank whose
    mpirun died before reaping it)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # Linux: the state letter follows the parenthesised command name
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        return state != "Z"
    except (OSError, IndexError):
        return True


def _take_lock(out: Path) -> None:
    """Create the lock file or raise ConfigError naming its holder. A lock left by a
    process of this host that no longer exists is taken over (with a warning)."""
    path = out / LOCK
    me = {"host": socket.gethostname(), "pid": os.getpid(),
          "since": datetime.datetime.now().isoformat(timespec="seconds")}
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                holder = json.loads(path.read_text())
            except (OSError, ValueError):
                holder = {}
            if holder.get("host") == me["host"] and not _alive(int(holder.get("pid", -1))):
                log.warning("%s: taking over the lock of run pid %s, which has ended",
                            out, holder.get("pid"))
                path.unlink(missing_ok=True)
                continue
            raise ConfigError(
                f"{out} is in use by the run of pid {holder.get('pid', '?')} on "
                f"{holder.get('host', '?')} (since {holder.get('since', '?')}); wait for it, "
                f"or remove {path} if that run is gone") from None
        with os.fdopen(fd, "w") as f:
            json.dump(me, f)
        return
    raise ConfigError(f"could not take the lock {path}")


def claim(out: Path, comm, resume: bool = False, overwrite: bool = False) -> None:
    """Make ``out`` this run's folder. Collective; ConfigError on every rank if refused.

    resume : the run continues the state in ``out`` (it is kept). overwrite : an earlier
    run's state in ``out`` is deleted (after the lock is taken); without it, such a
    folder is refused with the two ways on.
    """
    msg = None
    if comm.Get_rank() == 0:
        locked = False
        try:
            if out.exists() and not out.is_dir():
                raise ConfigError(f"--out {out} is a file, not a folder")
            out.mkdir(parents=True, exist_ok=True)
            _take_lock(out)
            locked = True
            old = [] if resume else earlier_state(out)
            if old and not overwrite:
                names = ", ".join(p.name for p in old[:3]) + (", ..." if len(old) > 3 else "")
                raise ConfigError(f"{out} holds an earlier run ({len(old)} files: {names}); "
                                  f"continue it with --resume {out}, or replace it with "
                                  "--overwrite")
            if old:
                log.warning("%s: --overwrite removes %d files of an earlier run", out,
                            len(old))
                for p in old:
                    p.unlink()
        except ConfigError as e:
            msg = str(e)
        except OSError as e:
            msg = f"cannot use {out} as the output folder: {e.strerror or e}"
        if msg and locked:
            (out / LOCK).unlink(missing_ok=True)
    msg = comm.bcast(msg, root=0)
    if msg:
        raise ConfigError(msg)


def release(out: Path, comm) -> None:
    """Give the folder up: rank 0 removes the lock it holds. Not collective (it runs on the
    way out of a failing rank too); a lock left by a killed run is taken over by the next
    run on the same host."""
    if comm.Get_rank() == 0:
        path = out / LOCK
        try:
            if json.loads(path.read_text()).get("pid") == os.getpid():
                path.unlink()
        except (OSError, ValueError):
            pass

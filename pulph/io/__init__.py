"""All HDF5 lives here: diagnostics, snapshots, XDMF sidecars."""

from __future__ import annotations

import contextlib
from pathlib import Path


class OutputError(RuntimeError):
    """An output file could not be written (disk full, permissions); the message is one
    line naming the file. The files written before are kept valid."""


@contextlib.contextmanager
def writing(path: Path, tmp: Path):
    """Turn an OSError while writing ``tmp`` (to be renamed to ``path``) into an
    OutputError, removing the partial ``tmp``."""
    try:
        yield
    except OSError as e:
        with contextlib.suppress(OSError):
            tmp.unlink()
        reason = e.strerror or str(e).split(",")[0] or type(e).__name__
        raise OutputError(f"cannot write {path}: {reason}") from None

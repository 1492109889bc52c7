"""All HDF5 lives here: diagnostics, snapshots, XDMF sidecars."""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path

# HDF5 (1.10) cannot recover from a metadata flush that failed while closing a file (a
# disk that filled at that moment): any later close of that file, also HDF5's own at
# exit, crashes the process. An output failure of that kind sets this flag, and the entry
# point then ends without HDF5's exit handlers (pulph/__main__.py).
HDF5_LEFT_BROKEN = False
_UNCLOSABLE = []  # such files, kept referenced: their deallocation would crash too
# what a file needs beyond its data: HDF5 metadata, attributes, the digests [bytes]
OVERHEAD_BYTES = 64 * 1024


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


def check_space(path: Path, data_bytes: int) -> str | None:
    """The reason a file of about ``data_bytes`` cannot be written next to ``path``, or
    None. Checked before a write, so that a full disk is met between files and never in
    the middle of one (where HDF5 may not recover): needs the data, 5 % and
    OVERHEAD_BYTES free for an unprivileged writer."""
    try:
        st = os.statvfs(Path(path).parent)
    except OSError:
        return None  # the write itself will say what is wrong
    free = st.f_bavail * st.f_frsize
    need = int(1.05 * data_bytes) + OVERHEAD_BYTES
    if free < need:
        return (f"cannot write {path}: {os.strerror(errno.ENOSPC)} (it needs about "
                f"{need / 1024:.0f} kB, {free / 1024:.0f} kB are free)")
    return None


@contextlib.contextmanager
def h5_file(path: Path, mode: str, **kwargs):
    """``h5py.File`` whose failed close (a disk that filled at the metadata flush) raises
    OSError like a failed write, and leaves the broken file alone from then on."""
    import h5py

    global HDF5_LEFT_BROKEN
    if HDF5_LEFT_BROKEN:  # after such a failure any HDF5 call may crash: write nothing more
        raise OSError("an earlier write failed inside HDF5")
    f = h5py.File(path, mode, **kwargs)
    try:
        yield f
    finally:
        try:
            f.close()
        except RuntimeError as e:
            HDF5_LEFT_BROKEN = True
            _UNCLOSABLE.append(f)
            raise OSError(str(e).split(",")[0]) from None

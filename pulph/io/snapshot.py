"""Collective particle snapshots with parallel HDF5, and their reader.

Each snapshot file holds global datasets of shape (N_total, ...), written at each
rank's offset (an exscan of counts), so a reader never needs the rank count:

=========  ============  =====  ===========================================
id         int64[N]      -      global lattice index of the particle
position   float64[N,d]  m      x, y (and z in 3-D: d = 2 or 3)
velocity   float64[N,d]  m/s    u, v (and w)
density    float64[N]    kg/m3  rho
mass       float64[N]    kg/m   particle mass per metre of span (fixed unless the
                                ULPH mass flux is on); in 3-D kg
pressure   float64[N]    Pa     p = c0^2 (rho - rho0)
class      int8[N]       -      0 inner, 1 free-surface vicinity, 2 free surface
rates      float64[N,k]  mixed  only with the Stormer-Verlet integrator: the rates it
                                carries to the next step, k = d + 2 (shifting velocity
                                du, dv[, dw] [m/s], drho/dt [kg/m3/s], dm/dt [kg/m/s])
=========  ============  =====  ===========================================

Root attributes: ``time`` [s], ``step``, ``config`` (JSON). Files are written under a
temporary name and renamed by rank 0 after the collective close, so a snapshot is
either complete or absent.

Integrity: each dataset carries ``digest_rows`` (int64[writers + 1], the row offsets of
the writing ranks) and ``digests`` (one BLAKE2b-128 hex digest of each writer's rows, in
C order), so :func:`verify_snapshot` finds a changed or damaged row block with any rank
count reading it, also a value overwritten through HDF5 itself.

Collective: every rank calls every function here in the same order, also a rank
that owns no particle; such a rank makes an empty selection (h5py issue #965).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import h5py
import numpy as np

from pulph.io import OutputError, check_space, h5_file, writing

FIELDS = {
    "id": ("1", "global lattice index"),
    "position": ("m", "particle position (x, y[, z])"),
    "velocity": ("m/s", "particle velocity (u, v[, w])"),
    "density": ("kg/m^3", "density"),
    "mass": ("kg/m", "particle mass per metre of span (kg in 3-D)"),
    "pressure": ("Pa", "pressure c0^2 (rho - rho0)"),
    "class": ("1", "0 inner, 1 free-surface vicinity, 2 free surface"),
}
# written when given, read and verified when present (an integrator's carried rates)
OPTIONAL = {
    "rates": ("mixed", "carried rates: du, dv[, dw] [m/s], drho/dt [kg/m^3/s], "
              "dm/dt [kg/m/s]"),
}


def _names(present) -> dict:
    """FIELDS and the OPTIONAL ones in ``present`` (a dict or an h5py file)."""
    return {**FIELDS, **{k: v for k, v in OPTIONAL.items() if k in present}}


def digest(rows: np.ndarray) -> str:
    """BLAKE2b-128 hex digest of an array's bytes in C order."""
    return hashlib.blake2b(np.ascontiguousarray(rows).tobytes(), digest_size=16).hexdigest()


def _write_global(f, name, local, offset, total, unit, desc, comm, rows=None):
    """Create dataset ``name`` and write this rank's rows. Collective.

    rows : int64[writers + 1], the writers' row offsets, to store the digests with (None:
    no digests)."""
    tail = local.shape[1:]
    dset = f.create_dataset(name, shape=(total, *tail), dtype=local.dtype)
    dset.attrs["unit"] = unit
    dset.attrs["description"] = desc
    if rows is not None:  # attributes are collective metadata: every rank sets the same
        dset.attrs["digest_rows"] = rows
        dset.attrs["digests"] = comm.allgather(digest(local))
    n = local.shape[0]
    xfer = h5py.h5p.create(h5py.h5p.DATASET_XFER)
    if f.driver == "mpio":
        xfer.set_dxpl_mpio(h5py.h5fd.MPIO_COLLECTIVE)
    fspace = dset.id.get_space()
    buf = np.ascontiguousarray(local if n else np.zeros((1, *tail), local.dtype))
    mspace = h5py.h5s.create_simple(buf.shape)
    if n and total:
        fspace.select_hyperslab((offset,) + (0,) * len(tail), (n, *tail))
    else:
        fspace.select_none()
        mspace.select_none()
    if total:
        dset.id.write(mspace, fspace, buf, dxpl=xfer)


def write_snapshot(path, comm, fields: dict, attrs: dict, with_digest: bool = True) -> None:
    """Write one snapshot collectively. Collective.

    Parameters
    ----------
    path : final file name; comm : MPI communicator.
    fields : name -> local array (rows = owned particles), names from ``FIELDS`` (all)
    and ``OPTIONAL`` (any); every rank gives the same names.
    attrs : root attributes (time, step, config...).
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    n = len(fields["id"])
    counts = comm.allgather(n)  # the writers' rows, once for every dataset
    offset, total = sum(counts[:comm.Get_rank()]), sum(counts)
    rows = (np.concatenate([[0], np.cumsum(counts)]).astype(np.int64) if with_digest
            else None)
    row_bytes = sum(np.asarray(fields[k]).itemsize * int(np.prod(np.shape(fields[k])[1:]))
                    for k in _names(fields))
    space = comm.bcast(check_space(path, total * row_bytes + len(str(attrs)))
                       if comm.Get_rank() == 0 else None, root=0)
    if space:
        raise OutputError(space)
    err = None
    try:
        with h5_file(tmp, "w", driver="mpio", comm=comm) as f:
            for k, v in attrs.items():
                f.attrs[k] = v
            for name, (unit, desc) in _names(fields).items():
                _write_global(f, name, np.asarray(fields[name]), offset, total, unit, desc,
                              comm, rows)
    except OSError as e:  # a full disk shows on every rank of a collective write
        err = e.strerror or str(e).split(",")[0]
    errs = [e for e in comm.allgather(err) if e]
    verdict = None
    if comm.Get_rank() == 0:  # rename (or remove the partial file) and tell every rank
        try:
            with writing(path, tmp):
                if errs:
                    raise OSError(errs[0])
                os.replace(tmp, path)
        except OutputError as e:
            verdict = str(e)
    verdict = comm.bcast(verdict, root=0)
    if verdict:
        raise OutputError(verdict)


def read_snapshot(path, comm) -> dict:
    """Read a snapshot; each rank gets a contiguous, even share of rows. Collective.

    Works for any number of ranks, whatever wrote the file. Returns name -> array and
    ``attrs`` -> dict.
    """
    with h5py.File(path, "r", driver="mpio", comm=comm) as f:
        total = f["id"].shape[0]
        size, rank = comm.Get_size(), comm.Get_rank()
        lo = total * rank // size
        hi = total * (rank + 1) // size
        out = {name: f[name][lo:hi] for name in _names(f)}
        out["attrs"] = dict(f.attrs)
    return out


def load_snapshot(path, names=None) -> dict:
    """Read a whole snapshot on one process (no MPI): name -> array for ``names`` (default
    every field the file holds) and ``attrs`` -> dict of the root attributes (``time``
    [s], ``step``, ``config`` JSON). For post-processing (pulph/view.py, pulph/api.py)."""
    with h5py.File(path, "r") as f:
        want = _names(f) if names is None else names
        out = {name: f[name][()] for name in want}
        out["attrs"] = dict(f.attrs)
    return out


def verify_snapshot(path) -> str | None:
    """None if the file at ``path`` opens and every row block matches its digest, else one
    line saying what is wrong. Local (no MPI): rank 0 checks before a resume. A file
    written without digests is only checked for being readable."""
    try:
        with h5py.File(path, "r") as f:
            for name in _names(f):
                if name not in f:
                    return f"{path} has no dataset {name}"
                data = f[name][()]
                rows, digs = f[name].attrs.get("digest_rows"), f[name].attrs.get("digests")
                if rows is None or digs is None:
                    continue
                for k, want in enumerate(digs):
                    a, b = int(rows[k]), int(rows[k + 1])
                    if digest(data[a:b]) != (want.decode() if isinstance(want, bytes)
                                             else str(want)):
                        return (f"{path}: {name} rows {a}-{b - 1} do not match their digest "
                                "(the file was changed or damaged)")
    except (OSError, KeyError, ValueError) as e:
        return f"{path} cannot be read ({e})"
    return None

"""The box and its sides: the dimension, stated once, and what each side of the box is.

Each side is ``periodic`` (in pairs: both sides of an axis or neither), a ``slip`` or
``noslip`` mirror wall, or ``open`` (nothing there: a free surface may face it). The
slabs cut x; a periodic y axis is made of images on each rank (pulph/neighbourhood.py).
Solids inside the box (pulph/solids.py) add walls of any orientation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pulph import solids as solid_walls
from pulph.config import ConfigError

DIM = 2  # spatial dimension of every array and loop (positions are float64[n, DIM])
# side name -> (axis, 0 for the low end or 1 for the high end)
SIDES = {"left": (0, 0), "right": (0, 1), "bottom": (1, 0), "top": (1, 1)}
KINDS = ("periodic", "slip", "noslip", "open")


@dataclass(frozen=True)
class Box:
    """lo, hi : corners [m], tuples of DIM; sides : side name -> one of KINDS; solids :
    pulph.solids.Solid polygons inside the box."""

    lo: tuple
    hi: tuple
    sides: dict
    solids: tuple = ()

    def validate(self) -> None:
        """Raise ConfigError for an unknown side kind or an unpaired periodic side."""
        for side in SIDES:
            kind = self.sides.get(side)
            if kind not in KINDS:
                raise ConfigError(f"boundary {side}={kind!r}; valid: " + ", ".join(KINDS))
        for axis in range(DIM):
            a, b = (s for s, (ax, _) in SIDES.items() if ax == axis)
            if (self.sides[a] == "periodic") != (self.sides[b] == "periodic"):
                raise ConfigError(f"boundaries {a} and {b} must both be periodic or neither")
        for axis in range(DIM):
            if not self.hi[axis] > self.lo[axis]:
                raise ConfigError(f"the box has no extent along axis {axis}")
        if self.solids:
            solid_walls.validate(self.solids, self.lo, self.hi)

    def periodic(self, axis: int) -> bool:
        return any(self.sides[s] == "periodic" for s, (ax, _) in SIDES.items() if ax == axis)

    def length(self, axis: int) -> float:
        return float(self.hi[axis] - self.lo[axis])

    def walls(self) -> list[tuple[int, float, bool]]:
        """(axis, wall coordinate [m], no_slip) of every mirror wall, in side order."""
        out = []
        for side, (axis, end) in SIDES.items():
            if self.sides[side] in ("slip", "noslip"):
                out.append((axis, float((self.lo, self.hi)[end][axis]),
                            self.sides[side] == "noslip"))
        return out

    def has_open_side(self) -> bool:
        return any(k == "open" for k in self.sides.values())


def wrap_periodic(coord: np.ndarray, lo: float, length: float) -> None:
    """Wrap a coordinate column into [lo, lo + length) in place (a periodic axis)."""
    coord -= length * np.floor((coord - lo) / length)
    coord[coord >= lo + length] -= length  # floor can leave coord == hi after round-off


def crossed_walls(box: Box, pos: np.ndarray) -> tuple[np.ndarray, list]:
    """Rows of ``pos`` float64[n, DIM] [m] beyond a wall side of ``box`` or inside one of its
    solids (the fluid crossed a wall), and for each such row the side's name ("solid k"
    for the k-th solid)."""
    rows, names = [], []
    if box.solids:
        k = solid_walls.inside(box.solids, pos)
        hit = np.flatnonzero(k >= 0)
        rows.append(hit)
        names += [f"solid {int(j)}" for j in k[hit]]
    for side, (axis, end) in SIDES.items():
        if box.sides[side] not in ("slip", "noslip"):
            continue
        w = (box.lo, box.hi)[end][axis]
        out = np.flatnonzero(pos[:, axis] > w if end else pos[:, axis] < w)
        rows.append(out)
        names += [side] * len(out)
    if not rows:
        return np.zeros(0, np.int64), []
    return np.concatenate(rows), names

"""Fixed wall particles ("dummy" walls): where they sit and how they reflect velocity.

docs/method.md §6.2. A wall is a layer of particles on a square lattice of spacing ~dx
behind the wall plane, thick enough (``layers`` rows) that a fluid particle at the wall
sees a full kernel support. The particles never move; their density and velocity are
set at every stage from the fluid near them (pulph/physics/dummy.py). Each carries the
2x2 matrix S (rows xx, xy, yy) that makes its velocity from the fluid's, u_w = S u_f:

    free slip, flat wall with normal along axis a : S = I - 2 e_a e_a  (normal part reversed)
    no slip, or a corner block                    : S = -I

Box sides only, for now: each ``slip`` or ``noslip`` side gets a wall; the bottom and top
walls extend over the corners where a side wall meets them. Wall ids start at WALL_ID0,
beyond any fluid id, so a row is a wall row exactly when its id is >= WALL_ID0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pulph.geometry import Box

WALL_ID0 = 1 << 40


@dataclass(frozen=True)
class WallParticles:
    """pos float64[m, 2] [m]; mass float64[m] [kg/m] (rho0 times the lattice cell);
    refl float64[m, 3], the velocity matrix S (xx, xy, yy); ids int64[m] (>= WALL_ID0)."""

    pos: np.ndarray
    mass: np.ndarray
    refl: np.ndarray
    ids: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)


def wall_layers(h: float, dx: float) -> int:
    """Rows of wall particles that give a particle at the wall plane a full support of
    radius 2h [m] (the outermost row at most dx/2 inside 2h)."""
    return int(math.ceil(2.0 * h / dx - 1e-9))


def _centres(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def box_walls(box: Box, dx: float, layers: int, rho0: float) -> WallParticles:
    """The wall particles of every ``slip``/``noslip`` side of ``box`` (spacing ~dx [m],
    ``layers`` rows deep, mass rho0 dx_t dx_n [kg/m])."""
    kinds = box.sides
    nx = max(1, int(round(box.length(0) / dx)))
    ny = max(1, int(round(box.length(1) / dx)))
    ax, ay = box.length(0) / nx, box.length(1) / ny
    walled = {s: kinds[s] in ("slip", "noslip") for s in kinds}
    depth_x = (np.arange(layers) + 0.5) * ax  # rows behind a side wall
    depth_y = (np.arange(layers) + 0.5) * ay
    pos, refl, mass = [], [], []

    def add(x, y, s, cell):
        xx, yy = np.meshgrid(x, y, indexing="ij")
        pos.append(np.column_stack([xx.ravel(), yy.ravel()]))
        refl.append(np.tile(s, (xx.size, 1)))
        mass.append(np.full(xx.size, rho0 * cell))

    minus_i = np.array([-1.0, 0.0, -1.0])
    # side walls (left, right): along y over the box's rows only
    for side, x in (("left", box.lo[0] - depth_x), ("right", box.hi[0] + depth_x)):
        if walled[side]:
            s = minus_i if kinds[side] == "noslip" else np.array([-1.0, 0.0, 1.0])
            add(x, _centres(box.lo[1], box.hi[1], ny), s, ax * ay)
    # bottom and top walls: along x, and over a corner where a side wall meets them
    for side, y in (("bottom", box.lo[1] - depth_y), ("top", box.hi[1] + depth_y)):
        if not walled[side]:
            continue
        s = minus_i if kinds[side] == "noslip" else np.array([1.0, 0.0, -1.0])
        add(_centres(box.lo[0], box.hi[0], nx), y, s, ax * ay)
        for corner, x in (("left", box.lo[0] - depth_x), ("right", box.hi[0] + depth_x)):
            if walled[corner]:
                add(x, y, minus_i, ax * ay)
    if not pos:
        empty = np.zeros((0, 2))
        return WallParticles(empty, np.zeros(0), np.zeros((0, 3)), np.zeros(0, np.int64))
    p = np.concatenate(pos)
    return WallParticles(p, np.concatenate(mass), np.concatenate(refl),
                         WALL_ID0 + np.arange(len(p), dtype=np.int64))

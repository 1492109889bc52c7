"""Solids inside the box: polygons whose edges are mirror walls (docs/method.md §6).

A :class:`Solid` is a convex polygon in the box with the fluid outside it: an obstacle on
the floor, a ramp that makes the bottom slope, a block anywhere. Its edges that lie on a
box side are *covered* (that side's mirror does not reflect the fluid across the covered
part, which is solid behind the polygon); every other edge is a wall. Each wall is a
:class:`Mirror`: an edge from a to b, unit tangent t, unit normal n into the fluid, reflects
the rows with 0 <= (r - a) . n < radius and 0 <= (r - a) . t <= |b - a| by r -> S r + c,
S = I - 2 n n^T, c = 2 (a . n) n.

Behind a convex corner of a solid the strips behind its two edges overlap. A ghost
therefore counts only where its edge is the nearest wall edge (of all solids), with its
mass ramped across the boundary between two edges' cells (:func:`cell_weight`): the solid
is cut into the cells of its edges, and each point of it is the image of one fluid point.
The fluid beyond a corner sees the corner filled by the edges' ghosts; having no image of
its own there, it feels the corner spring (physics/wallforce.py ``corner_repulsion``). A
concave vertex inside the box would need a point mirror and is not supported (build such a shape of
convex solids that do not touch). Where a solid meets a box side, the side mirrors the
solid's ghosts on the other side of it, as it mirrors its own neighbours' ghosts at the
box's corners; the ones that land back inside the box are dropped.

The lattice points of the initial state inside a solid or closer than dx/2 to one of its
walls are not fluid (Case.columns), so no particle starts closer than dx to its image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pulph.config import ConfigError

TOL = 1e-9  # relative to the box size: a vertex this close to a side lies on it


@dataclass(frozen=True)
class Solid:
    """vertices : ((x, y), ...) [m] of a convex polygon, in either order; kind : "slip" or
    "noslip", the condition on all its walls."""

    vertices: tuple
    kind: str = "slip"

    def ccw(self) -> np.ndarray:
        """The vertices float64[m, 2] [m], counter-clockwise (the solid on the left of each
        edge, the fluid on its right)."""
        v = np.asarray(self.vertices, dtype=np.float64)
        x, y = v[:, 0], v[:, 1]
        area2 = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        return v if area2 > 0 else v[::-1].copy()


@dataclass(frozen=True)
class Mirror:
    """One wall of a solid, an edge from ``a`` with unit tangent ``t``, unit normal ``n``
    into the fluid and ``length`` [m], as the reflection r -> S r + c (module docstring).
    ``solid`` indexes the solid it belongs to."""

    S: np.ndarray  # float64[2, 2]
    c: np.ndarray  # float64[2] [m]
    no_slip: bool
    a: np.ndarray
    t: np.ndarray
    n: np.ndarray
    length: float
    solid: int

    def reach(self, pos: np.ndarray, radius: float) -> np.ndarray:
        """bool[m]: the rows of ``pos`` float64[m, 2] [m] this mirror reflects, those within
        ``radius`` [m] of its wall on the fluid side."""
        r = pos - self.a
        d = r @ self.n
        s = r @ self.t
        return (d >= 0.0) & (d < radius) & (s >= 0.0) & (s <= self.length)

    def toward(self, pos: np.ndarray):
        """Rows of ``pos`` float64[m, 2] [m] on the fluid side of the edge's line: (their
        indices int64[k], distance [m] float64[k] to the nearest point of the edge, unit
        vector toward it float64[k, 2]); beyond an end of the edge that point is the end,
        so a row beyond an obstacle's corner is limited toward the corner."""
        r = pos - self.a
        rows = np.flatnonzero(r @ self.n >= 0.0)
        r = r[rows]
        s = np.clip(r @ self.t, 0.0, self.length)
        v = s[:, None] * self.t - r
        d = np.hypot(v[:, 0], v[:, 1])
        return rows, d, v / np.maximum(d, 1e-300)[:, None]

    def distance(self, pos: np.ndarray) -> np.ndarray:
        """float64[m]: the distance [m] of rows ``pos`` to the edge (a segment)."""
        r = pos - self.a
        s = np.clip(r @ self.t, 0.0, self.length)
        return np.hypot(r[:, 0] - s * self.t[0], r[:, 1] - s * self.t[1])

    def apply(self, pos: np.ndarray) -> np.ndarray:
        """Mirrored positions S r + c of rows ``pos`` float64[m, 2] [m]."""
        return pos @ self.S + self.c  # S is symmetric


def validate(solids, lo, hi) -> None:
    """Raise ConfigError for a solid that is not a polygon inside the box [lo, hi]."""
    scale = max(hi[0] - lo[0], hi[1] - lo[1])
    for k, s in enumerate(solids):
        if s.kind not in ("slip", "noslip"):
            raise ConfigError(f"solid {k}: kind={s.kind!r}; valid: slip, noslip")
        v = np.asarray(s.vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ConfigError(f"solid {k}: needs three or more (x, y) vertices")
        if not np.all(np.isfinite(v)):
            raise ConfigError(f"solid {k}: a vertex is not finite")
        if (np.any(v < np.asarray(lo) - TOL * scale)
                or np.any(v > np.asarray(hi) + TOL * scale)):
            raise ConfigError(f"solid {k}: a vertex lies outside the box {lo} to {hi}")
        edge = np.roll(v, -1, axis=0) - v
        if np.any(np.hypot(edge[:, 0], edge[:, 1]) <= TOL * scale):
            raise ConfigError(f"solid {k}: two consecutive vertices coincide")
        x, y = v[:, 0], v[:, 1]
        area2 = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        if abs(area2) <= TOL * scale * scale:
            raise ConfigError(f"solid {k}: the polygon has no area")
        cross = edge[:, 0] * np.roll(edge[:, 1], -1) - edge[:, 1] * np.roll(edge[:, 0], -1)
        if np.any(cross * np.sign(area2) < -TOL * scale * scale):
            raise ConfigError(f"solid {k}: the polygon is not convex (a concave corner "
                              "would need a point mirror; make the shape of convex solids "
                              "that do not touch)")


def _covered_side(a, b, lo, hi, scale):
    """(axis, end) of the box side the edge a-b lies on, or None."""
    for axis in range(2):
        for end, w in enumerate((lo[axis], hi[axis])):
            if abs(a[axis] - w) <= TOL * scale and abs(b[axis] - w) <= TOL * scale:
                return axis, end
    return None


def mirrors(solids, lo, hi) -> list[Mirror]:
    """The walls of ``solids`` as mirrors: every solid's edges that are not on a box side,
    in order (module docstring)."""
    scale = max(hi[0] - lo[0], hi[1] - lo[1])
    out = []
    for k, s in enumerate(solids):
        v = s.ccw()
        m = len(v)
        edges = []
        for i in range(m):
            a, b = v[i], v[(i + 1) % m]
            if _covered_side(a, b, lo, hi, scale) is not None:
                continue
            length = float(np.hypot(*(b - a)))
            t = (b - a) / length
            n = np.array([t[1], -t[0]])  # the right of a -> b: outside a ccw polygon
            S = np.eye(2) - 2.0 * np.outer(n, n)
            edges.append(Mirror(S, 2.0 * float(a @ n) * n, s.kind == "noslip", a.copy(), t,
                                n, length, k))
        out += edges
    return out


def corners(solids, lo, hi) -> list[tuple]:
    """The convex corners of ``solids`` strictly inside the box: (vertex float64[2] [m],
    unit tangent of the edge into it, unit tangent of the edge out of it), each."""
    scale = max(hi[0] - lo[0], hi[1] - lo[1])
    out = []
    for s in solids:
        v = s.ccw()
        for i in range(len(v)):
            p, q, r = v[i - 1], v[i], v[(i + 1) % len(v)]
            if any(abs(q[ax] - w) <= TOL * scale for ax in range(2) for w in (lo[ax], hi[ax])):
                continue
            t_in, t_out = (q - p) / np.hypot(*(q - p)), (r - q) / np.hypot(*(r - q))
            out.append((q.copy(), t_in, t_out))
    return out


def inside(solids, pos: np.ndarray) -> np.ndarray:
    """int64[m]: the index of the solid each row of ``pos`` float64[m, 2] [m] lies strictly
    inside, or -1 (even-odd rule; a point on an edge may count either way)."""
    out = np.full(len(pos), -1, np.int64)
    x, y = pos[:, 0], pos[:, 1]
    for k, s in enumerate(solids):
        v = s.ccw()
        hit = np.zeros(len(pos), dtype=bool)
        for i in range(len(v)):
            (x1, y1), (x2, y2) = v[i - 1], v[i]
            straddle = (y1 > y) != (y2 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            hit ^= straddle & (x < xc)
        out[hit & (out < 0)] = k
    return out


def distance_to_walls(mirror_list, pos: np.ndarray) -> np.ndarray:
    """float64[m]: the distance [m] of each row of ``pos`` to the nearest wall edge (a
    segment; its ends included), inf without walls."""
    out = np.full(len(pos), np.inf)
    for m in mirror_list:
        out = np.minimum(out, m.distance(pos))
    return out


def cell_weight(mirror_list, k: int, pos: np.ndarray, blend: float) -> np.ndarray:
    """float64[m] in [0, 1]: how much of a ghost at ``pos`` the k-th wall edge keeps.

    Behind a corner the strips behind two edges overlap; each point belongs to the cell of
    its nearest edge. A hard cut would make a ghost appear and vanish as its source moves
    past the cell's boundary (the corner's bisector), and two images that straddle it
    would both count or neither, so the ghost's mass is ramped instead:
    w = 1/2 + (d_o - d_k) / (2 blend), clipped to [0, 1], with d_k its distance to edge k
    and d_o to the nearest other edge [m]. Two images at the same point then weigh 1 in
    all, as the lattice at rest has them.
    """
    d_k = mirror_list[k].distance(pos)
    d_o = np.full(len(pos), np.inf)
    for j, m in enumerate(mirror_list):
        if j != k:
            d_o = np.minimum(d_o, m.distance(pos))
    with np.errstate(invalid="ignore"):
        w = 0.5 + (d_o - d_k) / (2.0 * blend)
    return np.clip(np.nan_to_num(w, nan=1.0, posinf=1.0), 0.0, 1.0)


def covered(solids, lo, hi, axis: int, end: int, pos: np.ndarray) -> np.ndarray:
    """bool[m]: rows of ``pos`` whose foot on the box side (axis, end) lies on an edge of a
    solid on that side (the side is solid there, behind the polygon)."""
    scale = max(hi[0] - lo[0], hi[1] - lo[1])
    other = 1 - axis
    out = np.zeros(len(pos), dtype=bool)
    for s in solids:
        v = s.ccw()
        for i in range(len(v)):
            a, b = v[i], v[(i + 1) % len(v)]
            if _covered_side(a, b, lo, hi, scale) != (axis, end):
                continue
            c0, c1 = sorted((a[other], b[other]))
            out |= (pos[:, other] > c0) & (pos[:, other] < c1)
    return out

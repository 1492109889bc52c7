"""Mirror (ghost) walls: free-slip or no-slip, with hydrostatic ghost pressure.

docs/method.md §6. A ghost of particle i across the wall x_a = w sits at the
mirrored position; its state is a function of i's state only, so ghosts are
rebuilt locally from owned and halo rows at every stage (no exchange needed):

    position     r_g = S r_i  (S reflects component a about w)
    velocity     free slip: u_g,a = -u_i,a, tangential kept; no slip: u_g = -u_i
    shifting     du_g,a = -du_i,a
    pressure     p_g = p_i + rho0 g.(r_g - r_i)        (hydrostatic continuation)
    density      rho_g = rho0 + p_g / c0^2, mass scaled so that V_g = V_i
    grad rho     (grad rho)_g,a = -(grad rho)_i,a + 2 rho0 g_a / c0^2
    grad u       G_g = S_u G_i S, S_u = S (free slip) or -I (no slip)

The walls of solids inside the box (pulph/solids.py) are mirrors of any orientation,
r_g = S r + c with S = I - 2 n n^T (n the wall's unit normal); their rules are the
same with that S (the ``*_affine`` functions):
    density      rho_g from p_g = p_i + rho0 g.(r_g - r_i)
    grad rho     (grad rho)_g = S (grad rho)_i + (rho0 / c0^2) (I - S) g
"""

from __future__ import annotations

import numpy as np


def mirror_state(axis, wall, no_slip, gravity, rho0, c0, pos, vel, rho, mass):
    """Ghost kinematics and density for source rows (NumPy, vectorised).

    Parameters
    ----------
    axis : 0 (wall normal along x) or 1 (along y); wall : wall coordinate [m].
    no_slip : reverse the whole velocity instead of its normal part.
    gravity : float64[2] [m/s^2]; rho0 [kg/m^3]; c0 [m/s].
    pos, vel : float64[m, 2]; rho, mass : float64[m] of the source rows.

    Returns (pos_g, vel_g, rho_g, mass_g) as new arrays.
    """
    pos_g = pos.copy()
    pos_g[:, axis] = 2.0 * wall - pos[:, axis]
    if no_slip:
        vel_g = -vel
    else:
        vel_g = vel.copy()
        vel_g[:, axis] = -vel[:, axis]
    dp = rho0 * gravity[axis] * (pos_g[:, axis] - pos[:, axis])
    rho_g = rho + dp / (c0 * c0)
    mass_g = mass * (rho_g / rho)
    return pos_g, vel_g, rho_g, mass_g


def mirror_state_affine(S, c, no_slip, gravity, rho0, c0, pos, vel, rho, mass):
    """Ghost kinematics and density across a mirror r -> S r + c (S float64[2, 2]
    symmetric, c float64[2] [m]); otherwise as :func:`mirror_state`."""
    pos_g = pos @ S + c
    vel_g = -vel if no_slip else vel @ S
    rho_g = rho + rho0 * ((pos_g - pos) @ gravity) / (c0 * c0)
    return pos_g, vel_g, rho_g, mass * (rho_g / rho)


def mirror_rows_affine(rule, S, no_slip, values, gravity, rho0, c0):
    """Ghost values of a field across a mirror of matrix S, by the field's ghost rule
    (module docstring; fields laid out as for :func:`mirror_rows`)."""
    if rule == "copy":
        return values
    if rule == "vector":
        return values @ S
    if rule == "density_gradient":
        return values @ S + (rho0 / (c0 * c0)) * ((np.eye(2) - S) @ gravity)
    if rule == "velocity_gradient":  # rows (du/dx, du/dy, dv/dx, dv/dy): S_u G S
        su = -np.eye(2) if no_slip else S
        g = values.reshape(-1, 2, 2)
        return np.einsum("ab,ibc,cd->iad", su, g, S).reshape(values.shape)
    if rule == "matrix":  # rows (xx, xy, yy) of a symmetric M: S M S
        m = np.stack([values[:, [0, 1]], values[:, [1, 2]]], axis=1)
        out = np.einsum("ab,ibc,cd->iad", S, m, S)
        return np.column_stack([out[:, 0, 0], out[:, 0, 1], out[:, 1, 1]])
    raise ValueError(f"unknown ghost rule {rule!r}; valid: " + ", ".join(GHOST_RULES))


def limit_shift_toward_mirrors(pos, du, mirrors, dt, frac):
    """:func:`limit_shift_toward_walls` for the walls of solids (pulph/solids.Mirror), in
    place: on the rows on the fluid side of each edge's line, toward the edge's nearest
    point (an end of it beyond the edge). Returns the number of rows limited."""
    if frac <= 0.0:
        return 0
    count = 0
    for m in mirrors:
        rows, d, s = m.toward(pos)
        if not len(rows):
            continue
        toward = np.einsum("ij,ij->i", du[rows], s)
        cap = frac * d / dt
        over = toward > cap
        if np.any(over):
            r = rows[over]
            du[r] -= ((toward[over] - cap[over])[:, None]) * s[over]
            count += int(np.count_nonzero(over))
    return count


def limit_shift_toward_walls(pos, du, walls, dt, frac):
    """Limit the shifting velocity of rows near walls (docs/method.md §6), in place.

    Shifting moves a particle by du dt in a step whatever its momentum; in a splash it can
    be large and point into a wall (the vicinity rows' projection on the free surface's
    tangent turns a shift away from a neighbour into one along the wall normal). So its
    component toward each wall is limited to ``frac`` of the row's distance to that wall
    per step: du . s <= frac |x_a - w| / dt, s the unit vector toward the wall.

    pos, du : float64[m, 2] [m, m/s] of the owned rows; walls : (axis, coordinate [m],
    no_slip) per wall; dt [s]; frac [-] (0: no limit). Returns the number of rows limited.
    """
    if frac <= 0.0:
        return 0
    count = 0
    for axis, w, _ in walls:
        gap = w - pos[:, axis]
        side = np.sign(gap)
        cap = frac * np.abs(gap) / dt
        over = du[:, axis] * side > cap
        if np.any(over):
            du[over, axis] = side[over] * cap[over]
            count += int(np.count_nonzero(over))
    return count


def mirror_vector(axis, vec):
    """Mirror a vector field (shifting velocity, normal) for ghost rows."""
    out = vec.copy()
    out[:, axis] = -vec[:, axis]
    return out


def mirror_density_gradient(axis, gravity, rho0, c0, grad):
    """Ghost density gradient: odd dynamic part plus linear hydrostatic continuation."""
    out = grad.copy()
    out[:, axis] = -grad[:, axis] + 2.0 * rho0 * gravity[axis] / (c0 * c0)
    return out


def mirror_velocity_gradient(axis, no_slip, grad):
    """Ghost velocity gradient G_g = S_u G S for rows of du_a/dx_b at d a + b, d the
    dimension (2-D: du/dx, du/dy, dv/dx, dv/dy; 3-D: nine entries).

    With u_g(r) = S_u u(S r): free slip (S_u = S) flips the entries with exactly one index
    along ``axis`` (in 2-D the two mixed ones); no slip (S_u = -I) flips the columns b
    other than ``axis``.
    """
    out = grad.copy()
    d = 2 if grad.shape[1] == 4 else 3
    if d == 2:  # the 2-D statements as they were written first
        if no_slip:
            other = 1 - axis
            out[:, [other, 2 + other]] = -grad[:, [other, 2 + other]]
        else:
            out[:, [1, 2]] = -grad[:, [1, 2]]
        return out
    for a in range(d):
        for b in range(d):
            flip = b != axis if no_slip else (a == axis) != (b == axis)
            if flip:
                out[:, d * a + b] = -grad[:, d * a + b]
    return out


# image kinds of a row, as bits of its sort key: mirrored across an x wall, across a y wall,
# shifted by +L_y, by -L_y (a periodic y axis); in 3-D also mirrored across a z wall and
# shifted by +L_z, by -L_z; a real particle (or a halo copy) is 0
MIRROR_X, MIRROR_Y, SHIFT_UP, SHIFT_DOWN = 1, 2, 4, 8
MIRROR_Z, SHIFT_BACK, SHIFT_FRONT = 16, 32, 64
KINDS = 16  # 2-D
KINDS_3D = 128


# a row mirrored by the k-th wall of a solid (pulph/solids.py) has (k + 1) * KINDS added
# to its kind; a run's keys then count kinds in units of KINDS * (1 + its solid walls)


def ghost_key(ids, kinds, n_kinds=KINDS):
    """Global sort key of rows: id * n_kinds + image kind (unique among the neighbours of
    any row; the order of (id, kind) is that of the key). n_kinds : more than any kind."""
    return ids.astype(np.int64) * n_kinds + kinds


def mirror_matrix(axis, m):
    """Ghost symmetric matrix S M S for rows (xx, xy, yy) or in 3-D (xx, xy, xz, yy, yz,
    zz): the off-diagonal entries with one index along ``axis`` change sign."""
    out = m.copy()
    if m.shape[1] == 3:
        out[:, 1] = -m[:, 1]
        return out
    flips = {0: (1, 2), 1: (1, 4), 2: (2, 4)}[axis]  # xy, xz / xy, yz / xz, yz
    out[:, flips] = -m[:, flips]
    return out


# how a field's ghost rows follow from their source rows (docs/method.md §6)
GHOST_RULES = ("copy", "vector", "density_gradient", "velocity_gradient", "matrix")


def mirror_rows(rule, axis, no_slip, values, gravity, rho0, c0):
    """Ghost values of a field for source rows ``values``, by the field's ghost rule."""
    if rule == "copy":
        return values
    if rule == "vector":
        return mirror_vector(axis, values)
    if rule == "density_gradient":
        return mirror_density_gradient(axis, gravity, rho0, c0, values)
    if rule == "velocity_gradient":
        return mirror_velocity_gradient(axis, no_slip, values)
    if rule == "matrix":
        return mirror_matrix(axis, values)
    raise ValueError(f"unknown ghost rule {rule!r}; valid: " + ", ".join(GHOST_RULES))

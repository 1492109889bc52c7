"""The state of fixed wall particles from the fluid near them (Adami et al. 2012).

docs/method.md §6.2. For a wall row w, over its fluid neighbours f (Wendland W, support
2h, r_wf = r_w - r_f):

    p_w   = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf
    rho_w = rho0 + p_w / c0^2                      (the equation of state, inverted)
    u_w   = S_w (sum_f u_f W_wf / sum_f W_wf)      (S_w: pulph/solids.py; a_w = 0, fixed)

A wall row with no fluid neighbour gets rho0 and zero velocity. The pressure term makes
the wall push back on the fluid as a continuation of the fluid's own pressure, with the
hydrostatic part of the body force; the velocity makes the wall a mirror of the fluid
beside it (its normal velocity reversed; all of it for no slip).
"""

from __future__ import annotations

import math
from collections import namedtuple

from pulph.jit import loop, prange
from pulph.physics.kernel import w_c2

# c0 [m/s], rho0 [kg/m^3], gx, gy [m/s^2]: the acceleration the wall continues the
# pressure with (gravity, less the wall's own acceleration)
WallCoefs = namedtuple("WallCoefs", "c0 rho0 gx gy")


@loop
def wall_state(pairs, first, last, st, solid, refl, c, rho_out, vel_out):
    """rho and u of the wall rows first..last-1 (gather over their fluid neighbours).

    pairs : groups.Pairs with neighbour lists for those rows; st : groups.Particles, valid
    on every fluid row; solid : int8[n], 1 on wall rows (skipped as sources); refl :
    float64[n, 3], S of each wall row (xx, xy, yy); c : WallCoefs.
    rho_out : float64[n] out [kg/m^3]; vel_out : float64[n, 2] out [m/s] (wall rows only).
    """
    start, index, h = pairs.start, pairs.index, pairs.h
    pos, vel, rho = st.pos, st.vel, st.rho
    rad2 = 2.0 * h
    c2 = c.c0 * c.c0
    for i in prange(first, last):
        sw = 0.0
        sp = 0.0
        srx = 0.0
        sry = 0.0
        sux = 0.0
        suy = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            if solid[j]:
                continue
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            r = math.sqrt(dx * dx + dy * dy)
            if r >= rad2:
                continue
            w = w_c2(r, h)
            sw += w
            sp += c2 * (rho[j] - c.rho0) * w
            srx += rho[j] * dx * w
            sry += rho[j] * dy * w
            sux += vel[j, 0] * w
            suy += vel[j, 1] * w
        if sw > 0.0:
            p = (sp + c.gx * srx + c.gy * sry) / sw
            ux = sux / sw
            uy = suy / sw
            rho_out[i] = c.rho0 + p / c2
            vel_out[i, 0] = refl[i, 0] * ux + refl[i, 1] * uy
            vel_out[i, 1] = refl[i, 1] * ux + refl[i, 2] * uy
        else:
            rho_out[i] = c.rho0
            vel_out[i, 0] = 0.0
            vel_out[i, 1] = 0.0


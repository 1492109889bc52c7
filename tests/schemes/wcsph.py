"""A minimal extra scheme: plain weakly compressible SPH with Monaghan's artificial viscosity.

It shows what adding a scheme takes: this module plus one registry line
(``pulph.schemes.register(Wcsph)``). No density diffusion, no shifting, no free-surface
treatment beyond what the base class shares (docs/method.md):

    drho_i/dt = -sum_j m_j (u_j - u_i) . grad_i W_ij
    du_i/dt   = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij
                + sum_j m_j alpha h c0 mu_ij / rho_bar_ij grad_i W_ij + g   (dissipative)
    mu_ij = (u_j - u_i) . r_ji / (|r_ji|^2 + 0.01 h^2) where that is negative (approach), else 0

with grad_i W_ij = F(r) r_ji (pulph/physics/kernel.py) and p = c0^2 (rho - rho0). The
continuity and pressure terms are energy-conjugate: d(Ek + Ec)/dt = 0 semi-discretely.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from pulph.config import param
from pulph.jit import loop, prange
from pulph.physics.kernel import f_c2
from pulph.schemes.base import Loop, Scheme

Coefs = namedtuple("Coefs", "c0 rho0 alpha")


@loop
def wcsph_rates(pairs, st, c, drho_dt, acc):
    """Continuity and momentum of the owned rows (gravity added by the caller)."""
    start, index, h = pairs.start, pairs.index, pairs.h
    pos, vel, rho, mass = st.pos, st.vel, st.rho, st.mass
    c2 = c.c0 * c.c0
    visc = c.alpha * h * c.c0
    for i in prange(pairs.n_own):
        rhoi = rho[i]
        pi_ = c2 * (rhoi - c.rho0) / (rhoi * rhoi)
        cont = 0.0
        ax = 0.0
        ay = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            r2 = dx * dx + dy * dy
            if r2 == 0.0 or r2 >= 4.0 * h * h:
                continue
            f = f_c2(math.sqrt(r2), h)
            dux = vel[j, 0] - vel[i, 0]
            duy = vel[j, 1] - vel[i, 1]
            cont -= mass[j] * (dux * dx + duy * dy) * f
            pij = pi_ + c2 * (rho[j] - c.rho0) / (rho[j] * rho[j])
            ur = dux * dx + duy * dy
            if ur < 0.0:
                pij -= visc * ur / (r2 + 0.01 * h * h) / (0.5 * (rhoi + rho[j]))
            ax -= mass[j] * pij * f * dx
            ay -= mass[j] * pij * f * dy
        drho_dt[i] = cont
        acc[i, 0] = ax
        acc[i, 1] = ay


@dataclass(frozen=True)
class WcsphOptions:
    h_dx: float = param(2.0, "-", "smoothing length over particle spacing", lo=1.0, hi=3.0)
    cfl: float = param(0.5, "-", "acoustic CFL number, dt = cfl h / c0", lo=0.05, hi=2.0)
    alpha: float = param(0.05, "-", "artificial viscosity coefficient", lo=0.0, hi=1.0)
    free_surface: bool = param(False, "", "free-surface detection (unused by the scheme)")


class Wcsph(Scheme):
    name = "wcsph"
    Options = WcsphOptions

    def stage_plan(self):
        return [Loop("rates", "continuity, momentum, artificial viscosity", self._rates)]

    def _rates(self, nb):
        n = nb.loc.n_own
        self.drho, self.acc = np.empty(n), np.empty((n, 2))
        s = self.scene
        wcsph_rates(nb.pairs, nb.loc.particles(),
                    Coefs(float(s.c0), float(s.rho0), float(self.options.alpha)),
                    self.drho, self.acc)

    def rates(self, nb, vel):
        self.run_stage(nb)
        return vel.copy(), self.acc, self.drho, None

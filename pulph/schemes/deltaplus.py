"""The consistent delta-plus-SPH scheme (docs/method.md §3), the paper's baseline."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pulph.config import param
from pulph.physics import deltaplus
from pulph.schemes.base import Exchange, Loop, Scheme
from pulph.schemes.options import Common
from pulph.state import Field


@dataclass(frozen=True)
class DeltaPlusOptions(Common):
    """delta-plus-SPH: RK4 at CFL 1.5 and the anti-clumping exponent n = 4 (Sun et al.
    2019)."""

    shift_n: float = param(4.0, "-", "anti-clumping exponent n", lo=0.0, hi=10.0)
    shift_cap: float = param(0.5, "-", "limit |du| to shift_cap * U_max; 0 = no limit",
                             lo=0.0, hi=100.0)
    vicinity_normal: str = param("own", "", "the normal n of a vicinity row's shift "
                                 "projection (I - n n): its own estimate, or that of its "
                                 "nearest free-surface particle (docs/method.md §3.4)",
                                 choices=("own", "surface"))


class DeltaPlusSPH(Scheme):
    """delta-plus-SPH: renormalised density gradient and shifting, then the rates."""

    name = "delta-plus-sph"
    Options = DeltaPlusOptions
    # the smallest h/dx at which the inviscid standing wave held to 2T at H/50 and H/100
    # (docs/results.md, smoothing length and energy); below it the run went unstable and at
    # 1.0dx created energy first
    holds_h_dx = 1.3
    dims = (2, 3)

    def cautions(self):
        if self.options.h_dx >= self.holds_h_dx - 1e-9:
            return super().cautions()
        return [*super().cautions(), f"{self.name} at h = {self.options.h_dx:g}dx is below "
                f"{self.holds_h_dx:g}dx: on the inviscid standing wave it went unstable "
                "within 2 periods at 1.0-1.2dx, and at 1.0dx it created energy first "
                "(Em 1.94 E0 at H/50); use h_dx >= 1.3 (docs/results.md)"]

    def __init__(self, options, scene):
        super().__init__(options, scene)
        o = options
        self.terms = deltaplus.Terms(diffusion=o.delta > 0, viscous=self.mu > 0,
                                     shifting=o.shifting, u_div_du=o.u_div_du,
                                     dim=scene.dim)
        self.prepare_loop, self.rates_loop = deltaplus.loops(self.terms)
        self.coefs = deltaplus.RatesCoefs(float(scene.c0), float(scene.rho0),
                                          float(o.delta), float(self.mu))

    def fields(self):
        return [*super().fields(), Field("gradrho", ("dim",), doc="<grad rho>^L [kg/m^4]"),
                Field("du", ("dim",), doc="shifting velocity [m/s]")]

    def stage_plan(self, part="all"):  # every part computes all the rates
        t = self.terms
        what = ", ".join(w for w, on in (("L-corrected grad rho", t.diffusion),
                                         ("shifting du", t.shifting)) if on)
        read = [(f, rule) for f, rule, on in (("gradrho", "density_gradient", t.diffusion),
                                              ("du", "vector", t.shifting)) if on]
        # with neither the diffusion nor the shifting, prepare computes nothing
        plan = [Loop("prepare", what, self._prepare)] if read else []
        if read:
            plan.append(Exchange(tuple(read), "the rates read the neighbours' values"))
        terms = ", ".join(w for w, on in (("diffusion", t.diffusion), ("viscous", t.viscous),
                                          ("shift terms", t.shifting)) if on)
        plan.append(Loop("rates", "continuity, momentum" + (", " + terms if terms else ""),
                         self._rates))
        return plan

    def _prepare(self, nb):
        o, loc = self.options, nb.loc
        c = deltaplus.PrepareCoefs(float(self.scene.dx), float(self.umax), float(o.shift_r),
                                   float(o.shift_n), float(o.shift_cap))
        self.prepare_loop(nb.pairs, loc.particles(), loc.cls, loc.normal, c, loc.gradrho,
                          loc.du)
        if self.terms.shifting:
            self._limit_shift_at_walls(nb)

    def _rates(self, nb):
        loc, n = nb.loc, nb.loc.n_own
        self.drho = np.empty(n)
        self.acc = np.empty((n, self.scene.dim))
        self.rates_loop(nb.pairs, loc.particles(), loc.du, loc.gradrho, self.coefs,
                        self.drho, self.acc)

    def rates(self, nb, vel, part="all"):  # every part computes all the rates
        self.run_stage(nb)
        return vel + nb.loc.du[:nb.loc.n_own], self.acc, self.drho, None

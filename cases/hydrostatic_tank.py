"""Water at rest in a tank: must stay at rest with p = rho0 g (H - y) (docs/method.md §8.2).

Depth H, width 2H, free-slip mirror walls on both sides and the bottom, free surface
on top. Checks the ghost pressure, the density-diffusion correction and long-time
stability: the interior pressure stays hydrostatic and E_k stays tiny.

Run:  mpirun -n 2 python -m pulph hydrostatic_tank [--set tg=100]
Cost: dx = H/40 (3 200 particles), t sqrt(g/H) = 20: about 2 700 RK4 steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pulph import schemes
from pulph.case import Case, scheme_param
from pulph.config import param

G = 9.81
RHO0 = 1000.0


@dataclass(frozen=True)
class Params:
    depth: float = param(1.0, "m", "water depth H", lo=0.0, lo_open=True)
    dx: float = param(0.025, "m", "initial particle spacing", lo=0.0, lo_open=True, hi=0.25)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    tg: float = param(20.0, "-", "end time in units of sqrt(H/g)", lo=0.0, lo_open=True)
    scheme: str = scheme_param()
    cfl: float = param(0.0, "-", "acoustic CFL number; 0 = the scheme's default (1.5 "
                       "delta-plus-sph, 1.0 ULPH)", lo=0.0, hi=2.0)
    sides: str = param("slip", "", "side boundaries", choices=("slip", "noslip", "periodic"))
    lid: bool = param(False, "", "close the tank with a slip lid at 1.5 H (the free surface "
                      "is then found because the water does not fill the box)")


# what --resume may change: the run's length, not the flow
RUN_CONTROL = ("tg",)


def build(p: Params) -> Case:
    """A resting tank of width 2H."""
    tscale = math.sqrt(p.depth / G)
    return Case(
        name="hydrostatic_tank", lo=(0.0, 0.0),
        hi=(2.0 * p.depth, (1.5 if p.lid else 1.0) * p.depth), dx=p.dx,
        fluid=lambda x, y: y < p.depth,
        velocity=lambda x, y: (0.0 * x, 0.0 * x),
        pressure=lambda x, y: RHO0 * G * (p.depth - y),
        boundaries={"left": p.sides, "right": p.sides, "bottom": "slip",
                    "top": "slip" if p.lid else "open"},
        scheme=schemes.make(p.scheme, h_dx=p.h_dx, cfl=p.cfl),
        mach=0.01, c0=10.0 * math.sqrt(G * p.depth), rho0=RHO0, nu=0.0, gravity=(0.0, -G),
        t_end=p.tg * tscale, diag_interval=0.1 * tscale, snapshot_interval=0.0,
        period=None,
    )

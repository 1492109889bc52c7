"""Water at rest in a tank: must stay at rest with p = rho0 g (H - y) (docs/method.md §8.2).

Depth H, width 2H, free-slip mirror walls on both sides and the bottom, free surface
on top; optionally a block on the floor or a sloped bottom (walls inside the box,
pulph/solids.py), under which the water must stay at rest as well. Checks the ghost
pressure, the density-diffusion correction and long-time
stability: the interior pressure stays hydrostatic and E_k stays tiny.

Run:  mpirun -n 2 python -m pulph hydrostatic_tank [--set tg=100]
Cost: dx = H/40 (3 200 particles), t sqrt(g/H) = 20: about 2 700 RK4 steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pulph import schemes
from pulph.case import Case, cfl_param, scheme_param
from pulph.config import ConfigError, param
from pulph.solids import Solid

G = 9.81
RHO0 = 1000.0


@dataclass(frozen=True)
class Params:
    depth: float = param(1.0, "m", "water depth H", lo=0.0, lo_open=True)
    dx: float = param(0.025, "m", "initial particle spacing", lo=0.0, lo_open=True, hi=0.25)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    tg: float = param(20.0, "-", "end time in units of sqrt(H/g)", lo=0.0, lo_open=True)
    scheme: str = scheme_param()
    cfl: float = cfl_param()
    sides: str = param("slip", "", "side boundaries", choices=("slip", "noslip", "periodic"))
    lid: bool = param(False, "", "close the tank with a slip lid at 1.5 H (the free surface "
                      "is then found because the water does not fill the box)")
    block: float = param(0.0, "-", "height / H of a block H/2 wide standing on the floor "
                         "in the middle of the tank, its faces on the lattice's cell lines "
                         "(0 = none)", lo=0.0, hi=0.8)
    slope: float = param(0.0, "deg", "a sloped bottom: a ramp at this angle from the floor's "
                         "middle up to the right wall (0 = none)", lo=0.0, hi=45.0)


# what --resume may change: the run's length, not the flow
RUN_CONTROL = ("tg",)


def solids(p: Params) -> tuple:
    """The block and the ramp of the parameters (pulph/solids.py)."""
    out = []
    H = p.depth
    if p.block > 0:  # its faces on the lattice's cell lines, so the water starts at rest
        x0, x1, top = (p.dx * max(1, round(f / p.dx)) for f in (0.75 * H, 1.25 * H,
                                                                p.block * H))
        out.append(Solid(((x0, 0.0), (x1, 0.0), (x1, top), (x0, top))))
    if p.slope > 0:
        rise = H * math.tan(math.radians(p.slope))
        if rise >= 0.8 * H:
            raise ConfigError(f"slope={p.slope:g} deg: the ramp would rise {rise:.3g} m, more "
                              f"than 0.8 H = {0.8 * H:.3g} m of the water")
        out.append(Solid(((H, 0.0), (2.0 * H, 0.0), (2.0 * H, rise))))
    return tuple(out)


def build(p: Params) -> Case:
    """A resting tank of width 2H."""
    tscale = math.sqrt(p.depth / G)
    if p.block > 0 and p.slope > 0:
        raise ConfigError("block and slope: choose one")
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
        period=None, solids=solids(p),
    )

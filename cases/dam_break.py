"""Dam break: a water column collapses onto a dry floor in a closed tank (walls all round).

Column a x 2a at the left wall of a tank 4a long (``aspect`` and ``tank`` change the
column's height and the tank's length, in units of a: Lobovsky et al. 2014 had a = 0.6 m,
aspect 0.5, tank 2.683); free-slip mirror walls on the left,
right and bottom, open top. Optionally a block on the floor (``obstacle``) or a sloped
bottom (``slope``) in the flow's way: walls inside the box (pulph/solids.py).
Reference: Martin & Moyce (1952) surge-front position. At
t = 0 the right-hand slabs own no particle, so this case also exercises the collective
I/O and exchange paths on empty ranks.

Run:  mpirun -n 2 python -m pulph dam_break [--set dx=0.01]
Cost: dx = 0.02 (1 242 particles on the default hex lattice), t = 1 s: about 740 RK4
steps with delta-plus-SPH (h = 2dx, CFL 1.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pulph import schemes
from pulph.case import LATTICES, Case, cfl_param, scheme_param
from pulph.config import ConfigError, param
from pulph.solids import Solid

G = 9.81
RHO0 = 1000.0


@dataclass(frozen=True)
class Params:
    width: float = param(0.5, "m", "column width a", lo=0.0, lo_open=True)
    aspect: float = param(2.0, "-", "column height / a", lo=0.1, hi=10.0)
    tank: float = param(4.0, "-", "tank length / a", lo=1.5, hi=20.0)
    dx: float = param(0.02, "m", "initial particle spacing", lo=0.0, lo_open=True, hi=0.1)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    t_end: float = param(1.0, "s", "end time", lo=0.0, lo_open=True)
    scheme: str = scheme_param()
    cfl: float = cfl_param()
    snapshots: float = param(0.05, "s", "snapshot interval; 0 = start and end", lo=0.0)
    lattice: str = param("hex", "", "initial particle lattice (hex: fitted to the walls; "
                         "square is unstable under pressure at h = 1.35dx)", choices=LATTICES)
    obstacle: float = param(0.0, "-", "height / a of a block on the floor (0 = none)",
                            lo=0.0, hi=2.0)
    obstacle_x: float = param(2.5, "-", "the block's upstream face x / a", lo=1.2, hi=19.0)
    obstacle_w: float = param(0.4, "-", "the block's width / a", lo=0.05, hi=10.0)
    slope: float = param(0.0, "deg", "a sloped bottom: a ramp at this angle from x = "
                         "slope_x a up to the far wall (0 = none)", lo=0.0, hi=60.0)
    slope_x: float = param(2.0, "-", "where the ramp starts, x / a", lo=1.2, hi=19.0)


# what --resume may change: the run's length and output schedule, not the flow
RUN_CONTROL = ("t_end", "snapshots")


def solids(p: Params) -> tuple:
    """The block and the ramp of the parameters (walls inside the box, pulph/solids.py)."""
    a, height, length = p.width, p.aspect * p.width, p.tank * p.width
    out = []
    if p.obstacle > 0:
        x0, x1, top = p.obstacle_x * a, (p.obstacle_x + p.obstacle_w) * a, p.obstacle * a
        if x1 >= length or top >= height:
            raise ConfigError(f"the block [{x0:g}, {x1:g}] x [0, {top:g}] m does not fit in "
                              f"the tank {length:g} x {height:g} m")
        out.append(Solid(((x0, 0.0), (x1, 0.0), (x1, top), (x0, top))))
    if p.slope > 0:
        x0 = p.slope_x * a
        rise = (length - x0) * math.tan(math.radians(p.slope))
        if x0 >= length or rise >= height:
            raise ConfigError(f"the ramp from x = {x0:g} m at {p.slope:g} deg would rise "
                              f"{rise:.4g} m at the far wall, beyond the box's {height:g} m")
        out.append(Solid(((x0, 0.0), (length, 0.0), (length, rise))))
    if p.obstacle > 0 and p.slope > 0:
        raise ConfigError("obstacle and slope: choose one")
    return tuple(out)


def build(p: Params) -> Case:
    """The collapse of a column of width a and height aspect * a (the box's height: its
    top is open)."""
    a, height = p.width, p.aspect * p.width
    return Case(
        name="dam_break", lo=(0.0, 0.0), hi=(p.tank * a, height), dx=p.dx,
        fluid=lambda x, y: x < a,
        velocity=lambda x, y: (0.0 * x, 0.0 * x),
        pressure=lambda x, y: RHO0 * G * (height - y),
        boundaries={"left": "slip", "right": "slip", "bottom": "slip", "top": "open"},
        scheme=schemes.make(p.scheme, h_dx=p.h_dx, cfl=p.cfl),
        c0=10.0 * math.sqrt(2.0 * G * height), rho0=RHO0, nu=0.0, gravity=(0.0, -G),
        t_end=p.t_end, diag_interval=0.01, snapshot_interval=p.snapshots,
        lattice=p.lattice,
        mach=0.3,  # the front runs at 2 sqrt(g H) = 0.14 c0; the run-up jet at 0.27 c0
        solids=solids(p),
    )

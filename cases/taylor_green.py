"""Taylor-Green vortices in a box periodic in x and y: viscous decay against the exact rate.

u = -U cos(kx) sin(ky), v = U sin(kx) cos(ky), p = -rho0 U^2 / 4 (cos 2kx + cos 2ky), with
k = 2 pi / L, no gravity, no free surface (the fluid fills the box). The exact solution
decays as u ~ exp(-2 nu k^2 t): the kinetic energy as exp(-4 nu k^2 t), nu = U L / Re.

Run:  mpirun -n 2 python -m pulph taylor_green [--set re=100] [--set dx=0.02]
Cost: dx = L/50 (2 500 particles), t = 1 s: about 1 400 RK4 steps at h = 2dx.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pulph import schemes
from pulph.case import LATTICES, Case, cfl_param, scheme_param
from pulph.config import param

RHO0 = 1000.0


@dataclass(frozen=True)
class Params:
    length: float = param(1.0, "m", "box side L (one vortex pair per direction)", lo=0.0,
                          lo_open=True)
    speed: float = param(1.0, "m/s", "velocity amplitude U", lo=0.0, lo_open=True)
    re: float = param(100.0, "-", "Reynolds number U L / nu", lo=1.0)
    dx: float = param(0.02, "m", "initial particle spacing", lo=0.0, lo_open=True, hi=0.25)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    t_end: float = param(1.0, "s", "end time", lo=0.0, lo_open=True)
    scheme: str = scheme_param()
    cfl: float = cfl_param()
    lattice: str = param("square", "", "initial particle lattice", choices=LATTICES)


RUN_CONTROL = ("t_end",)


def build(p: Params) -> Case:
    """The decaying vortex array of the box."""
    k = 2.0 * math.pi / p.length
    nu = p.speed * p.length / p.re
    rate = 4.0 * nu * k * k  # d ln Ek / dt of the exact solution [1/s]

    def velocity(x, y):
        return (-p.speed * np.cos(k * x) * np.sin(k * y),
                p.speed * np.sin(k * x) * np.cos(k * y))

    def pressure(x, y):
        return -RHO0 * p.speed**2 / 4.0 * (np.cos(2 * k * x) + np.cos(2 * k * y))

    def curves(t_end):
        """Ek/E0 of the exact solution (Case.reference_curves)."""
        t = np.linspace(0.0, t_end, 201)
        return {"time": t, "kinetic": np.exp(-rate * t), "mechanical": np.exp(-rate * t)}

    return Case(
        name="taylor_green", lo=(0.0, 0.0), hi=(p.length, p.length), dx=p.dx,
        fluid=lambda x, y: np.ones_like(x, dtype=bool),
        velocity=velocity, pressure=pressure,
        boundaries={"left": "periodic", "right": "periodic", "bottom": "periodic",
                    "top": "periodic"},
        scheme=schemes.make(p.scheme, h_dx=p.h_dx, cfl=p.cfl),
        c0=10.0 * p.speed, rho0=RHO0, nu=nu, gravity=(0.0, 0.0), t_end=p.t_end,
        diag_interval=p.t_end / 100, snapshot_interval=0.0, lattice=p.lattice,
        reference_curves=curves, mach=0.2, extra={"decay_rate": rate},
    )

"""A drop with a free surface all round, no walls, no gravity: the elliptic drop.

A circular drop of radius R starts with u = A0 x, v = -A0 y about its centre and the
pressure p = rho0 A0^2 (R^2 - r^2) / 2 that keeps it incompressible. It stretches into an
ellipse of semi-axes a(t), b(t) with a b = R^2; for an incompressible inviscid drop
(Monaghan 1994) A = (da/dt)/a obeys dA/dt = A^2 (b^2 - a^2) / (a^2 + b^2), da/dt = A a,
db/dt = -A b (``semi_axes``).

Run:  mpirun -n 2 python -m pulph elliptic_drop [--set dx=0.02]
Cost: dx = R/50 (7 850 particles), t = 1 s: about 1 000 RK4 steps at h = 2dx.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pulph import schemes
from pulph.case import LATTICES, Case, cfl_param, scheme_param
from pulph.config import param

RHO0 = 1000.0


@dataclass(frozen=True)
class Params:
    radius: float = param(1.0, "m", "drop radius R", lo=0.0, lo_open=True)
    a0: float = param(1.0, "1/s", "initial strain rate A0", lo=0.0, lo_open=True)
    dx: float = param(0.04, "m", "initial particle spacing", lo=0.0, lo_open=True)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    t_end: float = param(1.0, "s", "end time", lo=0.0, lo_open=True)
    scheme: str = scheme_param()
    cfl: float = cfl_param()
    lattice: str = param("hex", "", "initial particle lattice", choices=LATTICES)


RUN_CONTROL = ("t_end",)


def semi_axes(t_end, radius, a0, steps=20000):
    """(t, a, b): the semi-axes [m] of the incompressible drop to t_end [s] (RK4)."""

    def f(y):
        a, b, big_a = y
        return np.array([big_a * a, -big_a * b, big_a**2 * (b * b - a * a) / (a * a + b * b)])

    dt = t_end / steps
    y = np.array([radius, radius, a0])
    out = [y.copy()]
    for _ in range(steps):
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        y = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y.copy())
    out = np.array(out)
    return np.linspace(0.0, t_end, steps + 1), out[:, 0], out[:, 1]


def build(p: Params) -> Case:
    """The drop, centred in a box it can stretch in to t_end (the box only bounds the
    lattice and the slabs: every side is open)."""
    _, a, b = semi_axes(p.t_end, p.radius, p.a0, steps=2000)
    half_x = max(1.5 * p.radius, 1.2 * a.max())
    half_y = 1.5 * p.radius
    c0 = 10.0 * p.a0 * max(p.radius, a.max())  # 10 times the largest speed
    return Case(
        name="elliptic_drop", lo=(-half_x, -half_y), hi=(half_x, half_y), dx=p.dx,
        fluid=lambda x, y: x * x + y * y < p.radius**2,
        velocity=lambda x, y: (p.a0 * x, -p.a0 * y),
        pressure=lambda x, y: np.maximum(0.5 * RHO0 * p.a0**2 * (p.radius**2 - x * x - y * y),
                                         0.0),
        boundaries={"left": "open", "right": "open", "bottom": "open", "top": "open"},
        scheme=schemes.make(p.scheme, h_dx=p.h_dx, cfl=p.cfl),
        c0=c0, rho0=RHO0, nu=0.0, gravity=(0.0, 0.0), t_end=p.t_end,
        diag_interval=p.t_end / 100, snapshot_interval=p.t_end / 10, lattice=p.lattice,
        mach=0.2, extra={"semi_axes": lambda t_end: semi_axes(t_end, p.radius, p.a0)},
    )

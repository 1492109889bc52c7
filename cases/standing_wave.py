"""Standing wave in a periodic tank (Wu, Sun & Huang, §III; docs/method.md §8.1).

Depth H = 1 m, length L = 2 m (two wavelengths, lambda = 1 m), periodic in x, a
free-slip mirror bottom, flat free surface; initial velocity of the linear standing
wave at zero elevation (Eq. 10) and hydrostatic pressure (Eq. 11). Reference: the
linear viscous initial-value problem (docs/method.md §8.1); inviscid runs should keep Em = E0.

Run:  mpirun -n 2 python -m pulph standing_wave [--set re=2500] [--set h_dx=1.35]
Cost: dx = H/100 (20 088 particles on the default hex lattice), h = 2dx, 5 periods:
about 4 200 RK4 steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pulph import schemes
from pulph.case import LATTICES, Case, cfl_param, scheme_param
from pulph.config import param
from pulph.reference import dispersion_root, inviscid_omega, linear_ivp

G = 9.81
RHO0 = 1000.0


@dataclass(frozen=True)
class Params:
    dx: float = param(0.01, "m", "initial particle spacing (H/100)", lo=0.0, lo_open=True,
                      hi=0.25)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    re: float = param(math.inf, "-", "Reynolds number H sqrt(gH)/nu; inf = inviscid",
                      lo=1.0, allow_inf=True)
    periods: float = param(5.0, "T", "end time in wave periods T = 2 pi / omega",
                           lo=0.0, lo_open=True, hi=1000.0)
    eps: float = param(0.1, "-", "wave steepness 2A/H", lo=0.0, hi=0.5)
    scheme: str = scheme_param()
    cfl: float = cfl_param()
    depth: float = param(1.0, "m", "still-water depth H", lo=0.0, lo_open=True)
    length: float = param(2.0, "m", "tank length L (a multiple of the wavelength)",
                          lo=0.0, lo_open=True)
    wavelength: float = param(1.0, "m", "wavelength lambda", lo=0.0, lo_open=True)
    lattice: str = param("hex", "", "initial particle lattice (square is unstable under "
                         "pressure at h = 1.35dx)", choices=LATTICES)
    samples: int = param(40, "1/T", "diagnostic samples per period", lo=1, hi=10000)
    snapshots: float = param(1.0, "T", "snapshot interval in periods; 0 = start and end only",
                             lo=0.0)


# what --resume may change: the run's length and output schedule, not the flow
RUN_CONTROL = ("periods", "samples", "snapshots")


def build(p: Params) -> Case:
    """The standing wave of the seed paper."""
    k = 2.0 * math.pi / p.wavelength
    omega = inviscid_omega(k, p.depth, G)
    period = 2.0 * math.pi / omega
    nu = 0.0 if math.isinf(p.re) else p.depth * math.sqrt(G * p.depth) / p.re
    amp = 0.5 * p.eps * p.depth
    c0 = 10.0 * math.sqrt(G * p.depth)
    u0 = amp * G * k / omega  # = eps g k H / (2 omega)

    def fluid(x, y):
        return y < p.depth

    def velocity(x, y):
        ph = k * (x + 0.5 * p.length)
        ch = math.cosh(k * p.depth)
        return (u0 * np.cosh(k * y) / ch * np.sin(ph), -u0 * np.sinh(k * y) / ch * np.cos(ph))

    def pressure(x, y):
        return RHO0 * G * (p.depth - y)

    cache = {}
    # elevation probes at two antinodes: the tank's middle (eta = N(t)) and its periodic
    # end x = 0 (eta = N(t) cos(k L / 2), -N(t) for an odd number of wavelengths)
    probes = (0.5 * p.length, 0.0)

    def curves(t_end):
        """Linear viscous reference histories to t_end [s] (Case.reference_curves)."""
        tt, ek, em, eta = linear_ivp(k, p.depth, nu, amp, t_end, G)
        shape = np.cos(k * (np.asarray(probes) + 0.5 * p.length))
        return {"time": tt, "kinetic": ek, "mechanical": em,
                "elevation": amp * eta[:, None] * shape[None, :]}

    def reference(t):
        """Em/E0 of the linear viscous initial-value problem (computed once, on demand)."""
        if "em" not in cache:
            cache.update(curves(p.periods * period + period))
        return float(np.interp(t, cache["time"], cache["mechanical"]))

    return Case(
        name="standing_wave", lo=(0.0, 0.0), hi=(p.length, p.depth), dx=p.dx, fluid=fluid,
        velocity=velocity, pressure=pressure,
        boundaries={"left": "periodic", "right": "periodic", "bottom": "slip", "top": "open"},
        mach=2.0 * u0 / c0,  # twice the initial peak speed
        scheme=schemes.make(p.scheme, h_dx=p.h_dx, cfl=p.cfl),
        c0=c0, rho0=RHO0, nu=nu, gravity=(0.0, -G), t_end=p.periods * period,
        diag_interval=period / p.samples, snapshot_interval=p.snapshots * period,
        period=period, reference=reference, reference_curves=curves, probes=probes,
        lattice=p.lattice,
        extra={"k": k, "omega": omega, "amplitude": amp,
               "root": dispersion_root(k, p.depth, nu, G)},
    )

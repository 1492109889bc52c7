"""Sloshing: water in a closed tank with a lid, shaken horizontally (docs/method.md §8.5).

A tank of length L and height D holds water to depth H. The tank moves as
X(t) = X0 sin(Omega t) for ``forced`` periods of the forcing and then stands still; in
the tank's frame the water feels gravity and the body force -X''(t) = X0 Omega^2
sin(Omega t) along x. Free-slip mirror walls on all four sides (the top one is the lid).
Omega is given as a multiple of the first natural frequency,

    omega_n^2 = g k_n tanh(k_n H),   k_n = n pi / L.

Reference (``reference_curves``): the linear potential-flow solution of the forced tank,
summed over the odd modes n = 1, 3, ..., 79 (the even modes are not forced),

    eta(x, t) = sum_n a_n(t) cos(k_n x),  a_n'' + omega_n^2 a_n = 4 tanh(k_n H) X''(t) / (L k_n),

from rest, at the two elevation probes a spacing from each wall. At small X0 the run must
follow it; at large X0 (near resonance) the waves break against the lid and the stress
suite asks only that the run reach its end with no particle lost.

Run:  mpirun -n 2 python -m pulph sloshing [--set x0=0.002] [--set omega_ratio=0.9]
Cost: dx = 0.02 (1 269 particles), 10 natural periods: about 4 400 RK4 steps with the
default delta-plus-SPH (h = 2dx, CFL 1.5), 9 700 with ULPH-ESDT at h = 1.35dx.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pulph import schemes
from pulph.case import LATTICES, Case, cfl_param, scheme_param
from pulph.config import ConfigError, param

G = 9.81
RHO0 = 1000.0
MODES = 40  # odd modes in the linear reference


@dataclass(frozen=True)
class Params:
    length: float = param(1.0, "m", "tank length L", lo=0.0, lo_open=True)
    height: float = param(1.0, "m", "tank height D (the lid)", lo=0.0, lo_open=True)
    depth: float = param(0.5, "m", "still-water depth H", lo=0.0, lo_open=True)
    dx: float = param(0.02, "m", "initial particle spacing", lo=0.0, lo_open=True, hi=0.1)
    h_dx: float = param(2.0, "-", "smoothing length h / dx", lo=1.0, hi=3.0)
    x0: float = param(0.002, "m", "forcing amplitude X0 of the tank's displacement",
                      lo=0.0)
    omega_ratio: float = param(0.9, "-", "forcing frequency Omega / omega_1", lo=0.0,
                               lo_open=True, hi=10.0)
    forced: float = param(math.inf, "-", "forcing periods 2 pi / Omega before the tank "
                          "stops (inf = forced throughout)", lo=0.0, allow_inf=True)
    periods: float = param(10.0, "T1", "end time in first natural periods T1",
                           lo=0.0, lo_open=True, hi=1000.0)
    scheme: str = scheme_param()
    cfl: float = cfl_param()
    lattice: str = param("hex", "", "initial particle lattice", choices=LATTICES)
    samples: int = param(50, "1/T1", "diagnostic samples per natural period", lo=1,
                         hi=10000)
    snapshots: float = param(0.5, "T1", "snapshot interval in natural periods; 0 = start "
                             "and end only", lo=0.0)


# what --resume may change: the run's length and output schedule, not the flow
RUN_CONTROL = ("periods", "samples", "snapshots")


def natural_omega(n: int, length: float, depth: float, g: float = G) -> float:
    """omega_n [rad/s] of the tank's n-th linear mode, omega_n^2 = g k_n tanh(k_n H)."""
    k = n * math.pi / length
    return math.sqrt(g * k * math.tanh(k * depth))


def linear_elevation(t, xs, *, length, depth, x0, omega, t_stop, g=G, modes=MODES):
    """Linear elevation eta [m] float64[len(t), len(xs)] of the tank forced by
    X(t) = x0 sin(omega t) up to t_stop [s] (then at rest), from rest: the exact solution
    of each odd mode's forced oscillator (module docstring) summed over ``modes`` modes."""
    t = np.asarray(t, dtype=np.float64)
    xs = np.asarray(xs, dtype=np.float64)
    out = np.zeros((len(t), len(xs)))
    ts = min(t_stop, float(t[-1]) if len(t) else 0.0)
    for q in range(modes):
        n = 2 * q + 1
        k = n * math.pi / length
        wn = natural_omega(n, length, depth, g)
        # a'' + wn^2 a = F sin(omega t), F = -4 tanh(kH) x0 omega^2 / (L k)
        f = -4.0 * math.tanh(k * depth) * x0 * omega**2 / (length * k)

        def forced(tt, f=f, wn=wn):
            if abs(wn - omega) < 1e-9 * wn:  # resonance: the secular solution
                a = f / (2.0 * wn**2) * (np.sin(wn * tt) - wn * tt * np.cos(wn * tt))
                da = f / 2.0 * tt * np.sin(wn * tt)
            else:
                c = f / (wn**2 - omega**2)
                a = c * (np.sin(omega * tt) - omega / wn * np.sin(wn * tt))
                da = c * omega * (np.cos(omega * tt) - np.cos(wn * tt))
            return a, da

        a, _ = forced(np.minimum(t, ts))
        late = t > ts
        if np.any(late):
            a_s, da_s = forced(np.asarray(ts))
            s = t[late] - ts
            a[late] = a_s * np.cos(wn * s) + da_s / wn * np.sin(wn * s)
        out += a[:, None] * np.cos(k * xs)[None, :]
    return out


def build(p: Params) -> Case:
    """The shaken tank."""
    if p.depth >= p.height:
        raise ConfigError(f"depth={p.depth:g} must be below the lid, height={p.height:g}")
    w1 = natural_omega(1, p.length, p.depth)
    t1 = 2.0 * math.pi / w1
    omega = p.omega_ratio * w1
    t_stop = p.forced * 2.0 * math.pi / omega if math.isfinite(p.forced) else math.inf
    c0 = 10.0 * math.sqrt(G * p.depth)
    probes = (p.dx, p.length - p.dx)

    def force(x, y, t):
        """-X''(t) along x [m/s^2]: the tank's frame is accelerated by X''."""
        ax = p.x0 * omega**2 * math.sin(omega * t) if t < t_stop else 0.0
        return (np.full_like(x, ax), np.zeros_like(x))

    def curves(t_end):
        """The linear elevation at the probes to t_end [s] (Case.reference_curves)."""
        tt = np.linspace(0.0, t_end, max(2, int(200 * t_end / t1)))
        return {"time": tt, "elevation": linear_elevation(
            tt, probes, length=p.length, depth=p.depth, x0=p.x0, omega=omega,
            t_stop=t_stop)}

    # the forced response of mode 1 at the wall, the scale of the plots' eta / A
    amp = (4.0 * math.tanh(math.pi * p.depth / p.length) * p.x0 * omega**2
           / (math.pi * max(abs(w1**2 - omega**2), 1e-3 * w1**2)))
    return Case(
        name="sloshing", lo=(0.0, 0.0), hi=(p.length, p.height), dx=p.dx,
        fluid=lambda x, y: y < p.depth,
        velocity=lambda x, y: (0.0 * x, 0.0 * x),
        pressure=lambda x, y: RHO0 * G * (p.depth - y),
        boundaries={"left": "slip", "right": "slip", "bottom": "slip", "top": "slip"},
        scheme=schemes.make(p.scheme, h_dx=p.h_dx, cfl=p.cfl),
        c0=c0, rho0=RHO0, nu=0.0, gravity=(0.0, -G), t_end=p.periods * t1,
        diag_interval=t1 / p.samples, snapshot_interval=p.snapshots * t1, period=t1,
        reference_curves=curves, probes=probes, lattice=p.lattice, body_force=force,
        mach=0.2,
        extra={"omega_1": w1, "omega": omega, "t_stop": t_stop, "amplitude": amp},
    )

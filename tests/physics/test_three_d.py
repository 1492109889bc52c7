"""3-D runs (issue 17): a 3-D tank stays hydrostatic under five walls, and the standing
wave extruded along a periodic z stays z-invariant (every z-layer the same flow, no z
velocity), the consistency the 3-D loops owe the 2-D ones."""

import math

import numpy as np
import pytest
from mpi4py import MPI

from pulph.case import build_case
from pulph.simulation import Simulation

RHO0, G, H = 1000.0, 9.81, 1.0


SCHEMES = {"delta-plus-sph": ["scheme=delta-plus-sph"],
           "ulph-esdt": ["scheme=ulph-esdt", "h_dx=1.35"]}


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_three_dimensional_tank_stays_hydrostatic(scheme):
    """Each scheme at its defaults, H/10, breadth H/2, to t sqrt(g/H) = 10: below the
    surface layer |p - rho0 g (H - y)| <= 2 % of rho0 g H, E_k / (rho0 g H^2 V) < 1e-4, as
    the 2-D tank (tests/physics/test_hydrostatic.py), and no particle leaves the box."""
    case = build_case("hydrostatic_tank_3d", ["dx=0.1", "tg=10", *SCHEMES[scheme]])
    sim = Simulation(case, MPI.COMM_SELF, None)
    assert sim.dim == 3 and len(sim.walls) == 5 and sim.has_free_surface
    sim.run()
    assert sim.t >= 10 * math.sqrt(H / G) - 1e-9
    p = case.c0**2 * (sim.rho - RHO0)
    y = sim.pos[:, 1]
    interior = y < H - 2 * case.h
    err = np.abs(p - RHO0 * G * (H - y))[interior] / (RHO0 * G * H)
    assert err.max() < 0.02, err.max()
    ek = sim.diag.array("kinetic_energy") / (RHO0 * G * H * H * 2 * H * 0.5 * H)
    assert ek.max() < 1e-4, ek.max()
    assert np.all(sim.pos > 0) and np.all(sim.pos < [2 * H, H, 0.5 * H])


Z_RUNS = {"delta-plus-sph": (SCHEMES["delta-plus-sph"], ["shifting=false"]),
          "ulph-esdt": (SCHEMES["ulph-esdt"], ["shifting=false"]),
          "delta-plus-sph, surface normals": (SCHEMES["delta-plus-sph"],
                                              ["vicinity_normal=surface"])}


@pytest.mark.parametrize("run", sorted(Z_RUNS))
def test_extruded_standing_wave_stays_z_invariant(run):
    """H/10, six layers, 40 steps (half a period), without the shifting, or for δ⁺-SPH
    with it and the vicinity rows' normals from the surface: every particle's x, y, u, v
    and rho equal those of the particles of the other layers with the same 2-D lattice
    point to 1e-9 of each field's scale, and w is below 1e-9 of the peak speed. (With
    δ⁺-SPH's own vicinity normals w reaches 1e-4 of it: a vicinity row with a full
    support has a normal made of round-off, and the projection of its shift on that
    normal's tangent plane has a z part; docs/results.md, three dimensions.)"""
    sets, options = Z_RUNS[run]
    case = build_case("standing_wave_3d", ["dx=0.1", "layers=6", "re=2500", *sets],
                      options)
    sim = Simulation(case, MPI.COMM_SELF, None)
    nz = case.lattice_shape()[2]
    assert nz == 6 and sim.dim == 3
    for _ in range(40):
        sim.step()
    g = sim.gather()
    order = np.argsort(g["id"])
    point = g["id"][order] // nz  # the 2-D lattice point of each particle
    assert np.all(np.diff(point.reshape(-1, nz), axis=1) == 0)
    umax = np.abs(g["vel"]).max()
    assert np.abs(g["vel"][:, 2]).max() < 1e-9 * umax
    for name, cols in (("pos", slice(0, 2)), ("vel", slice(0, 2)), ("rho", None)):
        v = g[name][order] if cols is None else g[name][order][:, cols]
        layers = v.reshape(-1, nz, *v.shape[1:])
        spread = np.abs(layers - layers[:, :1]).max()
        assert spread <= 1e-9 * np.abs(v).max(), (name, spread)

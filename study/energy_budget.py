"""Where the mechanical energy of a ULPH standing wave goes, term by term (not a test).

    python study/energy_budget.py [KEY=VALUE ...]

One rank. KEY=VALUE are standing-wave parameters (``dx``, ``h_dx``, ``cfl``, ``periods``,
``re``, ``lattice``, ``length``, ``scheme`` = ulph-esdt or ulph, ...) or scheme options
(``python -m pulph --schemes``: ``delta``, ``vicinity_shift``, ``strict_inner``, ...).
Defaults: dx = H/50, h = 1.35dx, CFL 1.0, 1 period, inviscid, ulph-esdt.

At stage 1 of every step the ULPH right-hand sides are re-evaluated with one term at a time
switched on, and the rate of change of Em = Ek + Ep + Ec that each term causes is
accumulated (times dt) per particle class:

* press/cont: the Eq. 4 pressure force and -rho <div u> (sums to zero when the divergence
  uses the matrix of the pressure gradient, apart from the walls);
* diffusion: m p / rho^2 Phi;  viscous: m u . F_v / rho;  vel-diff: the velocity
  diffusion (delta_u), m u . a_du;
* shift: the Eq. 9 terms in momentum and continuity;  shift-Ep: m g du_y, the potential
  energy the shifted positions carry (with ``mass_flux``, plus what the mass flux itself
  moves: dm/dt (g y + c0^2 e(rho) + |u|^2/2)).

Each printed row is the running total in units of Em(0), inner/vicinity/free, next to the
measured Em/E0; the sum matches the measured loss when the flow is smooth (noise that
alternates faster than a step is sampled once per step).
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
from mpi4py import MPI

from pulph.case import build_case, load_case_module
from pulph.config import ConfigError
from pulph.physics.energy import specific_compressible_energy
from pulph.simulation import Simulation

NAMES = ("press/cont", "diffusion", "viscous", "vel-diff", "shift", "shift-Ep")


def parse(argv):
    """The case: KEY=VALUE that name standing-wave parameters go to ``--set``, the others
    to ``--scheme`` (checked like the command line's)."""
    sets = {"dx": "0.02", "h_dx": "1.35", "cfl": "1.0", "periods": "1", "scheme": "ulph-esdt"}
    scheme_sets = []
    case_keys = {f.name for f in dataclasses.fields(load_case_module("standing_wave").Params)}
    for arg in argv:
        key, _, val = arg.partition("=")
        if key in case_keys:
            sets[key] = val
        else:
            scheme_sets.append(arg)
    try:
        case = build_case("standing_wave", [f"{k}={v}" for k, v in sets.items()], scheme_sets)
    except ConfigError as e:
        raise SystemExit(f"energy_budget: {e}") from None
    if not case.scheme.name.startswith("ulph"):
        raise SystemExit("the budget is for the ULPH schemes: scheme=ulph-esdt or ulph")
    return case


def term_powers(sim):
    """Per-particle power [W/m] of each term at the current stage-1 state."""
    case, sch, loc = sim.case, sim.scheme, sim.nb.loc
    n = loc.n_own

    def rates(delta, mu, shift_terms, delta_u=None):
        """The scheme's rates with these terms, on the prepared stage (a scheme variant
        with the other options unchanged)."""
        o = sch.options
        opts = dataclasses.replace(o, delta=delta, shifting=bool(shift_terms) and o.shifting,
                                   delta_u=o.delta_u if delta_u is None else delta_u)
        aux = type(sch)(opts, dataclasses.replace(sch.scene, nu=mu / case.rho0))
        aux.umax = sch.umax
        aux._rates(sim.nb)
        return aux.drho, aux.acc, aux.dmass if aux.evolves_mass else None
    m, u, rho = loc.mass[:n], loc.vel[:n], loc.rho[:n]
    w = m * case.c0**2 * (rho - case.rho0) / rho**2  # dEc/drho per particle
    d0, a0, _ = rates(0.0, 0.0, 0, 0.0)
    d1, _, _ = rates(sch.options.delta, 0.0, 0, 0.0)
    _, a2, _ = rates(0.0, sch.mu, 0, 0.0)
    _, a4, _ = rates(0.0, 0.0, 0)  # the scheme's delta_u alone
    d3, a3, dm = rates(0.0, 0.0, 1 if sch.options.shifting else 0, 0.0)
    ku = lambda a: m * np.einsum("ij,ij->i", u, a)  # noqa: E731
    # with the mass flux, the masses' own rate moves Ep (m g y) and Ec (m c0^2 e(rho))
    ep = -m * sim.gravity[1] * loc.du[:n, 1]
    if dm is not None:
        ep = ep + dm * (-sim.gravity[1] * loc.pos[:n, 1]
                        + specific_compressible_energy(rho, case.rho0, case.c0)
                        + 0.5 * (u * u).sum(1))
    return [ku(a0) + w * d0, w * (d1 - d0), ku(a2 - a0), ku(a4 - a0),
            ku(a3 - a0) + w * (d3 - d0), ep]


def main(argv):
    case = parse(argv)
    sim = Simulation(case, MPI.COMM_SELF, None)
    cum = np.zeros((len(NAMES), 3))
    plain = sim._rates
    state = {"audit": False}

    def audited(stage, y):
        out = plain(stage, y)
        if stage == 0 and state["audit"]:
            cls = sim.nb.loc.cls[: sim.nb.loc.n_own]
            for t, p in enumerate(term_powers(sim)):
                cum[t] += sim.dt * np.bincount(cls, weights=p, minlength=3)[:3]
        return out

    sim._rates = audited
    sim.outputs.sample(sim)
    every = max(1, int(round(case.period / 4 / sim.dt)))
    print(f"budget in units of Em(0), per class inner/vicinity/free; {case.scheme}")
    try:
        while sim.t < case.t_end - 1e-9:
            state["audit"] = True
            sim.step()
            if sim.step_count % every == 0:
                sim.outputs.sample(sim)
                em = sim.diag.array("mechanical_energy")
                ek = sim.diag.array("kinetic_energy")
                terms = " ".join(f"{nm}=" + "/".join(f"{v / em[0]:+.4f}" for v in cum[k])
                                 for k, nm in enumerate(NAMES))
                print(f"t/T={sim.t / case.period:.2f} Em/E0={em[-1] / em[0]:.4f} "
                      f"Ek/E0={ek[-1] / em[0]:.4f} {terms} sum={cum.sum() / em[0]:+.4f}",
                      flush=True)
    except Exception as exc:  # the Unstable message says where and when
        print(f"stopped: {exc}")


if __name__ == "__main__":
    main(sys.argv[1:])

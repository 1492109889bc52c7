"""Time integrators: advance the integrated fields by one step given their rates.

An integrator is a class with ``stages`` (how many rate evaluations a step takes) and
``step(y0, rates, dt)``: ``y0`` a tuple of float64 arrays (position, velocity, density
and, when they evolve, masses), ``rates(stage, y)`` the tuple of their time derivatives at
stage ``stage`` for state ``y`` (None for a field that does not change). docs/method.md §5.1.

An integrator with ``CARRIED`` > 0 columns also takes and returns per-particle rates it
carries from one step to the next (``StormerVerlet``); the simulation migrates them with
their particles and writes them into every state file, so that a resumed run is the
uninterrupted one.
"""

from __future__ import annotations

import numpy as np


def integrator(name: str):
    """The integrator called ``name`` ("rk4" or "verlet")."""
    if name == "rk4":
        return RK4()
    if name == "verlet":
        return StormerVerlet()
    raise ValueError(f"unknown integrator {name!r}; valid: rk4, verlet")


class RK4:
    """The classical fourth-order Runge-Kutta method.

    y1 = y0 + dt/6 (k1 + 2 k2 + 2 k3 + k4), k1 = f(y0), k2 = f(y0 + dt/2 k1),
    k3 = f(y0 + dt/2 k2), k4 = f(y0 + dt k3). The weighted sum is accumulated in stage
    order, so the result does not depend on how the fields are split across ranks.
    """

    stages = 4
    CARRIED = 0
    KICKS = 4  # the stages whose acceleration the step uses (the force criterion reads them)
    NEXT = (0.5, 0.5, 1.0, None)  # the step fraction of the next stage's state
    TIMES = (0.0, 0.5, 0.5, 1.0)  # each stage's time within the step, as a fraction of dt
    WEIGHT = (1.0, 2.0, 2.0, 1.0)

    def step(self, y0, rates, dt, k1=None):
        """y at t + dt (new arrays; y0 is not modified; a field with a None rate keeps its
        y0 array). ``k1``: the first stage's rates at y0 when the caller has them already
        (they do not depend on dt)."""
        acc = [None] * len(y0)
        y = y0
        for stage in range(self.stages):
            k = k1 if stage == 0 and k1 is not None else rates(stage, y)
            w, a_next = self.WEIGHT[stage], self.NEXT[stage]
            for f, kf in enumerate(k):
                if kf is None:
                    continue
                if acc[f] is None:
                    acc[f] = np.zeros_like(y0[f])
                acc[f] += w * kf
            if a_next is not None:
                y = tuple(y0[f] if kf is None else y0[f] + a_next * dt * kf
                          for f, kf in enumerate(k))
        return tuple(y0[f] if acc[f] is None else y0[f] + dt / 6.0 * acc[f]
                     for f in range(len(y0)))


class StormerVerlet:
    """Stormer-Verlet, drift-kick-drift: the drift moves x, rho and m, the kick u.

    With c = (du, drho/dt, dm/dt) the continuity rates and shifting velocity of the last
    evaluation and a the acceleration (docs/method.md §5.1):

        x' = x0 + dt/2 (u0 + du_0),  rho' = rho0 + dt/2 drho_0,  m' = m0 + dt/2 dm_0
        u1 = u0 + dt a(x', u0, rho', m')                               (stage 0, t + dt/2)
        x1 = x' + dt/2 (u1 + du'),  with du' the shifting velocity of stage 0
        rho1 = rho' + dt/2 drho_1,  m1 = m' + dt/2 dm_1,  c_1 = c(x1, u1, rho', m')  (stage 1)

    Two evaluations a step, each of the half of the rates it uses (``rates(stage, y,
    part)``, part "momentum" at stage 0, "continuity" at stage 1); stage 1's c is the next
    step's c_0 (carried: float64[n, d + 2] of du_x, du_y[, du_z] [m/s], drho/dt
    [kg/m^3/s], dm/dt [kg/m/s]). For the acoustic pair (rho, u) the step is symplectic: stable for
    omega dt < 2 (RK4: 2.8 with four evaluations).
    """

    stages = 2
    CARRIED = 4
    KICKS = 1
    TIMES = (0.5, 1.0)  # each stage's time within the step, as a fraction of dt

    @staticmethod
    def carried_from(k, vel):
        """The carried columns of rates ``k`` evaluated with velocity ``vel``."""
        dm = k[3] if k[3] is not None else np.zeros(len(vel))
        return np.column_stack([k[0] - vel, k[2], dm])

    def step(self, y0, rates, dt, carried):
        """(y1, carried at y1): ``y0`` = (pos, vel, rho, mass), ``carried`` float64[n, d + 2]
        at y0 (StormerVerlet.carried_from the rates at y0 for a first step). y0 and
        carried are not modified; a None mass rate keeps the y0 masses."""
        pos0, vel0, rho0, m0 = y0
        d = pos0.shape[1]  # the dimension: du takes the first d columns
        h = 0.5 * dt
        pos_h = pos0 + h * (vel0 + carried[:, 0:d])
        rho_h = rho0 + h * carried[:, d]
        m_h = m0 + h * carried[:, d + 1]  # dm/dt = 0 where the masses do not evolve
        k = rates(0, (pos_h, vel0, rho_h, m_h), "momentum")
        vel1 = vel0 + dt * k[1]
        pos1 = pos_h + h * (vel1 + (k[0] - vel0))
        k1 = rates(1, (pos1, vel1, rho_h, m_h), "continuity")
        rho1 = rho_h + h * k1[2]
        m1 = m_h if k1[3] is None else m_h + h * k1[3]
        return (pos1, vel1, rho1, m1), self.carried_from(k1, vel1)

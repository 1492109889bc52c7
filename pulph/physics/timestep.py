"""Time-step limits (docs/method.md §5.2).

    dt = min(CFL h / c0,  0.125 h^2 / nu,  0.25 sqrt(h / |g|))

and the force criterion, which splits a step into m equal substeps where the largest
acceleration |a|max of the particles asks for less:

    m = ceil(dt / (C_f sqrt(h / |a|max)))

and the contact criterion, m >= ceil(dt R / C_w) for the fastest contact rate R [1/s]
(physics/wallforce.contact_rates).
"""

from __future__ import annotations

import math


def time_step(cfl: float, h: float, c0: float, nu: float, g_norm: float) -> float:
    """Stable step [s] for smoothing length h [m], sound speed c0 [m/s], viscosity nu [m^2/s]."""
    dt = cfl * h / c0
    if nu > 0.0:
        dt = min(dt, 0.125 * h * h / nu)
    if g_norm > 0.0:
        dt = min(dt, 0.25 * math.sqrt(h / g_norm))
    return dt


MAX_SUBSTEPS = 64  # beyond this a run is failing, and the stop checks will say so


def substeps(dt: float, h: float, a_max: float, coef: float) -> int:
    """Substeps m >= 1 of a step dt [s] for the largest acceleration a_max [m/s^2] and the
    force criterion's coefficient C_f = ``coef`` (0 = off), h [m]; at most MAX_SUBSTEPS."""
    if coef <= 0.0 or not a_max > 0.0:
        return 1
    if not math.isfinite(a_max):
        return MAX_SUBSTEPS
    dt_f = coef * math.sqrt(h / a_max)
    if dt_f >= dt:
        return 1
    return min(MAX_SUBSTEPS, int(math.ceil(dt / dt_f)))


def contact_substeps(dt: float, rate: float, coef: float) -> int:
    """Substeps m >= 1 of a step dt [s] so that each is at most ``coef`` / ``rate``
    (the contact criterion's C_w and largest rate R [1/s]; coef = 0 is off); at most
    MAX_SUBSTEPS."""
    if coef <= 0.0 or not rate > 0.0:
        return 1
    return min(MAX_SUBSTEPS, int(math.ceil(dt * rate / coef)))

"""Time-step limits (docs/method.md §5.2).

    dt = min(CFL h / c0,  0.125 h^2 / nu,  0.25 sqrt(h / |g|))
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

"""RK4 on ODEs with known solutions: fourth order, stage times, untouched fields."""

import numpy as np

from pulph.integrator import RK4


def _solve(dt, t_end=1.0):
    """y' = -y (exact e^-t) and z' = cos t at the stage time (exact sin t)."""
    rk, t = RK4(), 0.0
    y = (np.array([1.0]), np.array([0.0]), np.array([5.0]))
    for _ in range(int(round(t_end / dt))):
        def rates(stage, s, t=t):
            return -s[0], np.array([np.cos(t + rk.TIMES[stage] * dt)]), None
        y = rk.step(y, rates, dt)
        t += dt
    return y


def test_rk4_is_fourth_order_and_uses_the_stage_times():
    errs = []
    for dt in (0.1, 0.05):
        y, z, w = _solve(dt)
        errs.append((abs(y[0] - np.exp(-1.0)), abs(z[0] - np.sin(1.0))))
        assert w[0] == 5.0  # a field without a rate keeps its value
    for k in (0, 1):
        assert 14.0 < errs[0][k] / errs[1][k] < 18.0, errs


def test_rk4_does_not_modify_its_input():
    y0 = (np.array([1.0, 2.0]),)
    y1 = RK4().step(y0, lambda stage, s: (s[0],), 0.1)
    assert np.array_equal(y0[0], [1.0, 2.0]) and not np.shares_memory(y0[0], y1[0])

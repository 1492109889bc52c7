"""The linear viscous standing-wave reference against the table of docs/method.md §8.1."""

import math

import pytest

from pulph.reference import dispersion_root, energy_ratio, inviscid_omega

K = 2 * math.pi


def nu_of(re):
    return math.sqrt(9.81) / re


def test_inviscid_frequency_and_period():
    w = inviscid_omega(K, 1.0)
    assert w == pytest.approx(7.85096, abs=1e-5)
    assert 2 * math.pi / w == pytest.approx(0.800308, abs=1e-6)


@pytest.mark.parametrize(
    "re,real,ratio,im_ratio,im_tol",
    [(50, -2.711, 0.548, 0.801, 5e-4), (500, -0.4315, 0.8725, 0.9922, 5e-5),
     (2500, -0.09335, 0.9437, 0.9993, 5e-5), (5000, -0.04749, 0.9603, 0.9998, 5e-5)],
)
def test_dispersion_roots_match_table(re, real, ratio, im_ratio, im_tol):
    """Tolerances are half a unit in the table's last printed digit."""
    nu = nu_of(re)
    s = dispersion_root(K, 1.0, nu)
    assert s.real == pytest.approx(real, rel=2e-3)
    assert -s.real / (2 * nu * K * K) == pytest.approx(ratio, abs=1e-3)
    assert s.imag / inviscid_omega(K, 1.0) == pytest.approx(im_ratio, abs=im_tol)


@pytest.mark.parametrize(
    "re,t_over_T,em",
    [(500, 1.0, 0.5017), (500, 3.0, 0.1273), (2500, 1.0, 0.8610), (2500, 5.0, 0.4738),
     (2500, 10.0, 0.2246)],
)
def test_energy_ratio_matches_initial_value_table(re, t_over_T, em):
    T = 2 * math.pi / inviscid_omega(K, 1.0)
    # late-time rate only: the IVP's impulsive-start loss (~1e-3) is the tolerance
    assert energy_ratio(t_over_T * T, K, 1.0, nu_of(re)) == pytest.approx(em, abs=2.5e-3)


# rows of the initial-value table of docs/method.md §8.1: (t/T, Ek/E0, Em/E0, eta/A)
IVP_TABLE = {
    500: [(0.25, 0.0066, 0.8516, -0.9193), (0.50, 0.7065, 0.7067, -0.0164),
          (1.00, 0.5006, 0.5017, 0.0321), (1.75, 0.0030, 0.3020, 0.5468),
          (3.00, 0.1247, 0.1273, 0.0507), (5.00, 0.0305, 0.0323, 0.0425)],
    2500: [(0.25, 0.0008, 0.9645, -0.9817), (1.00, 0.8610, 0.8610, 0.0038),
           (2.75, 0.0006, 0.6640, 0.8145), (5.00, 0.4736, 0.4738, 0.0151),
           (8.00, 0.3024, 0.3027, 0.0194), (10.00, 0.2241, 0.2246, 0.0209)],
}


@pytest.mark.parametrize("re", [500, 2500])
def test_initial_value_solver_reproduces_the_table(re):
    """Table values are printed to 4 decimals: agreement within 1e-4 (rounding + solver)."""
    import numpy as np

    from pulph.reference import linear_ivp

    T = 2 * math.pi / inviscid_omega(K, 1.0)
    t, ek, em, eta = linear_ivp(K, 1.0, nu_of(re), 0.05, 10.0 * T)
    for t_T, ek_ref, em_ref, eta_ref in IVP_TABLE[re]:
        i = int(np.argmin(np.abs(t - t_T * T)))
        assert ek[i] == pytest.approx(ek_ref, abs=1e-4)
        assert em[i] == pytest.approx(em_ref, abs=1e-4)
        assert eta[i] == pytest.approx(eta_ref, abs=1e-4)

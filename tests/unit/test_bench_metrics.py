"""Error measures of the paper benchmark (study/) on curves with known answers."""

import math

import numpy as np

from study.metrics import ek_peaks, energy_error, phase_error
from study.paper import convergence_order, pareto

T = 0.8


def _ek(t, period=T, decay=0.0):
    return np.exp(-decay * t) * np.cos(2 * math.pi * t / period) ** 2


def test_ek_peaks_are_found_between_samples():
    t = np.linspace(0, 5 * T, 201)  # 40 samples per period
    pk = ek_peaks(t, _ek(t))
    # every T/2, the last sample (t = 5T) excluded: a peak needs a sample after it
    np.testing.assert_allclose(pk[:, 0], 0.5 * T * np.arange(1, 10), atol=2e-3 * T)
    np.testing.assert_allclose(pk[:, 1], 1.0, atol=2e-3)


def test_phase_error_of_a_shifted_wave_is_the_shift():
    t = np.linspace(0, 5 * T, 201)
    ref_t = np.linspace(0, 6 * T, 12001)
    assert phase_error(t, _ek(t), ref_t, _ek(ref_t), T) < 2e-3
    slow = phase_error(t, _ek(t, period=1.01 * T), ref_t, _ek(ref_t), T)
    # the n-th peak of the 1 % slower wave is late by 0.01 n T/2; the last one within 5T
    # is the 9th (at 4.545 T)
    assert abs(slow - 0.01 * 9 / 2) < 2e-3, slow


def test_energy_error_is_the_worst_whole_period():
    t = np.linspace(0, 4 * T, 161)
    ref_t = np.linspace(0, 5 * T, 1001)
    em = 1 - 0.01 * t / T
    worst, rows = energy_error(t, em, ref_t, np.ones_like(ref_t), T, 4)
    assert len(rows) == 5 and abs(worst - 0.04) < 1e-12
    worst, rows = energy_error(t[:81], em[:81], ref_t, np.ones_like(ref_t), T, 4)
    assert len(rows) == 3 and abs(worst - 0.02) < 1e-12  # stopped at 2T


def test_convergence_order_and_pareto_front():
    dx = np.array([0.04, 0.02, 0.01])
    assert abs(convergence_order(dx, 3.0 * dx**2) - 2.0) < 1e-12
    assert math.isnan(convergence_order(dx, [1.0, float("nan"), None]))
    pts = [(1.0, 0.5), (2.0, 0.6), (3.0, 0.1), (0.5, 0.9), (4.0, 0.2)]
    assert pareto(pts) == [3, 0, 2]


def test_peak_error_is_the_worst_peak_energy():
    from study.metrics import peak_error

    t = np.linspace(0, 5 * T, 201)
    ref_t = np.linspace(0, 6 * T, 12001)
    damped = _ek(t, decay=0.02 / T)  # peaks exp(-0.02 t/T): the last (4.5T) is the worst
    err = peak_error(t, damped, ref_t, _ek(ref_t), T)
    assert abs(err - (1 - math.exp(-0.02 * 4.5))) < 2e-3, err

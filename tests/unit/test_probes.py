"""Free-surface elevation probes (pulph/physics/probes.py) against exact values."""

import numpy as np

from pulph.physics.freesurface import FREE, INNER
from pulph.physics.probes import local_surface_sums, surface_height


def _surface(n=50, length=1.0, a=0.7, b=0.0, wave=0.0):
    """A free-surface row y = a + b x + wave cos(2 pi x / length) over inner rows."""
    x = (np.arange(n) + 0.5) * length / n
    top = np.column_stack([x, a + b * x + wave * np.cos(2 * np.pi * x / length)])
    inner = np.column_stack([x, np.full(n, a - 0.3)])
    pos = np.vstack([top, inner])
    cls = np.concatenate([np.full(n, FREE, np.int8), np.full(n, INNER, np.int8)])
    return pos, cls


def test_linear_surface_is_reproduced_at_a_symmetric_probe():
    # the window is symmetric about a probe half-way between particles: exact for y linear
    pos, cls = _surface(b=0.2)
    probes = np.array([0.5, 0.3])
    y = surface_height(local_surface_sums(pos, cls, probes, 0.05))
    np.testing.assert_allclose(y, 0.7 + 0.2 * probes, rtol=0, atol=1e-13)


def test_periodic_wrap_and_split_sums():
    # a probe at x = 0 sees the particles near x = 1 as its left neighbours; sums from two
    # "ranks" add to the sums of the whole
    pos, cls = _surface(wave=0.01)
    probes = np.array([0.0])
    whole = local_surface_sums(pos, cls, probes, 0.05, period_length=1.0)
    left = pos[:, 0] < 0.5
    split = (local_surface_sums(pos[left], cls[left], probes, 0.05, 1.0)
             + local_surface_sums(pos[~left], cls[~left], probes, 0.05, 1.0))
    np.testing.assert_allclose(split, whole, rtol=1e-14)
    y = surface_height(whole)[0]
    # a cosine crest under a symmetric window: below the crest, above the mean level
    assert 0.7 < y < 0.71
    w = (1 - ((pos[:50, 0] - np.round(pos[:50, 0])) / 0.05) ** 2) ** 2
    w[np.abs(pos[:50, 0] - np.round(pos[:50, 0])) >= 0.05] = 0.0
    assert abs(y - np.sum(w * pos[:50, 1]) / np.sum(w)) < 1e-14
    # without the wrap the probe sees only the right half of its window: still the crest
    # row's mean, but from fewer particles
    one_sided = surface_height(local_surface_sums(pos, cls, probes, 0.05))[0]
    assert one_sided != y


def test_no_free_surface_particle_in_the_window_is_nan():
    pos, cls = _surface()
    cls[:] = INNER
    assert np.isnan(surface_height(local_surface_sums(pos, cls, np.array([0.5]), 0.05))[0])

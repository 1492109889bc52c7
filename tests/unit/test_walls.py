"""The wall safety net: a particle past a mirror wall is reflected back, elastically."""

import numpy as np

from pulph.physics.walls import reflect_escaped


def test_reflect_escaped_puts_back_only_the_crossed_particles():
    pos = np.array([[0.5, -0.01], [0.5, 0.02], [2.003, 0.4], [1.99, 0.4]])
    vel = np.array([[1.0, -3.0], [1.0, -3.0], [5.0, 2.0], [5.0, 2.0]])
    before_pos, before_vel = pos.copy(), vel.copy()
    ek0 = 0.5 * (vel**2).sum()
    assert reflect_escaped(1, 0.0, True, pos, vel) == 1  # the floor, fluid above
    assert reflect_escaped(0, 2.0, False, pos, vel) == 1  # the right wall, fluid left
    assert np.allclose(pos[0], [0.5, 0.01]) and np.array_equal(vel[0], [1.0, 3.0])
    assert np.allclose(pos[2], [1.997, 0.4]) and np.array_equal(vel[2], [-5.0, 2.0])
    # the particles inside are untouched, and no kinetic energy is made or lost
    assert np.array_equal(pos[[1, 3]], before_pos[[1, 3]])
    assert np.array_equal(vel[[1, 3]], before_vel[[1, 3]])
    assert 0.5 * (vel**2).sum() == ek0

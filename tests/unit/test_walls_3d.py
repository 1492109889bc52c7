"""The ghost rules of the matrix and the velocity gradient in 3-D (docs/method.md §6):
the stored entries of S M S and S_u G S for each axis, against numpy with the full
matrices, and the 2-D rows unchanged."""

import numpy as np
import pytest

from pulph.physics.walls import mirror_matrix, mirror_velocity_gradient

SYM3 = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("no_slip", [False, True])
def test_ghost_matrix_and_velocity_gradient_are_the_mirrored_tensors(dim, no_slip):
    rng = np.random.default_rng(3)
    n = 7
    sym = [(0, 0), (0, 1), (1, 1)] if dim == 2 else SYM3
    for axis in range(dim):
        s = np.eye(dim)
        s[axis, axis] = -1.0
        su = -np.eye(dim) if no_slip else s
        m = rng.normal(size=(n, dim, dim))
        m = m + m.transpose(0, 2, 1)
        rows = np.stack([m[:, a, b] for a, b in sym], axis=1)
        want = np.einsum("ab,ibc,cd->iad", s, m, s)
        got = mirror_matrix(axis, rows)
        assert np.array_equal(got, np.stack([want[:, a, b] for a, b in sym], axis=1))
        g = rng.normal(size=(n, dim, dim))
        want = np.einsum("ab,ibc,cd->iad", su, g, s).reshape(n, -1)
        assert np.array_equal(mirror_velocity_gradient(axis, no_slip, g.reshape(n, -1)),
                              want)

"""The symmetric 3x3 closed forms against numpy.linalg on random and degenerate matrices."""

import numpy as np
import pytest

from pulph.physics.linalg import (
    sym3_clamp_eigenvalues,
    sym3_det,
    sym3_inverse,
    sym3_min_eig,
)


def six(a):
    return a[0, 0], a[0, 1], a[0, 2], a[1, 1], a[1, 2], a[2, 2]


def full(e):
    xx, xy, xz, yy, yz, zz = e
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def test_random_symmetric_matrices_match_numpy():
    rng = np.random.default_rng(5)
    for _ in range(500):
        q = rng.normal(size=(3, 3))
        rot = np.linalg.qr(q)[0]
        a = rot @ np.diag(rng.uniform(0.05, 2.0, 3)) @ rot.T  # eigenvalues 0.05 to 2
        assert sym3_det(*six(a)) == pytest.approx(np.linalg.det(a), rel=1e-9, abs=1e-12)
        assert sym3_min_eig(*six(a)) == pytest.approx(np.linalg.eigvalsh(a)[0], rel=1e-7,
                                                      abs=1e-9)
        assert np.allclose(full(sym3_inverse(*six(a), 1e-3)) @ a, np.eye(3), atol=1e-7)
        b = (q + q.T) / 2  # indefinite: the eigenvalue only
        assert sym3_min_eig(*six(b)) == pytest.approx(np.linalg.eigvalsh(b)[0], abs=1e-9)


def test_diagonal_repeated_and_singular_cases():
    assert sym3_min_eig(2.0, 0.0, 0.0, 0.5, 0.0, 3.0) == 0.5
    assert sym3_min_eig(1.0, 0.0, 0.0, 1.0, 0.0, 1.0) == 1.0
    e = six(np.full((3, 3), 1e-3) + np.eye(3))  # two equal eigenvalues
    assert sym3_min_eig(*e) == pytest.approx(1.0, abs=1e-12)
    # rank one (all neighbours on a line): the clipped diagonal's inverse
    a = np.outer([1.0, 2.0, 0.0], [1.0, 2.0, 0.0])
    inv = sym3_inverse(*six(a), 0.1)
    assert inv == pytest.approx((1.0, 0.0, 0.0, 0.25, 0.0, 10.0))


def clamped(a, lam_min):
    w, v = np.linalg.eigh(a)
    return v @ np.diag(np.maximum(w, lam_min)) @ v.T


@pytest.mark.parametrize("spread", ["distinct", "pair", "all"])
def test_eigenvalue_clamp_matches_numpy(spread):
    """Every eigenvalue below the bound raised to it, the eigenvectors kept; with two or
    three eigenvalues alike (a film's or a full support's M), where the closed form's
    eigenvectors would be unstable, too."""
    rng = np.random.default_rng(11)
    for _ in range(300):
        rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        lam = {"distinct": rng.uniform(0.01, 2.0, 3),
               "pair": np.array([0.02, 1.0, 1.0 + 1e-9 * rng.normal()]),
               "all": np.full(3, 0.2) + 1e-12 * rng.normal(size=3)}[spread]
        a = rot @ np.diag(lam) @ rot.T
        a = (a + a.T) / 2
        got = full(sym3_clamp_eigenvalues(*six(a), 0.3))
        assert np.allclose(got, clamped(a, 0.3), rtol=0, atol=1e-12)
    a = np.diag([0.5, 0.4, 0.9])  # nothing below the bound: returned as it is
    assert sym3_clamp_eigenvalues(*six(a), 0.3) == six(a)

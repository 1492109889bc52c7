"""Linear viscous standing-wave reference (docs/method.md §8.1).

Finite depth H, free-slip bottom, stress-free surface; modes exp(s t) satisfy

    (s + 2 nu k^2)^2 + g k tanh(kH) = 4 nu^2 k^3 m tanh(kH) coth(mH),
    m = sqrt(k^2 + s/nu),  Re m > 0.

The mechanical energy of the linear wave decays as exp(2 Re(s) t) after a short
impulsive-start transient; :func:`energy_ratio` uses that late-time rate, which
agrees with the initial-value table of §5.4 to about 1e-3 (see tests).
:func:`linear_ivp` solves the initial-value problem itself (Chebyshev collocation in y,
BDF2 in time) and reproduces that table to its 4 printed digits.
"""

from __future__ import annotations

import cmath
import math


def inviscid_omega(k: float, depth: float, g: float = 9.81) -> float:
    """Angular frequency [rad/s] of the inviscid gravity wave, omega^2 = g k tanh(kH)."""
    return math.sqrt(g * k * math.tanh(k * depth))


def _residual(s, k, depth, nu, g):
    m = cmath.sqrt(k * k + s / nu)
    if m.real < 0:
        m = -m
    tkh = math.tanh(k * depth)
    coth = 1.0 / cmath.tanh(m * depth)
    return (s + 2 * nu * k * k) ** 2 + g * k * tkh - 4 * nu * nu * k**3 * m * tkh * coth


def dispersion_root(k: float, depth: float, nu: float, g: float = 9.81) -> complex:
    """The least-damped oscillatory root s [1/s] (Im s > 0) of the viscous relation."""
    w0 = inviscid_omega(k, depth, g)
    if nu == 0.0:
        return complex(0.0, w0)
    s = complex(-2 * nu * k * k, w0)
    for _ in range(100):
        f = _residual(s, k, depth, nu, g)
        ds = 1e-7 * abs(s)
        df = (_residual(s + ds, k, depth, nu, g) - f) / ds
        step = f / df
        s -= step
        if abs(step) < 1e-14 * abs(s):
            break
    else:  # pragma: no cover - Newton did not converge
        raise RuntimeError("dispersion root did not converge")
    return s


def energy_ratio(t: float, k: float, depth: float, nu: float, g: float = 9.81) -> float:
    """Reference E_m(t)/E_m(0) of the linear wave: exp(2 Re(s) t)."""
    return math.exp(2.0 * dispersion_root(k, depth, nu, g).real * t)


def _cheb(n: int):
    """Chebyshev points x_j = cos(pi j / n) on [-1, 1] and the differentiation matrix."""
    import numpy as np

    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))
    return x, d


def _clenshaw_curtis(n: int):
    """Quadrature weights on the Chebyshev points of [-1, 1] (n even)."""
    import numpy as np

    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    for m in range(1, n // 2):
        v -= 2.0 * np.cos(2 * m * theta[1:-1]) / (4 * m * m - 1)
    v -= np.cos(n * theta[1:-1]) / (n * n - 1)
    w[1:-1] = 2.0 * v / n
    w[0] = w[-1] = 1.0 / (n * n - 1)
    return w


def linear_ivp(k: float, depth: float, nu: float, amplitude: float, t_end: float,
               g: float = 9.81, n_cheb: int = 48, steps_per_period: int = 2000):
    """Linear viscous initial-value problem of the seed's standing wave (docs/method.md §8.1).

    Stream function psi(y, t) with u = psi_y sin kx, v = -k psi cos kx, eta = N(t) cos kx:
    (D^2 - k^2) psi_t = nu (D^2 - k^2)^2 psi on 0 < y < H; psi = psi_yy = 0 at y = 0;
    psi_yy + k^2 psi = 0 and psi_yt = k g N + nu psi_yyy - 3 nu k^2 psi_y at y = H;
    N_t = -k psi(H). Start: psi = (A g / omega) sinh(ky)/cosh(kH), N = 0. Chebyshev
    collocation in y, BDF2 in time (backward Euler for the first step).

    Returns (t [s], Ek/E0, Em/E0, eta/A at an antinode) as NumPy arrays.
    """
    import numpy as np

    omega = inviscid_omega(k, depth, g)
    period = 2.0 * math.pi / omega
    n_steps = int(math.ceil(t_end / period * steps_per_period))
    dt = t_end / n_steps
    t = np.arange(n_steps + 1) * dt
    if nu == 0.0:
        ones = np.ones_like(t)
        return t, np.cos(omega * t) ** 2, ones, -np.sin(omega * t)
    xc, dxc = _cheb(n_cheb)
    y = 0.5 * depth * (xc + 1.0)  # y[0] = H, y[n] = 0
    d1 = dxc * (2.0 / depth)
    d2, d3 = d1 @ d1, d1 @ d1 @ d1
    eye = np.eye(n_cheb + 1)
    lap = d2 - k * k * eye
    m = n_cheb + 2  # unknowns: psi at the points, then N
    bmat = np.zeros((m, m))
    amat = np.zeros((m, m))
    top, bot = 0, n_cheb
    for i in range(2, n_cheb - 1):  # interior collocation rows
        bmat[i, :-1] = lap[i]
        amat[i, :-1] = nu * (lap @ lap)[i]
    amat[bot, bot] = 1.0  # psi(0) = 0
    amat[bot - 1, :-1] = d2[bot]  # psi_yy(0) = 0
    amat[1, :-1] = d2[top] + k * k * eye[top]  # zero shear at the surface
    bmat[top, :-1] = d1[top]  # normal stress at the surface
    amat[top, :-1] = nu * d3[top] - 3.0 * nu * k * k * d1[top]
    amat[top, -1] = k * g
    bmat[-1, -1] = 1.0  # kinematic condition
    amat[-1, top] = -k
    x0 = np.zeros(m)
    x0[:-1] = amplitude * g / omega * np.sinh(k * y) / math.cosh(k * depth)
    wq = _clenshaw_curtis(n_cheb) * 0.5 * depth

    def energies(x):
        psi = x[:-1]
        kin = 0.5 * np.sum(wq * ((d1 @ psi) ** 2 + k * k * psi**2))
        return kin, 0.5 * g * x[-1] ** 2

    be = np.linalg.inv(bmat - dt * amat)
    bdf = np.linalg.inv(3.0 * bmat - 2.0 * dt * amat)
    xs = [x0, be @ (bmat @ x0)]
    for _ in range(2, n_steps + 1):
        xs.append(bdf @ (bmat @ (4.0 * xs[-1] - xs[-2])))
    ek = np.empty(n_steps + 1)
    ep = np.empty(n_steps + 1)
    for i, x in enumerate(xs):
        ek[i], ep[i] = energies(x)
    e0 = ek[0]
    eta = np.array([x[-1] for x in xs]) / amplitude
    return t, ek / e0, (ek + ep) / e0, eta

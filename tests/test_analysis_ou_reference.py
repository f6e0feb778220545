"""Exact samplers of the reference processes used by the analysis tests, and checks of
the samplers themselves against their analytic moments.

Independent of granrust.models by design: each sampler is the exact discretisation of a
linear SDE (no integration error at any dt), so estimator tests can compare with the
analytic formulas of the thesis at finite sampling.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import cholesky, expm
from scipy.signal import lfilter


def ou_exact(rng: np.random.Generator, n: int, dt: float, tau: float, q: float, m: int = 1):
    """OU velocity v (variance q, correlation time tau) and its exact integral x = ∫v dt,
    both sampled every dt, started stationary; shapes (n, m).

    v[k+1] = a v[k] + e[k+1] with a = exp(-dt/tau), Var e = q (1 - a^2); the position
    increment is jointly Gaussian with e: mean tau (1 - a) v[k],
    Var = q tau^2 (2h - 3 + 4a - a^2) (h = dt/tau), Cov(e, Δx) = q tau (1 - a)^2.
    """
    h = dt / tau
    a = np.exp(-h)
    sv2 = q * (1 - a * a)
    sx2 = q * tau**2 * (2 * h - 3 + 4 * a - a * a)
    cxv = q * tau * (1 - a) ** 2
    e = np.sqrt(sv2) * rng.normal(size=(n, m))
    e[0] = np.sqrt(q) * rng.normal(size=m)
    v = lfilter([1.0], [1.0, -a], e, axis=0)
    resid = np.sqrt(max(sx2 - cxv**2 / sv2, 0.0)) * rng.normal(size=(n - 1, m))
    dx = tau * (1 - a) * v[:-1] + (cxv / sv2) * e[1:] + resid
    x = np.concatenate([np.zeros((1, m)), np.cumsum(dx, axis=0)])
    return v, x


def damped_oscillator(rng: np.random.Generator, n: int, dt: float, omega0: float, gamma: float,
                      temp: float, m: int = 1):
    """Exact sampling of u'' = -omega0^2 u - gamma u' + sqrt(2 gamma temp) xi (unit mass),
    stationary start (<u^2> = temp/omega0^2, <u'^2> = temp); returns (u, u'), shapes (n, m).

    x[k+1] = Φ x[k] + L ξ with Φ = expm(A dt) and L L^T = Σ - Φ Σ Φ^T (valid for any
    damping, critical included).
    """
    A = np.array([[0.0, 1.0], [-omega0**2, -gamma]])
    S = np.diag([temp / omega0**2, temp])
    Phi = expm(A * dt)
    Lq = cholesky(S - Phi @ S @ Phi.T, lower=True)
    xi = rng.normal(size=(n, 2, m))
    noise = np.einsum("ij,njm->nim", Lq, xi)
    u = np.empty((n, m))
    w = np.empty((n, m))
    u[0], w[0] = np.sqrt(S[0, 0]) * xi[0, 0], np.sqrt(S[1, 1]) * xi[0, 1]
    (p00, p01), (p10, p11) = Phi
    for k in range(1, n):
        u[k] = p00 * u[k - 1] + p01 * w[k - 1] + noise[k, 0]
        w[k] = p10 * u[k - 1] + p11 * w[k - 1] + noise[k, 1]
    return u, w


def test_ou_sampler_has_the_stationary_moments() -> None:
    rng = np.random.default_rng(11)
    dt, tau, q = 0.5, 2.0, 3.0
    v, x = ou_exact(rng, 2**16, dt, tau, q, m=4)
    # Var estimate over T = 16384 tau: relative std ~ sqrt(2 tau / T)/2 ≈ 0.6 %; allow 3 %
    assert abs(np.var(v) / q - 1) < 0.03
    lag1 = np.mean(v[1:] * v[:-1]) / np.mean(v * v)
    assert abs(lag1 - np.exp(-dt / tau)) < 0.01
    # exact position increments: Var Δx over one step = 2 q tau^2 (h - 1 + e^-h)
    h = dt / tau
    var_dx = np.var(np.diff(x, axis=0))
    assert abs(var_dx / (2 * q * tau**2 * (h - 1 + np.exp(-h))) - 1) < 0.03


def test_oscillator_sampler_is_stationary_with_equipartition() -> None:
    rng = np.random.default_rng(12)
    w0 = 2 * np.pi
    u, w = damped_oscillator(rng, 2**15, 0.01, w0, 2.0 * w0, 1.5, m=4)
    # correlation time ~ 1/w0 ≈ 0.16 s, T = 328 s: relative std of Var ~ 3 %/2; allow 6 %
    assert abs(np.var(u) * w0**2 / 1.5 - 1) < 0.06
    assert abs(np.var(w) / 1.5 - 1) < 0.06
    assert abs(np.mean(u * w)) < 0.05 * np.sqrt(np.var(u) * np.var(w))

"""VACF by FFT against the direct sum, and eq. 2.2 between the VACF and MSD of one series."""
from __future__ import annotations

import numpy as np
import pytest
from test_analysis_ou_reference import ou_exact

from granrust.analysis import cumulative_integral, msd_from_vacf, time_averaged_msd, vacf, vacf_from_msd


def test_vacf_equals_direct_lagged_products() -> None:
    rng = np.random.default_rng(1)
    v = rng.normal(size=(600, 4, 3)) + 0.5
    got = vacf(v, 0.1, max_lag=599, block_rows=77)
    want = [np.mean(np.sum(v[m:] * v[: 600 - m], axis=-1)) for m in range(600)]
    np.testing.assert_allclose(got.c, want, rtol=1e-10, atol=1e-12)
    centred = vacf(v[:, 0, 0], 0.1, max_lag=10, subtract_mean=True).c
    w = v[:, 0, 0] - v[:, 0, 0].mean()
    np.testing.assert_allclose(centred, [np.mean(w[m:] * w[: 600 - m]) for m in range(11)], rtol=1e-10)


def test_ou_vacf_is_exponential() -> None:
    rng = np.random.default_rng(2)
    dt, tau, q = 0.1, 1.0, 2.0
    v, _ = ou_exact(rng, 2**16, dt, tau, q, 8)
    c = vacf(v[..., None], dt, max_lag=30).c
    # std of C(t) over T = 6554 τ x 8 realisations ~ q sqrt(τ/(8T)) ≈ 0.004 q; allow 0.02 q
    np.testing.assert_allclose(c, q * np.exp(-np.arange(31) * dt / tau), atol=0.02 * q)


def test_eq_2_2_holds_between_vacf_and_msd_of_the_same_series() -> None:
    rng = np.random.default_rng(3)
    dt, n = 0.01, 2**15
    v = ou_exact(rng, n, dt, 0.05, 1.0)[0][:, 0] + 0.2 * np.sin(np.arange(n) * 0.37)
    x = cumulative_integral(v, dt)  # x[k+1] = x[k] + v[k] dt
    max_lag = 300
    msd = time_averaged_msd(x, dt, max_lag=max_lag).msd
    from_vacf = msd_from_vacf(vacf(v, dt, max_lag=max_lag).c, dt)
    # the two time averages differ only by end effects of relative size O(m/n) <= 1 %
    lag = np.arange(max_lag + 1)
    np.testing.assert_allclose(from_vacf[1:], msd[1:], rtol=2 * lag[1:].max() / n + 1e-9)
    assert from_vacf[1] == pytest.approx(msd[1], rel=1e-4)
    # the inverse (second difference) recovers the VACF exactly
    c = vacf(v, dt, max_lag=max_lag).c
    np.testing.assert_allclose(vacf_from_msd(msd_from_vacf(c, dt), dt), c[:-1], rtol=1e-9, atol=1e-12)


def test_trapezoid_eq_2_2_reproduces_the_analytic_ou_msd() -> None:
    tau, q, dt = 1.0, 3.0, 1e-3
    t = np.arange(5001) * dt
    got = msd_from_vacf(q * np.exp(-t / tau), dt, method="trapezoid")
    want = 2 * q * tau * t + 2 * q * tau**2 * (np.exp(-t / tau) - 1)
    # trapezoid error: relative dt/(3τ) at the first lag (MSD ≈ q t² (1 - t/3τ)), then O(dt²)
    np.testing.assert_allclose(got[1:], want[1:], rtol=dt / (3 * tau) * 1.01)
    np.testing.assert_allclose(got[1000:], want[1000:], rtol=1e-6)


def test_bad_vacf_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="max_lag"):
        vacf(np.ones(10), 1.0, max_lag=10)
    with pytest.raises(ValueError, match="method"):
        msd_from_vacf(np.ones(5), 1.0, method="simpson")
    with pytest.raises(ValueError, match="msd"):
        vacf_from_msd(np.ones(1), 1.0)

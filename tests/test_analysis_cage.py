"""Cage size and trapping time (sec. 6.3) and the diffusing fraction (fig. 3.6 inset)."""
from __future__ import annotations

import numpy as np
import pytest
from test_analysis_ou_reference import damped_oscillator, ou_exact

from granrust.analysis import cage_size_and_time, diffusing_fraction, log_lags, time_averaged_msd


def test_cage_recovered_from_a_harmonic_well_with_a_diffusing_centre() -> None:
    # the itinerant oscillator: a grain (unit mass, temperature T) in a harmonic cage of
    # stiffness k = ω0², damped at γ = 2.5 ω0, whose centre diffuses slowly (D_c reaches the
    # cage size after ~5 s, 200 x the cage relaxation); two horizontal components
    rng = np.random.default_rng(1)
    w0, temp, dt, n, grains = 2 * np.pi * 10, 1.0, 2e-4, 2**17, 5
    u, _ = damped_oscillator(rng, n, dt, w0, 2.5 * w0, temp, 2 * grains)
    _, centre = ou_exact(rng, n, dt, 0.5, 1e-4, 2 * grains)  # D_c = q τ = 5e-5 per component
    x = (u + centre).reshape(n, grains, 2)
    curve = time_averaged_msd(x, dt, log_lags(n // 10, 10))
    cage = cage_size_and_time(curve.t, curve.msd)
    # analytic cage: S_c² = 2 d T / k (plateau of the in-cage MSD, d = 2), τ_c = sqrt(2 m / k)
    assert cage.caged
    assert cage.size == pytest.approx(np.sqrt(4 * temp / w0**2), rel=0.1)
    assert cage.time == pytest.approx(np.sqrt(2.0) / w0, rel=0.1)
    assert cage.v2 == pytest.approx(2 * temp, rel=0.03)  # <|v|²> = d T / m
    assert cage.time < cage.plateau_time < 5.0


def test_no_cage_for_a_plain_ballistic_diffusive_particle() -> None:
    rng = np.random.default_rng(2)
    _, x = ou_exact(rng, 2**15, 0.01, 0.2, 1.0, 4)
    curve = time_averaged_msd(x[..., None], 0.01, log_lags(2**15 // 10, 10))
    # noise may dip the slope just below 1 at the longest lags, but there is no flat plateau
    assert not cage_size_and_time(curve.t, curve.msd).caged
    t = np.geomspace(1e-3, 10, 60)
    exact = 2 * 0.2 * t + 2 * 0.2**2 * (np.exp(-t / 0.2) - 1)  # eq. 3.12, slope 2 -> 1 from above
    with pytest.raises(ValueError, match="never falls below 1"):
        cage_size_and_time(t, exact)
    with pytest.raises(ValueError, match="ballistic"):
        cage_size_and_time(t[40:], exact[40:])


def test_diffusing_fraction_separates_brownian_from_drifting_grains() -> None:
    rng = np.random.default_rng(3)
    n, dt = 20000, 0.01
    brownian = np.cumsum(rng.normal(scale=0.05, size=(n, 6)), axis=0)  # α = 1
    drift = 0.2 * np.arange(n)[:, None] * dt + np.cumsum(rng.normal(scale=0.005, size=(n, 14)), axis=0)  # α ≈ 2
    caged = 0.01 * rng.normal(size=(n, 5))  # α ≈ 0: trapped, not diffusing
    theta = np.concatenate([brownian, drift, caged], axis=1)
    res = diffusing_fraction(theta, dt)
    assert res.fraction == pytest.approx(6 / 25)
    np.testing.assert_array_equal(res.diffusing, np.arange(25) < 6)
    assert np.all(np.abs(res.alpha[:6] - 1) < 0.4) and np.all(res.alpha[6:20] > 1.7)
    assert res.t_range == pytest.approx((2.0, 20.0))


def test_bad_cage_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="msd"):
        cage_size_and_time(np.arange(5.0), np.arange(4.0))
    with pytest.raises(ValueError, match="theta"):
        diffusing_fraction(np.zeros(10), 1.0)
    with pytest.raises(ValueError, match="band"):
        diffusing_fraction(np.zeros((1000, 2)), 1.0, band=(1.3, 0.7))

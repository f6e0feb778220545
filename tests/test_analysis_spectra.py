"""Velocity spectra in the eq.-2.1 normalisation: Parseval, eq. 2.3 / 3.12b for OU,
MSD/t -> 2π S(0), Welch out of core, cross-spectra."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_analysis_ou_reference import ou_exact

from granrust.analysis import (
    cross_spectrum,
    log_bin,
    periodogram,
    spectrum_integral,
    time_averaged_msd,
    welch_psd,
    zero_frequency_limit,
)


def eq_2_3(f: np.ndarray, d_tr: float, gamma_tr: float, inertia: float) -> np.ndarray:
    """Eq. 2.3: S(f) = D_tr / (π γ_tr^2 [1 + (2π I f / γ_tr)^2])."""
    return d_tr / (np.pi * gamma_tr**2 * (1 + (2 * np.pi * inertia * f / gamma_tr) ** 2))


def lorentzian(f: np.ndarray, q: float, tau: float) -> np.ndarray:
    """One term of eq. 3.12b: q τ / (π [1 + (2π f τ)^2])."""
    return q * tau / (np.pi * (1 + (2 * np.pi * f * tau) ** 2))


def test_periodogram_integral_is_mean_square_over_4pi_exactly() -> None:
    rng = np.random.default_rng(1)
    for n in (1000, 1001):  # with and without a Nyquist bin
        v = rng.normal(size=(n, 3)) + 0.3
        spec = periodogram(v, 0.01)
        # Parseval: the one-sided ∫_0^{f_N} S df = <v^2> / (4π) (SEED-NOTES item 3)
        np.testing.assert_allclose(spectrum_integral(spec), np.mean(v**2, axis=0) / (4 * np.pi), rtol=1e-12)
    # a pure tone of amplitude A carries <v^2> = A^2/2 in one bin
    t = np.arange(4096) * 0.001
    spec = periodogram(2.0 * np.sin(2 * np.pi * 125.0 * t), 0.001)
    k = int(np.argmax(spec.s))
    assert spec.f[k] == pytest.approx(125.0)
    assert spec.s[k] * (spec.f[1] - spec.f[0]) == pytest.approx(2.0 / (4 * np.pi), rel=1e-10)


def test_ou_periodogram_and_welch_match_eq_2_3() -> None:
    rng = np.random.default_rng(2)
    # a vane of inertia I, friction γ_tr and noise strength D_tr: τ = I/γ, q = D/(γ I)
    inertia, gamma_tr, d_tr = 3.5e-7, 1.4e-5, 2.0e-11
    tau, q = inertia / gamma_tr, d_tr / (gamma_tr * inertia)
    dt, n, m = tau / 20, 2**15, 16
    v, _ = ou_exact(rng, n, dt, tau, q, m)
    for spec in (periodogram(v, dt), welch_psd(v, dt, nperseg=2048)):
        # f range: above the leakage zone (10 resolution bins) and below f_s/100, where the
        # sampled spectrum (eq. 2.3 folded at f_s) differs from eq. 2.3 by < 0.05 %
        f_res = spec.f[1]
        sel = (spec.f >= 10 * f_res) & (spec.f <= 0.01 / dt)
        binned = np.array([log_bin(spec.f[sel], spec.s[sel, j], 5).y for j in range(m)])
        fb = log_bin(spec.f[sel], spec.s[sel, 0], 5).x
        mean, se = binned.mean(axis=0), binned.std(axis=0, ddof=1) / np.sqrt(m)
        theory = eq_2_3(fb, d_tr, gamma_tr, inertia)
        # statistical error from 16 independent realisations, 4 sigma
        assert np.all(np.abs(mean - theory) < 4 * se), np.max(np.abs(mean - theory) / se)
        assert fb[0] < 1 / (2 * np.pi * tau) < fb[-1]  # the knee is inside the tested range


def test_two_ou_periodogram_matches_eq_3_12b() -> None:
    rng = np.random.default_rng(3)
    tau1, tau2, q1, q2 = 1.0, 1e4, 1.0, 0.02
    dt, n, m = 0.25, 2**18, 8
    v = ou_exact(rng, n, dt, tau1, q1, m)[0] + ou_exact(rng, n, dt, tau2, q2, m)[0]
    spec = periodogram(v, dt)
    sel = (spec.f >= 10 * spec.f[1]) & (spec.f <= 0.01 / dt)
    bins = [log_bin(spec.f[sel], spec.s[sel, j], 4) for j in range(m)]
    mean = np.mean([b.y for b in bins], axis=0)
    se = np.std([b.y for b in bins], axis=0, ddof=1) / np.sqrt(m)
    theory = lorentzian(bins[0].x, q1, tau1) + lorentzian(bins[0].x, q2, tau2)
    assert np.all(np.abs(mean - theory) < 4.5 * se), np.max(np.abs(mean - theory) / se)


def test_two_pi_s0_equals_msd_over_t_for_a_diffusive_signal() -> None:
    rng = np.random.default_rng(4)
    dt, tau, q, n, m = 0.01, 0.05, 4.0, 2**17, 8
    v, x = ou_exact(rng, n, dt, tau, q, m)
    spec = welch_psd(v, dt, nperseg=4096)  # f resolution 0.024 Hz << 1/(2π τ) = 3.2 Hz
    s0, f_hi = zero_frequency_limit(spec, n_bins=4)
    assert f_hi < 0.05 / (2 * np.pi * tau)  # deep in the plateau: S(f_hi)/S(0) > 0.997
    curve = time_averaged_msd(x[..., None], dt, [4000], per_particle=True)  # t = 800 τ
    msd_over_t = curve.msd[0] / curve.t[0]
    two_pi_s0 = 2 * np.pi * s0
    # both estimate 2 q τ (1 - τ/t) ≈ 2 q τ; per realisation each has ~5-8 % scatter, so
    # compare the 8-realisation means at 3 combined standard errors
    diff = msd_over_t - two_pi_s0
    assert abs(diff.mean()) < 3 * diff.std(ddof=1) / np.sqrt(m)
    assert two_pi_s0.mean() == pytest.approx(2 * q * tau, rel=0.08)


def test_welch_integral_and_out_of_core_equivalence(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    v = rng.normal(size=20000) * 1.7
    spec = welch_psd(v, 0.002, nperseg=256)
    # white noise: flat S = <v^2> dt / (2π) and ∫ S df = <v^2>/(4π) within the Welch error
    # (~78 segments x 129 bins: < 1 %); allow 3 %
    assert spectrum_integral(spec) == pytest.approx(np.mean(v**2) / (4 * np.pi), rel=0.03)
    assert np.median(spec.s) == pytest.approx(1.7**2 * 0.002 / (2 * np.pi), rel=0.05)
    mm = np.memmap(tmp_path / "v.dat", dtype=np.float64, mode="w+", shape=v.shape)
    mm[:] = v
    mm.flush()
    import granrust.analysis.spectra as spectra

    old = spectra.DEFAULT_BLOCK_VALUES
    spectra.DEFAULT_BLOCK_VALUES = 3 * 256  # force several blocks of 3 segments
    try:
        chunked = welch_psd(np.memmap(tmp_path / "v.dat", dtype=np.float64, mode="r", shape=v.shape),
                            0.002, nperseg=256)
    finally:
        spectra.DEFAULT_BLOCK_VALUES = old
    np.testing.assert_allclose(chunked.s, spec.s, rtol=1e-10)
    assert chunked.segments == spec.segments == (20000 - 256) // 128 + 1


def test_cross_spectrum_of_delayed_copy_has_the_delay_phase() -> None:
    rng = np.random.default_rng(6)
    dt, delay = 0.01, 5
    base = ou_exact(rng, 2**15 + delay, dt, 0.2, 1.0)[0][:, 0]
    x, y = base[delay:], base[:-delay]  # y(t) = x(t - delay dt)
    sxy = cross_spectrum(x, y, dt, nperseg=1024)
    sxx = welch_psd(x, dt, nperseg=1024)
    sel = (sxy.f > 0.5) & (sxy.f < 10)
    # S_xy = conj(x̂) ŷ = S_xx e^{-i 2π f delay dt}: phase -2π f τ_d, modulus S_xx
    np.testing.assert_allclose(np.angle(sxy.s[sel]), -2 * np.pi * sxy.f[sel] * delay * dt, atol=0.05)
    np.testing.assert_allclose(np.abs(sxy.s[sel]), sxx.s[sel], rtol=0.1)
    np.testing.assert_allclose(cross_spectrum(x, x, dt, nperseg=1024).s.real, sxx.s, rtol=1e-12)


def test_bad_spectrum_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="dt"):
        periodogram(np.ones(10), -1.0)
    with pytest.raises(ValueError, match="nperseg"):
        welch_psd(np.ones(10), 1.0, nperseg=20)
    with pytest.raises(ValueError, match="y"):
        cross_spectrum(np.ones(10), np.ones(11), 1.0)
    with pytest.raises(ValueError, match="n_bins"):
        zero_frequency_limit(periodogram(np.ones(10), 1.0), n_bins=0)

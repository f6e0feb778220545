"""MSD: FFT estimator against the direct O(n^2) definition, out-of-core equivalence, and
the analytic OU MSD of eq. 3.12 (one and two terms)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_analysis_ou_reference import ou_exact

from granrust.analysis import ensemble_msd, log_lags, time_averaged_msd


def direct_msd(x: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """The O(n^2) definition: mean over origins (and particles) of |x(t0+m) - x(t0)|^2."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None, None]
    elif x.ndim == 2:
        x = x[:, None, :]
    n = x.shape[0]
    return np.array([np.mean(np.sum((x[m:] - x[: n - m]) ** 2, axis=-1)) for m in lags])


def eq_3_12_term(t: np.ndarray, q: float, tau: float) -> np.ndarray:
    """One OU term of eq. 3.12a: 2 q τ t + 2 q τ^2 (e^{-t/τ} - 1)."""
    return 2 * q * tau * t + 2 * q * tau**2 * (np.exp(-t / tau) - 1)


@pytest.mark.parametrize("shape", [(700,), (500, 3), (300, 4, 2)])
def test_fft_msd_equals_direct_definition(shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(1)
    # a random walk with an offset: the FFT identity a^2 + b^2 - 2ab must not lose digits
    x = np.cumsum(rng.normal(size=shape), axis=0) + 50.0
    lags = np.arange(shape[0])
    got = time_averaged_msd(x, 0.1, lags)
    want = direct_msd(x, lags)
    np.testing.assert_allclose(got.msd, want, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(got.t, 0.1 * lags)
    np.testing.assert_array_equal(got.pairs, shape[0] - lags)


def test_per_particle_msd_and_small_blocks_equal_direct() -> None:
    rng = np.random.default_rng(2)
    x = np.cumsum(rng.normal(size=(400, 3, 2)), axis=0)
    lags = np.array([0, 1, 2, 7, 50, 199, 399])
    blocked = time_averaged_msd(x, 1.0, lags, per_particle=True, block_rows=37)
    for j in range(3):
        np.testing.assert_allclose(blocked.msd[:, j], direct_msd(x[:, j], lags), rtol=1e-10, atol=1e-12)
    # lags above fft_max_lag go through the direct streaming sums: same values
    mixed = time_averaged_msd(x, 1.0, lags, fft_max_lag=5, block_rows=64)
    np.testing.assert_allclose(mixed.msd, direct_msd(x, lags), rtol=1e-10)


def test_memmap_and_hdf5_sources_match_in_memory(tmp_path: Path) -> None:
    h5py = pytest.importorskip("h5py")
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(size=(5000, 2)), axis=0)
    mm = np.memmap(tmp_path / "x.dat", dtype=np.float64, mode="w+", shape=x.shape)
    mm[:] = x
    mm.flush()
    ro = np.memmap(tmp_path / "x.dat", dtype=np.float64, mode="r", shape=x.shape)
    lags = log_lags(4999, 10, include_zero=True)
    ref = time_averaged_msd(x, 1.0, lags).msd
    # block of 300 rows << max lag, FFT limited to lag 1000, larger lags streamed
    from_mm = time_averaged_msd(ro, 1.0, lags, block_rows=300, fft_max_lag=1000).msd
    np.testing.assert_allclose(from_mm, ref, rtol=1e-10)
    with h5py.File(tmp_path / "x.h5", "w") as h5:
        h5["x"] = x
    with h5py.File(tmp_path / "x.h5", "r") as h5:
        from_h5 = time_averaged_msd(h5["x"], 1.0, lags, block_rows=1000).msd
        ens_h5 = ensemble_msd(h5["x"], 1.0, lags).msd
    np.testing.assert_allclose(from_h5, ref, rtol=1e-10)
    np.testing.assert_allclose(ens_h5, ensemble_msd(x, 1.0, lags).msd, rtol=1e-12)


def test_ensemble_msd_is_the_fixed_origin_average() -> None:
    rng = np.random.default_rng(4)
    x = np.cumsum(rng.normal(size=(200, 50, 3)), axis=0)
    got = ensemble_msd(x, 0.5, t0=10)
    want = np.mean(np.sum((x[10:] - x[10]) ** 2, axis=-1), axis=1)
    np.testing.assert_allclose(got.msd, want, rtol=1e-12)
    np.testing.assert_allclose(got.t, 0.5 * np.arange(190))
    # for a random walk of unit steps: <|Δx|^2> = 3 t (3 components); 50 walkers at lag 100:
    # relative std sqrt(2/150) ≈ 12 %, allow 4 sigma
    assert abs(got.msd[100] / 300.0 - 1) < 0.46


def test_log_lags_are_unique_sorted_and_cover_the_range() -> None:
    lags = log_lags(10**6, 10)
    assert lags[0] == 1 and lags[-1] == 10**6
    assert np.all(np.diff(lags) > 0)
    assert 55 <= lags.size <= 62
    assert np.array_equal(log_lags(5, 10, include_zero=True), [0, 1, 2, 3, 4, 5])


def test_ou_msd_matches_eq_3_12_single_term() -> None:
    rng = np.random.default_rng(5)
    dt, tau, q, n, m = 0.05, 1.0, 2.0, 2**16, 32
    _, x = ou_exact(rng, n, dt, tau, q, m)
    curve = time_averaged_msd(x[..., None], dt, log_lags(n // 100, 10), per_particle=True)
    mean = curve.msd.mean(axis=1)
    se = curve.msd.std(axis=1, ddof=1) / np.sqrt(m)
    theory = eq_3_12_term(curve.t, q, tau)
    # statistical error from the spread of 32 independent realisations; 4 sigma
    assert np.all(np.abs(mean - theory) < 4 * se), np.max(np.abs(mean - theory) / se)
    # and the ballistic and diffusive limits are visible in the data: <v^2> t^2, 2 q τ t
    assert mean[0] == pytest.approx(q * dt**2, rel=0.03)
    assert mean[-1] / curve.t[-1] == pytest.approx(2 * q * tau * (1 - tau / curve.t[-1]), rel=0.05)


def test_two_ou_sum_with_timescale_ratio_1e4_matches_eq_3_12() -> None:
    rng = np.random.default_rng(6)
    tau1, tau2, q1 = 1.0, 1e4, 1.0
    q2 = q1 / 50  # the slow part overtakes the fast diffusion at t* = 2 q1 τ1 / q2 = 100 τ1
    dt, n, m = 0.25, 2**19, 16
    _, x1 = ou_exact(rng, n, dt, tau1, q1, m)
    _, x2 = ou_exact(rng, n, dt, tau2, q2, m)
    curve = time_averaged_msd((x1 + x2)[..., None], dt, log_lags(n // 10, 6), per_particle=True)
    mean = curve.msd.mean(axis=1)
    se = curve.msd.std(axis=1, ddof=1) / np.sqrt(m)
    theory = eq_3_12_term(curve.t, q1, tau1) + eq_3_12_term(curve.t, q2, tau2)
    # lags from 0.25 τ1 (ballistic) through the fast diffusion, the crossover at 100 τ1 and
    # the slow ballistic part up to 1.3 τ2; 4 sigma of the 16-realisation spread
    assert curve.t[0] == 0.25 and curve.t[-1] > tau2
    assert np.all(np.abs(mean - theory) < 4 * se), np.max(np.abs(mean - theory) / se)
    around = (curve.t > 30) & (curve.t < 300)  # the crossover decade, where se is ~1-3 %
    assert np.all(np.abs(mean[around] / theory[around] - 1) < 0.1)


def test_bad_input_names_the_argument() -> None:
    x = np.zeros((10, 2))
    with pytest.raises(ValueError, match="dt"):
        time_averaged_msd(x, 0.0)
    with pytest.raises(ValueError, match="lags"):
        time_averaged_msd(x, 1.0, [1, 20])
    with pytest.raises(ValueError, match="lags"):
        time_averaged_msd(x, 1.0, [1.5])
    with pytest.raises(ValueError, match="x"):
        time_averaged_msd(np.zeros((3, 2, 2, 2)), 1.0)
    with pytest.raises(ValueError, match="x"):
        time_averaged_msd(np.array([0.0, np.nan, 1.0]), 1.0)
    with pytest.raises(ValueError, match="t0"):
        ensemble_msd(x, 1.0, t0=10)
    with pytest.raises(ValueError, match="max_lag"):
        log_lags(0)

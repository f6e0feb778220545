"""Centre-of-mass drift statistics (fig. 5.2b), friction slopes γ± (fig. 5.5), binning."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_analysis_ou_reference import ou_exact

from granrust.analysis import (
    DriftStats,
    binned_scatter,
    drift_from_positions,
    drift_velocity,
    ensemble_drift,
    friction_slopes,
    log_bin,
)


def test_drift_mean_and_variance_of_a_correlated_velocity(tmp_path: Path) -> None:
    h5py = pytest.importorskip("h5py")
    rng = np.random.default_rng(1)
    dt, tau, q, n = 0.01, 0.5, 4e-6, 2**17
    v = 1e-4 + ou_exact(rng, n, dt, tau, q, 2)[0]
    st = drift_velocity(v)
    np.testing.assert_allclose(st.mean, v.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(st.variance, v.var(axis=0), rtol=1e-10)
    # the batch-means error of the mean must reflect the correlation time: for an OU
    # velocity σ_mean = sqrt(2 q τ / T); batches of 131 s = 260 τ are nearly independent
    # (10 batches: the error estimate itself scatters by ~25 %, allow a factor 2)
    expected = np.sqrt(2 * q * tau / (n * dt))
    assert np.all((st.mean_error > expected / 2) & (st.mean_error < 2 * expected))
    assert np.all(np.abs(st.mean - 1e-4) < 4 * expected)
    with h5py.File(tmp_path / "v.h5", "w") as h5:
        h5["v"] = v
    import granrust.analysis.drift as drift

    old = drift.DEFAULT_BLOCK_VALUES
    drift.DEFAULT_BLOCK_VALUES = 1000
    try:
        with h5py.File(tmp_path / "v.h5", "r") as h5:
            st_h5 = drift_velocity(h5["v"])
    finally:
        drift.DEFAULT_BLOCK_VALUES = old
    np.testing.assert_allclose(st_h5.variance, st.variance, rtol=1e-10)
    np.testing.assert_allclose(st_h5.mean, st.mean, rtol=1e-10)


def test_drift_from_positions_and_ensemble() -> None:
    t = np.linspace(0, 10, 101)
    x = np.stack([0.3 * t, -0.1 * t + np.sin(t) * 0], axis=1)
    np.testing.assert_allclose(drift_from_positions(t, x), [0.3, -0.1])
    stats = [DriftStats(np.array([m]), np.array([v]), np.array([0.0]), 10, 2) for m, v in ((1, 4), (3, 6), (5, 8))]
    mean, mean_err, var, var_err = ensemble_drift(stats)
    assert mean[0] == 3 and mean_err[0] == pytest.approx(2 / np.sqrt(3))
    assert var[0] == 6 and var_err[0] == pytest.approx(2 / np.sqrt(3))


def test_friction_slopes_recover_an_asymmetric_friction_law() -> None:
    rng = np.random.default_rng(2)
    v = rng.normal(size=100_000)
    force = np.where(v >= 0, -1.5 * v, -4.0 * v) + 0.3 * rng.normal(size=v.size)
    sl = friction_slopes(v, force)
    # noise enters through <F | side>: error 0.3/sqrt(50000)/<|v|> ≈ 2e-3; allow 1 %
    assert sl.gamma_plus == pytest.approx(1.5, rel=0.01)
    assert sl.gamma_minus == pytest.approx(4.0, rel=0.01)
    assert sl.n_plus + sl.n_minus == v.size
    b = binned_scatter(v, force, bins=20, value_range=(-2, 2))
    # bin means follow the two lines (bin-mean x vs bin-mean F: exact for a linear law)
    want = np.where(b.x >= 0, -1.5 * b.x, -4.0 * b.x)
    straddle = np.abs(b.x) < 0.2  # the bin across v = 0 mixes both slopes
    assert np.all(np.abs(b.y - want)[~straddle] < 5 * b.y_err[~straddle] + 1e-3)
    assert b.count.sum() == np.count_nonzero(np.abs(v) <= 2)


def test_log_bin_averages_in_log_spaced_bins() -> None:
    f = np.arange(0, 10001, dtype=float)
    s = 1.0 / np.maximum(f, 1) ** 2
    b = log_bin(f, s, per_decade=5)
    assert b.count.sum() == 10000  # f = 0 dropped
    assert np.all(np.diff(b.x) > 0) and b.x.size == 21  # 4 decades x 5 bins + f = 10^4
    # for a power law the geometric-mean abscissa keeps the points on the line within the
    # curvature of the bin average (~4 % for 0.2-decade bins filled with many points)
    np.testing.assert_allclose(b.y[4:], b.x[4:] ** -2.0, rtol=0.05)
    assert b.count[0] == 1 and b.y_err[0] == 0.0


def test_bad_drift_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="n_batches"):
        drift_velocity(np.ones(5), n_batches=10)
    with pytest.raises(ValueError, match="velocity"):
        friction_slopes(np.ones(5), np.ones(5))
    with pytest.raises(ValueError, match="stats"):
        ensemble_drift([])
    with pytest.raises(ValueError, match="y"):
        log_bin(np.ones(3), np.ones(4))

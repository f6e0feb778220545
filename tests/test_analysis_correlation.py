"""The covariance estimator C(x, y) of eq. 3.3."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granrust.analysis import covariance_c


def test_c_of_a_signal_with_itself_is_one() -> None:
    x = np.cumsum(np.random.default_rng(1).normal(size=5000))
    assert covariance_c(x, x) == pytest.approx(1.0, abs=1e-12)
    assert covariance_c(x, -x) == pytest.approx(-1.0, abs=1e-12)
    # invariant to offsets, not to scale: y = a x gives 2a/(1 + a^2)
    assert covariance_c(x, 3 * x + 100) == pytest.approx(0.6, abs=1e-12)


def test_c_of_independent_signals_is_zero_within_statistics() -> None:
    rng = np.random.default_rng(2)
    n = 200_000
    values = [covariance_c(rng.normal(size=n), rng.normal(size=n)) for _ in range(5)]
    # for iid unit-variance samples C ≈ <xy>, std 1/sqrt(n) = 0.0022; allow 4 sigma
    assert np.all(np.abs(values) < 4 / np.sqrt(n))


def test_c_with_small_noise_is_one_minus_order_eps() -> None:
    rng = np.random.default_rng(3)
    x = rng.normal(size=400_000)
    for eps in (0.3, 0.1, 0.03):
        c = covariance_c(x, x + eps * rng.normal(size=x.size))
        # unit variances: C = 2/(2 + ε²) exactly in expectation; the sampling error of the
        # cross term is ~ε/sqrt(n) ≈ 5e-4 ε
        assert c == pytest.approx(2 / (2 + eps**2), abs=3 * eps / np.sqrt(x.size) + 1e-6)
        assert 1 - c < eps


def test_c_reads_hdf5_in_blocks_like_memory(tmp_path: Path) -> None:
    h5py = pytest.importorskip("h5py")
    import granrust.analysis.correlation as corr

    rng = np.random.default_rng(4)
    x = np.cumsum(rng.normal(size=10_000)) + 1e4  # large offset: block updates must be stable
    y = x + rng.normal(size=x.size) * 5
    with h5py.File(tmp_path / "c.h5", "w") as h5:
        h5["x"], h5["y"] = x, y
    old = corr.DEFAULT_BLOCK_VALUES
    corr.DEFAULT_BLOCK_VALUES = 999
    try:
        with h5py.File(tmp_path / "c.h5", "r") as h5:
            blocked = covariance_c(h5["x"], h5["y"])
    finally:
        corr.DEFAULT_BLOCK_VALUES = old
    xc, yc = x - x.mean(), y - y.mean()
    want = 1 - np.mean((xc - yc) ** 2) / (np.mean(xc**2) + np.mean(yc**2))
    assert blocked == pytest.approx(want, rel=1e-10)


def test_bad_c_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="y"):
        covariance_c(np.ones(5), np.ones(6))
    with pytest.raises(ValueError, match="constant"):
        covariance_c(np.ones(5), np.ones(5))

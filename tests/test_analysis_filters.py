"""Running average eq. 3.13 and the fig. 3.12 behaviour of the filtered MSD."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_analysis_ou_reference import ou_exact

from granrust.analysis import cumulative_integral, log_lags, running_average, time_averaged_msd


def test_running_average_is_the_forward_window_mean(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(1000, 2)) + 1e6  # offset: the block cumulative sums stay exact
    got = running_average(x, 0.01, 0.07)  # 7 samples
    want = np.array([x[k : k + 7].mean(axis=0) for k in range(994)])
    np.testing.assert_allclose(got, want, rtol=1e-14)
    import granrust.analysis.filters as filters

    old = filters.DEFAULT_BLOCK_VALUES
    filters.DEFAULT_BLOCK_VALUES = 40  # blocks of 20 rows
    try:
        out = np.memmap(tmp_path / "o.dat", dtype=np.float64, mode="w+", shape=(994, 2))
        running_average(x, 0.01, 0.07, out=out)
    finally:
        filters.DEFAULT_BLOCK_VALUES = old
    np.testing.assert_allclose(np.asarray(out), want, rtol=1e-14)


def test_cumulative_integral_rules() -> None:
    v = np.array([1.0, 2.0, 4.0, 8.0])
    np.testing.assert_allclose(cumulative_integral(v, 0.5), [0.0, 0.5, 1.5, 3.5])
    np.testing.assert_allclose(cumulative_integral(v, 0.5, x0=1.0, method="trapezoid"), [1.0, 1.75, 3.25, 6.25])


def _join_time(t: np.ndarray, filtered: np.ndarray, total: np.ndarray, level: float = 0.8) -> float:
    """First lag after which MSD_s / MSD_c stays above ``level``."""
    ratio = filtered / total[: filtered.size]
    below = np.nonzero(ratio < level)[0]
    if below.size == 0:
        return float(t[0])
    if below[-1] + 1 >= ratio.size:
        return float("inf")
    return float(t[below[-1] + 1])


def test_running_average_isolates_the_slow_part_as_in_fig_3_12() -> None:
    rng = np.random.default_rng(2)
    tau1, tau2, q1, q2 = 1.0, 1e4, 1.0, 0.2
    t_star = 2 * q1 * tau1 / q2  # 10 τ1: where the slow term of eq. 3.12 overtakes the fast one
    dt, n, m = 0.25, 2**18, 4
    fast = ou_exact(rng, n, dt, tau1, q1, m)[0]
    slow = ou_exact(rng, n, dt, tau2, q2, m)[0]
    lags = log_lags(n // 20, 10)

    def msd(v: np.ndarray):
        return time_averaged_msd(cumulative_integral(v, dt)[..., None], dt, lags[lags < v.shape[0]])

    def join(v: np.ndarray, tau_f: float) -> float:
        total = msd(v)
        return _join_time(total.t, msd(running_average(v, dt, tau_f)).msd, total.msd)

    # dilute (one timescale): the filtered MSD is 2D(t - τ_f/3) for t > τ_f, so it rejoins
    # the total (ratio 0.8) at t = 5τ_f/3 — the join time follows τ_f
    for tau_f in (100.0, 1000.0):
        assert tau_f < join(fast, tau_f) < 3 * tau_f
    # dense (fast + slow): the missing fast part is 1/(1 + t/t*) of the total, so the curves
    # rejoin at ≈ 4 t*, whatever τ_f once τ_f exceeds it
    dense = fast + slow
    joins = [join(dense, tau_f) for tau_f in (300.0, 1000.0)]
    for tau_f, tj in zip((300.0, 1000.0), joins):
        assert 2 * t_star < tj < 8 * t_star and tj < tau_f / 3
    # and the filtered signal carries the MSD of the slow component alone: expected
    # deviations are the fast leakage t*/τ_f = 1 % and the slow smoothing τ_f/(3 τ2) = 3 %
    filt = msd(running_average(dense, dt, 1000.0))
    slow_only = msd(slow)
    np.testing.assert_allclose(filt.msd, slow_only.msd[: filt.msd.size], rtol=0.06)


def test_bad_filter_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="tau_f"):
        running_average(np.ones(10), 1.0, 20.0)
    with pytest.raises(ValueError, match="tau_f"):
        running_average(np.ones(10), 1.0, -1.0)
    with pytest.raises(ValueError, match="out"):
        running_average(np.ones(10), 1.0, 2.0, out=np.empty(3))
    with pytest.raises(ValueError, match="method"):
        cumulative_integral(np.ones(3), 1.0, method="simpson")

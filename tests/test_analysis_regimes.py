"""Local slope d log MSD / d log t and regime detection, D estimates."""
from __future__ import annotations

import numpy as np
import pytest

from granrust.analysis import classify_regimes, describe_regimes, diffusion_coefficient, local_slope
from granrust.analysis.regimes import regime_of


def test_local_slope_of_power_laws_is_exact() -> None:
    t = np.geomspace(1e-3, 1e3, 61)
    for alpha in (0.0, 0.5, 1.0, 2.0):
        s = local_slope(t, 3.0 * t**alpha if alpha else np.full_like(t, 3.0))
        np.testing.assert_allclose(s.alpha, alpha, atol=1e-10)
    s = local_slope(t, t**1.5, window_decades=0)
    np.testing.assert_allclose(s.alpha, 1.5, atol=1e-10)


def test_regimes_of_ballistic_cage_superdiffusive_curve() -> None:
    # a piecewise power law: t² up to 1e-2, plateau to 1, t up to 1e2, t^1.6 beyond
    t = np.geomspace(1e-4, 1e4, 161)
    lt = np.log10(t)
    logm = np.piecewise(lt, [lt < -2, (lt >= -2) & (lt < 0), (lt >= 0) & (lt < 2), lt >= 2],
                        [lambda u: 2 * (u + 2), 0.0, lambda u: u, lambda u: 2 + 1.6 * (u - 2)])
    regimes = classify_regimes(local_slope(t, 10**logm, window_decades=0.2))
    assert [r.kind for r in regimes] == ["ballistic", "caged", "diffusive", "superdiffusive"]
    edges = [np.log10(r.t_end) for r in regimes[:-1]]
    np.testing.assert_allclose(edges, [-2, 0, 2], atol=0.2)
    assert "caged" in describe_regimes(regimes)
    assert [regime_of(a) for a in (2.0, 1.5, 1.0, 0.3)] == ["ballistic", "superdiffusive", "diffusive", "caged"]


def test_ou_msd_regimes_and_diffusion_coefficient() -> None:
    q, tau = 2.0, 0.1
    t = np.geomspace(1e-4, 1e3, 71)
    msd = 2 * q * tau * t + 2 * q * tau**2 * (np.exp(-t / tau) - 1)
    kinds = [r.kind for r in classify_regimes(local_slope(t, msd))]
    assert kinds[0] == "ballistic" and kinds[-1] == "diffusive"
    # D = q τ (eq. 3.12 at t >> τ); the fit over the last decade includes the offset -2 q τ²
    assert diffusion_coefficient(t, msd) == pytest.approx(q * tau, rel=1e-6)
    assert diffusion_coefficient(t, 2 * msd, dim=2) == pytest.approx(q * tau, rel=1e-6)


def test_bad_regime_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="window_decades"):
        local_slope(np.arange(1.0, 5.0), np.arange(1.0, 5.0), window_decades=-1)
    with pytest.raises(ValueError, match="t"):
        local_slope(np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="t_range"):
        diffusion_coefficient(np.arange(1.0, 5.0), np.arange(1.0, 5.0), t_range=(10, 20))
    with pytest.raises(ValueError, match="dim"):
        diffusion_coefficient(np.arange(1.0, 5.0), np.arange(1.0, 5.0), dim=0)

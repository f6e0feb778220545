"""Granular lattice model (chapter 4) against the analytic results of secs. 4.2, app. C, D."""
import numpy as np
import pytest

from granrust.models import (
    GranularLattice,
    ModelError,
    harmonic_lattice,
    inverse_participation_ratio,
    ipr_density,
    lattice_correlation_length,
    quasi_toeplitz_eigenpairs,
    toeplitz_eigenpairs,
)


def nhhp(L=500, **kw):
    # fig. 4.3: γ = 5, β = 1 (Toeplitz, NHHP), T1 = 0.001, TL = 0
    return GranularLattice(L=L, gamma=5.0, gamma_a=0.0, gamma_b=5.0, T1=1e-3, Ta=0.0, TL=0.0, **kw)


def test_nhhp_power_law_m_minus_2():
    z = nhhp().spatial_correlation(1)
    m = np.arange(10, 101)
    slope = np.polyfit(np.log(m), np.log(z[m - 1]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.1)  # eq. 4.14c


def test_eigen_route_equals_lyapunov():
    g = GranularLattice(L=120, gamma=5.0, gamma_a=0.3, gamma_b=7.0, T1=1e-3, Ta=2e-3, TL=5e-4,
                        disorder=0.5, seed=3)
    s1, s2 = g.covariance("eigen"), g.covariance("lyapunov")
    assert np.allclose(s1, s2, rtol=1e-10, atol=1e-16)


@pytest.mark.parametrize("alpha", [0.002, 0.01, 0.1, 1.0, 5.0])
def test_hhp_exponential_decay_with_lattice_length(alpha):
    """ζ_1m ∝ exp(−m/ξ) with ξ = 1/acosh(1+α/2) within 2 %, fitted where the subleading boundary
    term (decay acosh(1+α), app. C.3) is below 1 % of the leading one."""
    g = GranularLattice(L=500, gamma=5.0, gamma_a=5.0 * alpha, gamma_b=5.0 * (1 + alpha), T1=1e-3, Ta=1e-3, TL=0.0)
    z = g.spatial_correlation(1)
    xi = lattice_correlation_length(alpha)
    k1, k2 = 1 / xi, np.arccosh(1 + alpha)
    m1 = int(np.ceil(np.log(100) / (k2 - k1)))
    m2 = int(min(m1 + 5 * xi, 250))
    while z[m2 - 1] < 1e-10:
        m2 -= 1
    m = np.arange(m1, m2 + 1)
    xi_fit = -1.0 / np.polyfit(m, np.log(z[m - 1]), 1)[0]
    assert xi_fit == pytest.approx(xi, rel=0.02)
    if alpha <= 0.01:
        assert xi_fit * np.sqrt(alpha) == pytest.approx(1.0, rel=0.02)  # eq. 4.19, fig. 4.3b


def test_bulk_temperature_eq_418():
    for alpha in (0.05, 0.5, 3.0):
        g = GranularLattice(L=400, gamma=5.0, gamma_a=5.0 * alpha, gamma_b=5.0 * (1 + alpha), T1=1e-3, Ta=1e-3, TL=1e-3)
        assert g.temperature_profile()[199] == pytest.approx(1e-3 * np.sqrt(alpha / (4 + alpha)), rel=1e-6)


def test_slowest_time_scaling():
    Ls = np.array([100, 200, 400, 800])
    taus = [nhhp(L).timescales[0] for L in Ls]
    assert np.polyfit(np.log(Ls), np.log(taus), 1)[0] == pytest.approx(2.0, abs=0.02)  # eq. 4.15
    assert taus[-1] == pytest.approx((801 / np.pi) ** 2 / 5.0, rel=1e-3)
    hhp = GranularLattice(L=500, gamma=5.0, gamma_a=0.5, gamma_b=5.5, T1=1e-3, Ta=1e-3, TL=0.0)
    assert hhp.timescales[0] == pytest.approx(1 / 0.5, rel=1e-3)  # eq. 4.20


def test_toeplitz_eigenpairs_equal_numpy():
    g = GranularLattice(L=60, gamma=5.0, gamma_a=1.5, gamma_b=6.5, T1=1, Ta=1, TL=1)
    lam, S = g.toeplitz_eigenpairs()
    w, V = np.linalg.eigh(g.drift)
    assert np.allclose(lam, w, rtol=1e-12)
    assert np.allclose(np.abs(S), np.abs(V), atol=1e-10)
    with pytest.raises(ModelError, match="Toeplitz"):
        nhhp(L=10, disorder=0.2, seed=1).toeplitz_eigenpairs()


@pytest.mark.parametrize("x", [-3.0, -0.5, 0.7, 2.5])
def test_quasi_toeplitz_eq_422(x):
    L = 40
    Ap = np.diag(np.ones(L - 1), 1) + np.diag(np.ones(L - 1), -1)
    Ap[0, 0] = Ap[-1, -1] = x
    w, V = np.linalg.eigh(Ap)
    lp, S = quasi_toeplitz_eigenpairs(L, x)
    assert np.allclose(np.sort(lp), w, atol=1e-12)
    # eigenvectors: residual and orthonormality (the out-of-band pair for |x| > 1 is degenerate
    # to round-off at L = 40, so numpy's vectors are an arbitrary rotation of ours)
    assert np.abs(Ap @ S - S * lp).max() < 1e-10
    assert np.allclose(S.T @ S, np.eye(L), atol=1e-8)
    # through the model: beta = 1 + alpha - x must be positive (x < 1 + alpha)
    if 1 + 0.2 - x <= 0:
        return
    g = GranularLattice(L=L, gamma=5.0, gamma_a=1.0, gamma_b=5.0 * (1 - x + 0.2), T1=1, Ta=1, TL=1)
    lam, _ = g.quasi_toeplitz_eigenpairs()
    assert np.allclose(lam, g.eigen[0], rtol=1e-11)


def test_large_stiff_lattice():
    """L = 2000: eigenvalues over six decades; the covariance still solves eq. (4.5)."""
    g = GranularLattice(L=2000, gamma=5.0, gamma_a=0.0, gamma_b=5.0, T1=1e-3, Ta=0.0, TL=1e-3)
    lam = g.eigen[0]
    assert lam[-1] / lam[0] > 1e5
    sig = g.covariance()
    A = g.drift
    resid = A @ sig + sig @ A - np.diag(g.noise_variances)
    assert np.abs(resid).max() < 1e-12 * g.noise_variances.max()


def test_random_couplings_power_law_and_localisation():
    """E = 0.5 (fig. 4.5–4.6, γ = 5, γ_b = 7): the m⁻² decay survives; the lowest mode is
    delocalised (IPR ∝ L) and the highest localised (IPR independent of L). IPRs averaged over 6
    disorder realisations."""
    g = GranularLattice(L=500, gamma=5.0, gamma_a=0.0, gamma_b=7.0, T1=1e-3, Ta=0.0, TL=0.0, disorder=0.5, seed=11)
    z = g.spatial_correlation(1)
    m = np.arange(10, 101)
    assert np.polyfit(np.log(m), np.log(z[m - 1]), 1)[0] == pytest.approx(-2.0, abs=0.2)
    Ls = np.array([250, 500, 1000, 2000])
    low, high = [], []
    for L in Ls:
        ipr = [inverse_participation_ratio(GranularLattice(L=int(L), gamma=5.0, gamma_a=0.0, gamma_b=7.0, T1=1e-3, Ta=0,
                                                           TL=0, disorder=0.5, seed=s).eigen[1][:, [0, -1]])
               for s in range(6)]
        low.append(np.mean([i[0] for i in ipr]))
        high.append(np.mean([i[1] for i in ipr]))
    assert np.polyfit(np.log(Ls), np.log(low), 1)[0] == pytest.approx(1.0, abs=0.1)
    assert abs(np.polyfit(np.log(Ls), np.log(high), 1)[0]) < 0.1
    lam, ipr = g.ipr()
    centres, D = ipr_density(lam, ipr, bins=20)
    assert D[0] > 10 * D[-1]


def test_autocorrelation_eq_48_and_simulation():
    g = GranularLattice(L=8, gamma=5.0, gamma_a=0.2, gamma_b=7.0, T1=1e-3, Ta=5e-4, TL=2e-3)
    p = g.process()
    t = np.linspace(0, 3, 7)
    for j in (1, 4):
        ref = p.correlation(t)[:, j - 1, j - 1] / p.covariance[j - 1, j - 1]
        assert np.allclose(g.autocorrelation(j, t), ref, atol=1e-12)
    tau = g.correlation_time(4, 0.4)
    assert g.autocorrelation(4, tau) == pytest.approx(0.4, abs=1e-9)
    # direct simulation, step longer than the slowest time; 5σ block-average tolerance
    dt = 2.5 / g.eigen[0][0]
    _, v = g.simulate(40_000, dt, seed=5)
    sig = g.covariance()
    for j in (0, 3, 7):
        x = v[:, j] ** 2
        blocks = x[:40_000].reshape(20, -1).mean(axis=1)
        assert abs(x.mean() - sig[j, j]) < 5 * blocks.std(ddof=1) / np.sqrt(20)


def test_cooling_state_eq_C24():
    L, gamma, ga = 50, 5.0, 0.4
    g = GranularLattice(L=L, gamma=gamma, gamma_a=ga, gamma_b=gamma + ga, T1=0, Ta=0, TL=0)
    assert np.allclose(g.cooling_covariance(0.0), np.eye(L), atol=1e-12)
    t = 0.7
    Pi = np.pi / (L + 1)
    n = np.arange(1, L + 1)
    j, m = 3, 10
    c24 = np.exp(-2 * (2 * gamma + ga) * t) * Pi / np.pi * np.sum(
        np.sin(j * n * Pi) * np.sin(n * m * Pi) * np.exp(4 * gamma * t * np.cos(n * Pi)))
    # eq. C.24 carries Π/π; the orthonormal eigenvectors of eq. 4.9 give 2Π/π: factor 2
    assert g.cooling_covariance(t)[j - 1, m - 1] == pytest.approx(2 * c24, rel=1e-10)


def test_harmonic_extension_equilibrium():
    """Without the noiseless internal viscosity (γ = 0) and at equal temperatures eq. (C.25) is an
    equilibrium chain: ⟨v_i v_j⟩ = T δ_ij and ⟨x_i x_j⟩ = T (k·lap)^{-1} (Boltzmann)."""
    L, T = 6, 0.3
    p = harmonic_lattice(L, gamma=0.0, gamma_a=0.5, gamma_b=2.0, k=3.0, T1=T, Ta=T, TL=T)
    s = p.covariance
    lap = 2 * np.eye(L) - np.eye(L, k=1) - np.eye(L, k=-1)
    assert np.allclose(s[L:, L:], T * np.eye(L), atol=1e-12)
    assert np.allclose(s[:L, :L], T * np.linalg.inv(3.0 * lap), atol=1e-12)
    # the internal viscosity has no thermal noise (sec. 4.1.1): with γ > 0 the bulk is colder
    hot = harmonic_lattice(L, gamma=1.0, gamma_a=0.5, gamma_b=2.0, k=3.0, T1=T, Ta=T, TL=T)
    assert np.all(np.diag(hot.covariance)[L:] < T)

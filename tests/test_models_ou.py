"""Multivariate OU core (app. B) against analytic identities and exact sampling statistics."""
import numpy as np
import pytest
from scipy.integrate import quad

from granrust.models import ModelError, OUProcess, TracerModel, UnstableDriftError


def tracer_like() -> OUProcess:
    # three variables, non-symmetric A, slowest relaxation time ~ 10 (eigenvalues below)
    return TracerModel(tau=0.1, q=1.0, tau1=1.0, q1=0.2, tau2=10.0, q2=0.5, alpha=3.0).process()


def block_se(values: np.ndarray, n_blocks: int = 20) -> float:
    """Standard error of the mean from block averages (blocks much longer than the correlation
    time), an estimate independent of the model."""
    m = values[: values.size // n_blocks * n_blocks].reshape(n_blocks, -1).mean(axis=1)
    return m.std(ddof=1) / np.sqrt(n_blocks)


def test_lyapunov_residual():
    p = tracer_like()
    s = p.covariance
    assert np.allclose(p.A @ s + s @ p.A.T, p.B @ p.B.T, rtol=0, atol=1e-13)
    assert np.all(np.linalg.eigvalsh(s) > 0)


@pytest.mark.parametrize("A", [np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0, 1.0], [-1.0, 0.0]]),
                               np.array([[-0.5]])])
def test_refuses_unstable_drift(A):
    with pytest.raises(UnstableDriftError, match="eigenvalue"):
        OUProcess(A, np.eye(A.shape[0]))


def test_bad_shapes_named():
    with pytest.raises(ModelError, match="B"):
        OUProcess(np.eye(2), np.ones(3))


def test_spectrum_integrates_to_variance_over_4pi():
    p = tracer_like()
    for i in range(3):
        integral = quad(lambda f: p.psd(f, i), 0, np.inf, limit=400, epsabs=0, epsrel=1e-10)[0]
        assert 4 * np.pi * integral == pytest.approx(p.covariance[i, i], rel=1e-7)


def test_spectrum_is_fourier_transform_of_correlation():
    # S(f) = (1/2π) ∫ G(t) e^{-2πift} dt  (eq. B.6), checked at one frequency by quadrature
    p = tracer_like()
    f0 = 0.07
    re = quad(lambda t: p.autocorrelation(t, 0) * np.cos(2 * np.pi * f0 * t), 0, 400, limit=2000)[0]
    assert p.psd(f0, 0) == pytest.approx(2 * re / (2 * np.pi), rel=1e-6)


def test_msd_limits():
    p = tracer_like()
    t = np.array([1e-4, 1e4])
    msd = p.msd(t, 0)
    # ballistic: <x²> t² at short times; diffusive: MSD/t -> 2π S(0)
    assert msd[0] == pytest.approx(p.covariance[0, 0] * t[0] ** 2, rel=1e-3)
    assert msd[1] / t[1] == pytest.approx(2 * np.pi * p.psd(0.0, 0), rel=1e-2)
    assert p.diffusion_coefficient(0) == pytest.approx(np.pi * p.psd(0.0, 0), rel=1e-12)


def test_msd_equals_double_integral_of_vacf():
    p = tracer_like()
    t = 3.0
    ref = 2 * quad(lambda s: (t - s) * p.autocorrelation(s, 0), 0, t, limit=200)[0]
    assert p.msd(t, 0) == pytest.approx(ref, rel=1e-9)


def test_exact_step_branches_agree():
    p = tracer_like()
    # ‖A‖₁ ≈ 13.3: dt = 0.15 uses Van Loan, the identity σ − ΦσΦᵀ must give the same Q
    Phi, Q = p.exact_step(0.15)
    s = p.covariance
    assert np.allclose(Q, s - Phi @ s @ Phi.T, rtol=1e-9, atol=1e-14)


@pytest.mark.parametrize("dt", [0.01, 1.0, 50.0])
def test_sampling_reproduces_covariance_and_msd(dt):
    """Steps from 0.01 to 50 (longer than the slowest time, 1/min Re λ ≈ 9.7). Tolerance: 5 block
    standard errors (a 5σ band: a correct sampler fails it with probability ~1e-6 per check)."""
    p = tracer_like()
    assert 1 / p.eigenvalues.real.min() < 50.0
    n = 200_000
    path = p.sample(n, dt, seed=12345, integrate=True)
    x = path.x
    for i in range(3):
        v = x[:, i] ** 2
        assert abs(v.mean() - p.covariance[i, i]) < 5 * block_se(v)
    # lag-one cross-covariance E[x_{k+1} x_kᵀ] = Φ σ
    Phi, _ = p.exact_step(dt)
    target = Phi @ p.covariance
    for i, j in [(0, 0), (0, 1), (1, 2)]:
        v = x[1:, i] * x[:-1, j]
        assert abs(v.mean() - target[i, j]) < 5 * block_se(v) + 1e-12
    # MSD of the integral over one and over ten steps
    for lag in (1, 10):
        d2 = (path.integral[lag:, 0] - path.integral[:-lag, 0]) ** 2
        assert abs(d2.mean() - p.msd(lag * dt, 0)) < 5 * block_se(d2)


def test_ten_million_steps():
    """Speed requirement of the issue (10⁷ steps in seconds) exercised with a check of the
    variance; tolerance 5 block standard errors."""
    p = tracer_like()
    path = p.sample(10_000_000, 0.05, seed=7)
    v = path.x[:, 0] ** 2
    assert abs(v.mean() - p.covariance[0, 0]) < 5 * block_se(v)


def test_stationary_start_and_given_start():
    p = tracer_like()
    a = p.sample(5, 0.1, seed=1, x0=[1.0, 2.0, 3.0])
    assert np.allclose(a.x[0], [1, 2, 3])
    b = p.sample(5, 0.1, seed=1, x0=[1.0, 2.0, 3.0])
    assert np.array_equal(a.x, b.x)  # deterministic with a seed
    with pytest.raises(ModelError, match="x0"):
        p.sample(5, 0.1, x0=[1.0])
    with pytest.raises(ModelError, match="dt"):
        p.sample(5, -0.1)


def test_correlation_symmetry_eq_B4():
    p = tracer_like()
    t = np.array([0.3, 2.0])
    G = p.correlation(t)
    Gm = p.correlation(-t)
    assert np.allclose(G, np.swapaxes(Gm, -1, -2))
    assert np.allclose(p.correlation(0.0), p.covariance)

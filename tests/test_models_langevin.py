"""Langevin / GLE models (eqs. 1.10–1.28): equipartition, fluxes, FDR and entropy production."""
import numpy as np
import pytest
from scipy.integrate import trapezoid

from granrust.models import (
    GranularBrownian,
    ModelError,
    fdr_response,
    gle_entropy_production,
    gle_exponential,
    langevin,
    two_variable_entropy_production,
    two_variable_tracer,
)


def test_langevin_equipartition_and_einstein():
    p = langevin(M=2.0, gamma=3.0, T=0.5, dim=2)
    assert np.allclose(p.covariance, 0.25 * np.eye(2))  # <V_i²> = T/M
    assert p.diffusion_coefficient(0) == pytest.approx(0.5 / 3.0)  # eq. 1.11, D = T/γ


def test_granular_brownian_temperature_and_flux_balance():
    g = GranularBrownian(M=5.0, gamma_b=1.0, T_b=2.0, gamma_g=3.0, T_g=1.0, restitution=0.6)
    # eq. 1.18 is the temperature of the stationary OU process
    assert g.process().covariance[0, 0] * g.M == pytest.approx(g.tracer_temperature)
    Qb, Qg = g.fluxes()
    assert Qb == pytest.approx(-Qg)  # balance below eq. 1.19
    assert Qb > 0  # the hotter bath injects energy
    # independent check of Q_b: dK/dt contribution of bath b, d γ_b/M (T_b − T_tr) with d = 2
    Ttr = g.tracer_temperature
    assert Qb == pytest.approx(2 * g.gamma_b / g.M * (g.T_b - Ttr))
    eq = GranularBrownian(M=5.0, gamma_b=1.0, T_b=2.0, gamma_g=3.0, T_g=2.0, restitution=1.0)
    assert eq.tracer_temperature == pytest.approx(2.0)
    assert np.allclose(eq.fluxes(), 0.0)


def test_gle_equilibrium_equipartition_and_fdr():
    p = gle_exponential(1.0, 1.5, [0.5, 2.0], [3.0, 0.7], [1.5, 1.5])
    assert np.allclose(p.covariance, 1.5 * np.eye(3), atol=1e-12)
    t = np.linspace(0, 10, 50)
    C, R = fdr_response(p, t)
    assert np.allclose(C, R, atol=1e-12)  # eq. 1.24


def test_gle_reproduces_memory_kernel():
    """Eliminating V_1 must give the kernel eq. (1.21): the response of V to a kick obeys
    R'(t) = −R/τ₀ − ∫₀^t (γ₁/τ₁) e^{−(t−s)/τ₁} R(s) ds; check it on the OU propagator."""
    tau0, g1, tau1 = 1.0, 0.8, 2.0
    p = gle_exponential(tau0, 1.0, [g1], [tau1], [2.0])
    t = np.linspace(0, 8, 4001)
    R = p.propagator(t)[:, 0, 0]
    dR = np.gradient(R, t)
    mem = np.array([trapezoid((g1 / tau1) * np.exp(-(tk - t[: k + 1]) / tau1) * R[: k + 1], t[: k + 1])
                    if k else 0.0 for k, tk in enumerate(t)])
    assert np.allclose(dR[5:-5], (-R / tau0 - mem)[5:-5], atol=2e-5)


def test_gle_entropy_production_eq_127():
    args = (1.0, 1.0, [0.5, 2.0], [3.0, 0.7])
    assert gle_entropy_production(*args, [1.0, 1.0]) == pytest.approx(0.0, abs=1e-14)
    rng = np.random.default_rng(0)
    for _ in range(20):
        temps = rng.uniform(0.2, 3.0, size=2)
        ep = gle_entropy_production(*args, temps)
        assert ep > 0
        # equals the general OU entropy production with V odd and the V_i even
        general = gle_exponential(*args, temps).entropy_production_rate(odd=[True, False, False])
        assert ep == pytest.approx(general, rel=1e-9)


def test_two_variable_model_eq_128():
    args = dict(tau0=0.3, tau1=2.0, gamma1=0.8)
    eq = two_variable_tracer(T0=1.0, T1=1.0, **args)
    assert abs(eq.covariance[0, 1]) < 1e-14
    t = np.linspace(0, 5, 40)
    C, R = fdr_response(eq, t)
    assert np.allclose(C, R, atol=1e-12)
    assert two_variable_entropy_production(T0=1.0, T1=1.0, **args) == pytest.approx(0.0, abs=1e-14)
    neq = two_variable_tracer(T0=1.0, T1=2.5, **args)
    C, R = fdr_response(neq, t)
    assert np.max(np.abs(C - R)) > 1e-2
    ep = two_variable_entropy_production(T0=1.0, T1=2.5, **args)
    assert ep > 0
    assert ep == pytest.approx(neq.entropy_production_rate(odd=[True, False]), rel=1e-9)


def test_errors_name_argument():
    with pytest.raises(ModelError, match="gamma"):
        langevin(1.0, -1.0, 1.0)
    with pytest.raises(ModelError, match="restitution"):
        GranularBrownian(1, 1, 1, 1, 1, restitution=1.5)

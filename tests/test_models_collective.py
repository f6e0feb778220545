"""Models of sec. 3.2: closed forms vs eq. 3.9, the two-variable no-go result, equipartition."""
import numpy as np
import pytest

from granrust.models import (
    OUProcess,
    TracerModel,
    TwoOU,
    UnstableDriftError,
    caged_drift_model,
    itinerant_oscillator,
    psd_stationary_points,
)

# table 3.1, "Γ = 19.5 Tracer Sim." row
TABLE_31 = dict(tau1=9.6e-2, q1=5.7e-3, tau2=1.1e4, q2=2.0e-2, tau=7.3e-4, q=4.4e-1, alpha=5.0)
F = np.logspace(-7, 4, 3000)


def test_eq_B8_equals_eq_39():
    m = TracerModel(**TABLE_31)
    assert np.allclose(m.psd(F), m.process().psd(F, 0), rtol=1e-10, atol=0)
    assert m.psd_zero() == pytest.approx(m.psd(0.0), rel=1e-12)


def test_eq_312_equals_eq_39():
    t2 = TwoOU(tau1=5.8e-3, q1=1.1e-3, tau2=1.1e4, q2=8.1e-4)
    assert np.allclose(t2.psd(F), t2.process().psd(F, [1, 1]), rtol=1e-10, atol=0)
    t = np.logspace(-5, 6, 60)
    assert np.allclose(t2.msd(t), t2.process().msd(t, [1, 1]), rtol=1e-8)
    # with alpha = 0 the tracer model's (Ω1, Ω2) block is eq. 3.11
    m = TracerModel(tau=1e-3, q=1.0, tau1=t2.tau1, q1=t2.q1, tau2=t2.tau2, q2=t2.q2, alpha=0.0)
    assert np.allclose(m.process().psd(F, [0, 1, 1]), t2.psd(F), rtol=1e-10)


def test_no_go_two_variables_property():
    """Sec. 3.2.2: no stable two-variable linear model with independent noises has a PSD with both
    a minimum and a maximum at f > 0 — checked on 800 random stable models, both components."""
    rng = np.random.default_rng(2024)
    f = np.logspace(-5, 5, 1500)
    n_models = 0
    while n_models < 800:
        a, b, c, d = rng.choice([-1, 1], 4) * 10 ** rng.uniform(-2, 2, 4)
        D1, D2 = 10 ** rng.uniform(-2, 2, 2)
        try:
            p = OUProcess(np.array([[a, b], [c, d]]), np.array([D1, D2]))
        except UnstableDriftError:
            continue
        n_models += 1
        for comp in (0, 1):
            fmin, fmax = psd_stationary_points(f, p.psd(f, comp))
            assert not (fmin.size and fmax.size), (a, b, c, d, D1, D2, comp)


def test_three_variable_tracer_has_valley_and_backscattering_peak():
    m = TracerModel(**TABLE_31)
    fmin, fmax = psd_stationary_points(F, m.psd(F))
    assert fmin.size == 1 and fmax.size == 1
    assert fmin[0] < fmax[0]  # low-frequency decay, valley, then the backscattering peak


def test_itinerant_oscillator_equilibrium():
    # equal temperatures: Boltzmann weight of H = Iω²/2 + I0ω0²/2 + k z²/2
    I, g, k, T, I0, g0 = 1.0, 2.0, 3.0, 0.7, 5.0, 0.4
    p = itinerant_oscillator(I, g, k, T, I0, g0, T)
    assert np.allclose(p.covariance, np.diag([T / k, T / I, T / I0]), atol=1e-12)
    # long-time diffusion of θ: MSD/t -> 2π S_ω(0)
    t = 1e6
    assert p.msd(t, 1) / t == pytest.approx(2 * np.pi * p.psd(0.0, 1), rel=1e-3)


def test_caged_drift_model_independent_minimum():
    p = caged_drift_model(A1=5.0, A2=20.0, B=1.0, A0=0.01, B0=1e-4)
    assert p.covariance[2, 2] == pytest.approx(1e-4 / 0.01)  # ω0 is an independent OU
    # late-time superdiffusive crossover: MSD grows faster than linearly between 1/A1 and 1/A0
    t = np.array([10.0, 20.0])
    m = p.msd(t, 1)
    assert m[1] / m[0] > 2.0

"""Driven damped oscillator of sec. 6.4 (eqs. 6.2–6.6)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from granrust.models import (
    fit_kinetic_energy,
    frequency_from_strength,
    kinetic_energy,
    mean_square_velocity,
    peak_condition,
    peak_frequency,
    shaker_strength,
)

FK = 11905 / (2 * np.pi)  # fig. 6.6b: 2π f_k = 11905 s⁻¹
A = 0.026e-3  # m


def numerical_max(a, alpha):
    r = minimize_scalar(lambda lf: -mean_square_velocity(np.exp(lf), A, FK, a, alpha),
                        bounds=(np.log(FK) - 8, np.log(FK) + 0.5), method="bounded",
                        options={"xatol": 1e-12})
    return float(np.exp(r.x))


@pytest.mark.parametrize("a", [0.5, 2.0, 8.0])
def test_numerical_maximum_satisfies_eq_66(a):
    alpha = 2 / 3
    f_num = numerical_max(a, alpha)
    assert abs(peak_condition(f_num, FK, a, alpha)) < 1e-6 * FK**4
    assert f_num == pytest.approx(peak_frequency(FK, a, alpha), rel=1e-6)


def test_maximum_moves_left_with_a_and_sits_at_fk_for_alpha_zero():
    fs = [peak_frequency(FK, a, 2 / 3) for a in (0.5, 1.0, 2.0, 4.0, 8.0)]
    assert np.all(np.diff(fs) < 0)
    assert numerical_max(30.0, 0.0) == pytest.approx(FK, rel=1e-6)
    assert peak_frequency(FK, 30.0, 0.0) == FK


def test_eq_65_against_direct_integration_of_eq_63():
    """Integrate eq. (6.3) (without the constant terms, which only shift z) over 60 periods and
    average ż² over the last 20: the transient has decayed by e^{-60·...} ≪ 1e-6."""
    f, a, alpha = 300.0, 40.0, 2 / 3
    wk = 2 * np.pi * FK
    damp = 4 * np.pi * a * f**alpha
    rhs = lambda t, y: [y[1], -damp * y[1] - wk**2 * y[0] + wk**2 * A * np.cos(2 * np.pi * f * t)]  # noqa: E731
    per = 1 / f
    sol = solve_ivp(rhs, (0, 60 * per), [0.0, 0.0], method="DOP853", rtol=1e-10, atol=1e-16, dense_output=True)
    t = np.linspace(40 * per, 60 * per, 20001)
    v2 = np.mean(sol.sol(t)[1][:-1] ** 2)
    assert v2 == pytest.approx(mean_square_velocity(f, A, FK, a, alpha), rel=1e-3)


def test_fit_round_trip_K_of_S():
    a, alpha, m = 40.0, 0.67, 0.9126
    d = 2e-3
    f = np.geomspace(20, 1300, 25)
    S = shaker_strength(f, A, d)
    K = kinetic_energy(frequency_from_strength(S, A, d), A, FK, a, alpha, m)
    rng = np.random.default_rng(8)
    Kn = K * np.exp(0.02 * rng.standard_normal(K.size))  # 2 % multiplicative noise
    rep = fit_kinetic_energy(frequency_from_strength(S, A, d), Kn, A=A, f_k=FK)
    for name, ref in (("a", a), ("alpha", alpha), ("m_eff", m)):
        val = getattr(rep, name)
        assert abs(val - ref) < 4 * rep.stderr[name] + 0.01 * ref, (name, val, ref)
        assert rep.stderr[name] / ref < 0.2

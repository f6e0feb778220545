r"""Phenomenological models of the rotating tracer and of the collective variable, thesis sec. 3.2
(eqs. 3.5, 3.7, 3.11–3.15 and appendix B.2).

Spectra follow the convention of :mod:`granrust.models.ou` (eq. 3.9, f in Hz,
``∫₀^∞ S df = ⟨ω²⟩/4π``, ``MSD/t → 2π S(0)``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .errors import non_negative as _non_negative
from .errors import positive as _positive
from .ou import OUProcess

__all__ = [
    "itinerant_oscillator",
    "caged_drift_model",
    "TwoOU",
    "TracerModel",
    "psd_stationary_points",
]

_TWO_PI = 2.0 * np.pi


def itinerant_oscillator(I: float, gamma: float, k: float, T: float,
                         I0: float, gamma0: float, T0: float) -> OUProcess:
    """Inertial itinerant oscillator eq. (3.5) as a three-variable OU process.

    Markovian state ``X = (z, ω, ω₀)`` with ``z = θ − θ₀`` (sec. 3.2.2)::

        ż = ω − ω₀
        I ω̇ = −γ ω − k z + sqrt(2γT) η
        I₀ ω̇₀ = −γ₀ ω₀ + k z + sqrt(2γ₀T₀) η₀

    The tracer angle is the integral of component 1 (``process.msd(t, 1)``).
    """
    I, gamma, k = _positive("I", I), _positive("gamma", gamma), _positive("k", k)
    I0, gamma0 = _positive("I0", I0), _positive("gamma0", gamma0)
    T, T0 = _non_negative("T", T), _non_negative("T0", T0)
    A = np.array([[0.0, -1.0, 1.0], [k / I, gamma / I, 0.0], [-k / I0, 0.0, gamma0 / I0]])
    B = np.array([0.0, np.sqrt(2 * gamma * T) / I, np.sqrt(2 * gamma0 * T0) / I0])
    return OUProcess(A, B, names=("z", "omega", "omega0"))


def caged_drift_model(A1: float, A2: float, B: float, A0: float, B0: float) -> OUProcess:
    """Model eq. (3.7) (cage coupled to a slowly drifting, independent minimum) as an OU process.

    State ``X = (z, ω, ω₀)`` with ``z = θ − θ₀``::

        ż = ω − ω₀
        ω̇ = −A₁ ω − A₂ z + sqrt(2B) η
        ω̇₀ = −A₀ ω₀ + sqrt(2B₀) η₀

    (the square root of eq. 3.7a is read as ``sqrt(2B) η``, as in eq. 3.7b).
    """
    A1, A2, A0 = _positive("A1", A1), _positive("A2", A2), _positive("A0", A0)
    B, B0 = _non_negative("B", B), _non_negative("B0", B0)
    A = np.array([[0.0, -1.0, 1.0], [A2, A1, 0.0], [0.0, 0.0, A0]])
    Bm = np.array([0.0, np.sqrt(2 * B), np.sqrt(2 * B0)])
    return OUProcess(A, Bm, names=("z", "omega", "omega0"))


@dataclass(frozen=True)
class TwoOU:
    """Collective variable as the sum of two independent OU processes, eqs. (3.11):
    ``Ω_c = Ω₁ + Ω₂``, ``Ω̇_i = −Ω_i/τ_i + sqrt(2q_i/τ_i) η_i`` with ``τ_i = I_i/γ_i`` and
    ``q_i = T_i/I_i`` (the stationary variance of Ω_i)."""

    tau1: float
    q1: float
    tau2: float
    q2: float

    def __post_init__(self) -> None:
        for name in ("tau1", "q1", "tau2", "q2"):
            _positive(name, getattr(self, name))

    @classmethod
    def from_physical(cls, I1: float, gamma1: float, T1: float, I2: float, gamma2: float, T2: float) -> "TwoOU":
        """From the inertias, drags and temperatures of eqs. (3.11b–c)."""
        return cls(tau1=_positive("I1", I1) / _positive("gamma1", gamma1), q1=T1 / I1,
                   tau2=_positive("I2", I2) / _positive("gamma2", gamma2), q2=T2 / I2)

    @property
    def variance(self) -> float:
        """``⟨Ω_c²⟩ = q₁ + q₂``."""
        return self.q1 + self.q2

    def process(self) -> OUProcess:
        """The OU process of ``(Ω₁, Ω₂)``; Ω_c is the readout ``c = (1, 1)``."""
        mu = np.array([1.0 / self.tau1, 1.0 / self.tau2])
        return OUProcess(np.diag(mu), np.sqrt(2 * np.array([self.q1, self.q2]) * mu), names=("Omega1", "Omega2"))

    def psd(self, f: np.ndarray) -> np.ndarray:
        """Closed form eq. (3.12b): ``S(f) = Σ_i q_i τ_i / (π [1 + (2π f τ_i)²])``."""
        f = np.asarray(f, dtype=float)
        out = np.zeros_like(f)
        for tau, q in ((self.tau1, self.q1), (self.tau2, self.q2)):
            out = out + q * tau / (np.pi * (1.0 + (_TWO_PI * f * tau) ** 2))
        return out

    def msd(self, t: np.ndarray) -> np.ndarray:
        """Closed form eq. (3.12a): ``⟨ΔΘ_c²(t)⟩ = Σ_i 2q_iτ_i t + 2q_iτ_i² (e^{−t/τ_i} − 1)``."""
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        for tau, q in ((self.tau1, self.q1), (self.tau2, self.q2)):
            out = out + 2 * q * tau * t + 2 * q * tau**2 * np.expm1(-t / tau)
        return out

    def vacf(self, t: np.ndarray) -> np.ndarray:
        """``⟨Ω_c(t) Ω_c(0)⟩ = Σ_i q_i e^{−|t|/τ_i}``."""
        t = np.abs(np.asarray(t, dtype=float))
        return self.q1 * np.exp(-t / self.tau1) + self.q2 * np.exp(-t / self.tau2)


@dataclass(frozen=True)
class TracerModel:
    """Three-variable tracer model, eqs. (3.15) (rescaled form of eqs. 3.14)::

        ω̇  = −(ω − Ω₁ − Ω₂)/τ + sqrt(2q/τ) η
        Ω̇₁ = −(Ω₁ + α ω)/τ₁ + sqrt(2q₁/τ₁) η₁
        Ω̇₂ = −Ω₂/τ₂ + sqrt(2q₂/τ₂) η₂

    Eq. (3.14c) is read in the consistent form eq. (3.15c) (the dot on Ω₁ and the position of the
    noise were lost in the extraction, SEED-NOTES item 4). ``α = 0`` gives back eqs. (3.11) for
    ``(Ω₁, Ω₂)``. Drift and noise matrices are those of eq. (B.7).
    """

    tau: float
    q: float
    tau1: float
    q1: float
    tau2: float
    q2: float
    alpha: float

    def __post_init__(self) -> None:
        for name in ("tau", "q", "tau1", "q1", "tau2", "q2"):
            _positive(name, getattr(self, name))
        if not (np.isfinite(self.alpha) and self.alpha > -1.0):
            raise ModelError(f"alpha must be finite and > -1 (stability), got {self.alpha}")

    @classmethod
    def from_physical(cls, I: float, gamma: float, T: float, I1: float, gamma1: float, T1: float,
                      gamma_c: float, I2: float, gamma2: float, T2: float) -> "TracerModel":
        """From the parameters of eqs. (3.14): ``τ_i = I_i/γ_i``, ``q_i = T_i/I_i``,
        ``α = γ_c/γ₁``."""
        return cls(tau=_positive("I", I) / _positive("gamma", gamma), q=T / I,
                   tau1=_positive("I1", I1) / _positive("gamma1", gamma1), q1=T1 / I1,
                   tau2=_positive("I2", I2) / _positive("gamma2", gamma2), q2=T2 / I2,
                   alpha=gamma_c / gamma1)

    def matrices(self) -> tuple:
        """``(A, B)`` of eq. (B.7) for ``X = (ω, Ω₁, Ω₂)``."""
        mu, mu1, mu2 = 1.0 / self.tau, 1.0 / self.tau1, 1.0 / self.tau2
        A = np.array([[mu, -mu, -mu], [self.alpha * mu1, mu1, 0.0], [0.0, 0.0, mu2]])
        B = np.diag(np.sqrt([2 * mu * self.q, 2 * mu1 * self.q1, 2 * mu2 * self.q2]))
        return A, B

    def process(self) -> OUProcess:
        """The OU process of ``(ω, Ω₁, Ω₂)`` (eq. B.7)."""
        A, B = self.matrices()
        return OUProcess(A, B, names=("omega", "Omega1", "Omega2"))

    @property
    def variance(self) -> float:
        """Stationary ``⟨ω²⟩`` from the Lyapunov equation (≈ q when τ ≪ τ₁ and q ≫ q₁,
        sec. 3.2.4)."""
        return float(self.process().covariance[0, 0])

    def psd(self, f: np.ndarray) -> np.ndarray:
        """Closed form eq. (B.8) of the tracer VPSD, ``f̃ = 2πf``, ``μ_α = α μ₁``."""
        w2 = (_TWO_PI * np.asarray(f, dtype=float)) ** 2
        mu, mu1, mu2 = 1.0 / self.tau, 1.0 / self.tau1, 1.0 / self.tau2
        q, q1, q2 = self.q, self.q1, self.q2
        ma = self.alpha * mu1
        num = (w2**2 * q + w2 * (mu1**2 * q + mu1 * mu * q1 + mu2**2 * q + mu2 * mu * q2)
               + mu1**2 * mu2**2 * q + mu1**2 * mu2 * mu * q2 + mu1 * mu2**2 * mu * q1)
        den = (w2**3 + w2**2 * (mu1**2 + mu2**2 + mu**2 - 2 * mu * ma)
               + w2 * (mu1**2 * mu2**2 + mu1**2 * mu**2 + 2 * mu1 * mu**2 * ma + mu2**2 * mu**2
                       - 2 * mu2**2 * mu * ma + mu**2 * ma**2)
               + mu2**2 * mu**2 * (ma + mu1) ** 2)
        return mu / np.pi * num / den

    def msd(self, t: np.ndarray) -> np.ndarray:
        """Tracer MSD ``⟨Δθ²(t)⟩`` (eq. 2.2) from the OU process."""
        return self.process().msd(t, 0)

    def psd_zero(self) -> float:
        """``S(0) = (qτ + q₁τ₁ + q₂τ₂) / (π (1+α)²)`` (eq. B.8 at f = 0)."""
        return (self.q * self.tau + self.q1 * self.tau1 + self.q2 * self.tau2) / (np.pi * (1 + self.alpha) ** 2)


def psd_stationary_points(f: np.ndarray, S: np.ndarray) -> tuple:
    """Interior local minima and maxima of a sampled spectrum ``S(f)`` (sign changes of the
    discrete log-derivative), returned as ``(f_minima, f_maxima)``. Used for the "two stationary
    points" criterion of sec. 3.2.2."""
    f = np.asarray(f, dtype=float)
    d = np.diff(np.log(np.asarray(S, dtype=float)))
    s = np.sign(d)
    nz = s != 0
    idx = np.nonzero(nz)[0]
    s = s[nz]
    change = np.nonzero(np.diff(s))[0]
    fmin, fmax = [], []
    for c in change:
        i = idx[c + 1]  # point between the two slopes
        if s[c] < 0 < s[c + 1]:
            fmin.append(f[i])
        else:
            fmax.append(f[i])
    return np.array(fmin), np.array(fmax)

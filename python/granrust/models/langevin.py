r"""Langevin models of a tracer in a (granular) bath, thesis sec. 1.3–1.4 (eqs. 1.10–1.28).

All are built on :class:`granrust.models.ou.OUProcess` (k_B = 1; spectral convention in
:mod:`granrust.models.ou`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .errors import ModelError
from .errors import non_negative as _non_negative
from .errors import positive as _positive
from .ou import OUProcess

__all__ = [
    "langevin",
    "GranularBrownian",
    "gas_drag",
    "gle_exponential",
    "gle_entropy_production",
    "two_variable_tracer",
    "two_variable_entropy_production",
    "fdr_response",
]


def langevin(M: float, gamma: float, T: float, dim: int = 1) -> OUProcess:
    """Langevin equation eq. (1.10), ``M dV/dt = −γ V + sqrt(2 γ T) η``, per Cartesian component.

    Returns the OU process of the ``dim`` velocity components: ``A = γ/M``,
    ``B = sqrt(2γT)/M``; stationary ``⟨V_i²⟩ = T/M`` and diffusion coefficient ``D = T/γ``
    (eq. 1.11 with γ = 6πμR).
    """
    M = _positive("M", M)
    gamma = _positive("gamma", gamma)
    T = _non_negative("T", T)
    if int(dim) < 1:
        raise ModelError(f"dim must be >= 1, got {dim}")
    eye = np.eye(int(dim))
    return OUProcess(gamma / M * eye, np.sqrt(2.0 * gamma * T) / M * eye)


def gas_drag(chi: float, restitution: float, T_g: float, m: float) -> float:
    """Drag of the granular gas on the intruder below eq. (1.17): ``γ_g = χ(1+α) sqrt(2π T_g m)``."""
    chi = _positive("chi", chi)
    if not 0 <= restitution <= 1:
        raise ModelError(f"restitution must be in [0, 1], got {restitution}")
    return chi * (1.0 + restitution) * np.sqrt(2.0 * np.pi * _non_negative("T_g", T_g) * _positive("m", m))


@dataclass(frozen=True)
class GranularBrownian:
    """Granular Brownian motion eq. (1.17): ``M V̇ = −(γ_b + γ_g) V + sqrt(2(γ_b T_b + D_g)) η``.

    ``D_g = γ_g T'_g`` with the gas "thermostat" temperature ``T'_g = (1+α) T_g / 2``
    (``restitution`` is the α of eq. 1.3). ``dim`` is the space dimension (2 in the thesis).
    """

    M: float
    gamma_b: float
    T_b: float
    gamma_g: float
    T_g: float
    restitution: float
    dim: int = 2

    def __post_init__(self) -> None:
        _positive("M", self.M)
        _non_negative("gamma_b", self.gamma_b)
        _non_negative("gamma_g", self.gamma_g)
        if self.gamma_b + self.gamma_g <= 0:
            raise ModelError("gamma_b + gamma_g must be positive")
        _non_negative("T_b", self.T_b)
        _non_negative("T_g", self.T_g)
        if not 0 <= self.restitution <= 1:
            raise ModelError(f"restitution must be in [0, 1], got {self.restitution}")
        if int(self.dim) < 1:
            raise ModelError(f"dim must be >= 1, got {self.dim}")

    @property
    def gas_temperature(self) -> float:
        """``T'_g = (1+α) T_g / 2`` (text after eq. 1.17)."""
        return 0.5 * (1.0 + self.restitution) * self.T_g

    @property
    def tracer_temperature(self) -> float:
        """Eq. (1.18): ``T_tr = (γ_b T_b + γ_g T'_g)/(γ_b + γ_g)``, so ``⟨V_i²⟩ = T_tr/M``."""
        return (self.gamma_b * self.T_b + self.gamma_g * self.gas_temperature) / (self.gamma_b + self.gamma_g)

    def fluxes(self) -> tuple:
        """Energy injection rates eq. (1.19), ``(Q_b, Q_g)`` with ``Q_x = d γ_x (T_x − T_tr)/M``.

        ``d`` is the space dimension: the printed prefactor 2 of eq. (1.19) is ``d = 2``. The
        balance ``Q_b + Q_g = 0`` holds by eq. (1.18).
        """
        Ttr = self.tracer_temperature
        d = int(self.dim)
        return (d * self.gamma_b * (self.T_b - Ttr) / self.M, d * self.gamma_g * (self.gas_temperature - Ttr) / self.M)

    def process(self) -> OUProcess:
        """The OU process of the ``dim`` velocity components."""
        g = self.gamma_b + self.gamma_g
        noise = 2.0 * (self.gamma_b * self.T_b + self.gamma_g * self.gas_temperature)
        eye = np.eye(int(self.dim))
        return OUProcess(g / self.M * eye, np.sqrt(noise) / self.M * eye)


def gle_exponential(tau0: float, T0: float, gammas: Sequence[float], taus: Sequence[float],
                    temperatures: Sequence[float]) -> OUProcess:
    """GLE eq. (1.20) with kernel eq. (1.21) and noise eq. (1.22), mapped to an OU process.

    State ``v = (V, V_1, …, V_M)`` with the auxiliary variables of eq. (1.25). Consistent form
    implemented (eliminating the ``V_i`` gives back eqs. 1.20–1.22 exactly)::

        dV/dt   = −V/τ₀ + Σ_i sqrt(γ_i/τ_i) V_i + sqrt(2T₀/τ₀) η₀
        dV_i/dt = −V_i/τ_i − sqrt(γ_i/τ_i) V + sqrt(2T_i/τ_i) η_i

    i.e. ``A_ij = δ_ij/τ_j − sqrt(γ_k/τ_k)(δ_i0 − δ_j0)`` with ``k = max(i, j)`` and
    ``B = diag(sqrt(2T_i/τ_i))`` as in the text. Two choices, both forced by consistency:

    * the sign of ``V_i`` is that of eq. (1.28) (``V̇ = … + V_1/τ₀``), i.e. minus the ``V_i`` of
      eq. (1.25). With the sign of eq. (1.25) and the matrix as printed, eq. (1.27) would be
      negative out of equilibrium; with this sign eq. (1.27) as printed equals the general
      entropy production :meth:`OUProcess.entropy_production_rate` (``V`` odd, ``V_i`` even);
    * eq. (1.25) as printed misses a factor sqrt(2) in front of the noise; with it the noise
      correlation is exactly eq. (1.22).

    At ``T_i = T`` for all i, ``σ = T·I`` (equipartition, FDR eq. 1.23).
    """
    tau0 = _positive("tau0", tau0)
    T0 = _non_negative("T0", T0)
    g = np.asarray(gammas, dtype=float).reshape(-1)
    ta = np.asarray(taus, dtype=float).reshape(-1)
    Ti = np.asarray(temperatures, dtype=float).reshape(-1)
    if not (g.size == ta.size == Ti.size):
        raise ModelError("gammas, taus and temperatures must have the same length")
    if np.any(g < 0):
        raise ModelError("gammas must be non-negative")
    if np.any(ta <= 0):
        raise ModelError("taus must be positive")
    if np.any(Ti < 0):
        raise ModelError("temperatures must be non-negative")
    n = g.size + 1
    A = np.zeros((n, n))
    A[0, 0] = 1.0 / tau0
    coupling = np.sqrt(g / ta)
    A[0, 1:] = -coupling
    A[1:, 0] = coupling
    A[np.arange(1, n), np.arange(1, n)] = 1.0 / ta
    B = np.sqrt(2.0 * np.concatenate([[T0 / tau0], Ti / ta]))
    return OUProcess(A, B, names=tuple(["V"] + [f"V{i}" for i in range(1, n)]))


def gle_entropy_production(tau0: float, T0: float, gammas: Sequence[float], taus: Sequence[float],
                           temperatures: Sequence[float]) -> float:
    """Mean entropy production rate eq. (1.27),
    ``⟨Σ̇⟩ = Σ_i sqrt(γ_i/τ_i) (1/T₀ − 1/T_i) ⟨V V_i⟩``, with ``⟨V V_i⟩`` from the stationary
    covariance of :func:`gle_exponential`. Zero iff all temperatures are equal."""
    proc = gle_exponential(tau0, T0, gammas, taus, temperatures)
    g = np.asarray(gammas, dtype=float).reshape(-1)
    ta = np.asarray(taus, dtype=float).reshape(-1)
    Ti = np.asarray(temperatures, dtype=float).reshape(-1)
    if T0 <= 0 or np.any(Ti <= 0):
        raise ModelError("eq. 1.27 needs positive temperatures")
    cov = proc.covariance[0, 1:]
    return float(np.sum(np.sqrt(g / ta) * (1.0 / T0 - 1.0 / Ti) * cov))


def two_variable_tracer(tau0: float, T0: float, tau1: float, T1: float, gamma1: float) -> OUProcess:
    """Two-variable tracer model eq. (1.28), state ``(V, V_1)``, ``α = τ₀/τ₁``::

        dV/dt   = −(V − V_1)/τ₀ + sqrt(2T₀/τ₀) η₀
        dV_1/dt = −V_1/τ₁ − γ₁ α V + sqrt(2 T₁ γ₁ α²) η₁

    At ``T₀ = T₁`` the covariance is diagonal (``⟨V V_1⟩ = 0``) and ``R(t) = C(t)``.
    """
    tau0 = _positive("tau0", tau0)
    tau1 = _positive("tau1", tau1)
    gamma1 = _positive("gamma1", gamma1)
    T0 = _non_negative("T0", T0)
    T1 = _non_negative("T1", T1)
    alpha = tau0 / tau1
    A = np.array([[1.0 / tau0, -1.0 / tau0], [gamma1 * alpha, 1.0 / tau1]])
    B = np.sqrt([2.0 * T0 / tau0, 2.0 * T1 * gamma1 * alpha**2])
    return OUProcess(A, B, names=("V", "V1"))


def two_variable_entropy_production(tau0: float, T0: float, tau1: float, T1: float, gamma1: float) -> float:
    """Entropy production of eq. (1.28), text after it: ``⟨Σ̇⟩ = (1/τ₀)(1/T₀ − 1/T₁) ⟨V V_1⟩``."""
    if T0 <= 0 or T1 <= 0:
        raise ModelError("the entropy production needs positive temperatures T0, T1")
    proc = two_variable_tracer(tau0, T0, tau1, T1, gamma1)
    return float((1.0 / tau0) * (1.0 / T0 - 1.0 / T1) * proc.covariance[0, 1])


def fdr_response(process: OUProcess, t: np.ndarray, i: int = 0) -> tuple:
    """Normalised autocorrelation ``C(t) = ⟨x_i(t) x_i(0)⟩/⟨x_i²⟩`` and response
    ``R(t) = δ⟨x_i(t)⟩/δx_i(0) = [e^{−At}]_ii`` (sec. 1.4.2).

    For a linear process ``R(t) = G(t) σ^{-1}``, hence the decomposition quoted after eq. (1.28):
    ``R(t) = a C(t) + b ⟨x_i(t) x_j(0)⟩`` with ``a = σ_ii (σ^{-1})_ii`` and
    ``b_j = (σ^{-1})_ji``; ``R = C`` when σ is diagonal (equilibrium). Returns ``(C, R)``.
    """
    t = np.asarray(t, dtype=float)
    G = process.correlation(t)
    C = G[..., i, i] / process.covariance[i, i]
    R = process.propagator(t)[..., i, i]
    return C, R

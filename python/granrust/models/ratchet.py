r"""Ratchet models of chapter 5: the stick-slip ratchet eq. (5.3) and the rocked ratchet eq. (5.2).

Stick-slip ratchet (sec. 5.3.1), with ``Δx = x − x₀``::

    ẋ  = −K(Δx) Δx / γ + A cos(2π f t) + sqrt(2D) η
    ẋ₀ = s K(Δx) Δx / γ₀,         K(Δx) = [1 + sign(Δx) ε] k

and the state machine of sec. 5.3.1: high strain (HS) ``Δx > γF*/(k(1+ε))`` or
``Δx < −γF*/(k(1−ε))``, low strain (LS) ``|Δx| < γF*/(Mk)``, medium strain (MS) otherwise;
``s → 1`` (slip) on entering HS, ``s → 0`` (stick) on entering LS, unchanged in MS.
F* is a threshold on the spring *velocity* ``K Δx/γ`` (the HS condition is ``KΔx/γ > F*``), so it
has the units of ẋ; "γ_slip" of fig. 5.6 is γ₀ (SEED-NOTES item 9).

Integrator (stated, as the issue asks): between switching events the dynamics of ``Δx`` is a
linear OU process with periodic forcing, integrated *exactly* over each step of length ``dt``
(exponential propagator, closed-form forcing integral, exact noise covariance, and the exact
integral ``∫Δx dt`` for ``x₀`` drawn jointly with the Wiener increment). Whenever ``Δx`` crosses
a switching threshold (0, the HS or the LS boundary) during a step, the crossing time is located
*inside* the step by root finding on the closed-form path (for ``D > 0`` the noise part of the path
is taken as its Brownian-bridge mean, linear in time), the state is switched there and the rest of
the step is integrated in the new regime. For ``D = 0`` this is exact up to the root tolerance
except for a threshold grazed and re-crossed within a single step, an error that vanishes as
``dt → 0``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.optimize import brentq

from .errors import ModelError
from .ou import SeedLike, as_rng

__all__ = ["StickSlipRatchet", "RatchetRun", "rocked_ratchet"]


@dataclass(frozen=True)
class RatchetRun:
    """Output of a ratchet simulation: recorded times ``t``, positions ``x``, ``x0``, the state
    ``s`` (stick 0 / slip 1), the number of switching events located inside steps, and the mean
    drift velocity of ``x₀`` after the transient."""

    t: np.ndarray
    x: np.ndarray
    x0: np.ndarray
    s: np.ndarray
    n_switches: int
    drift: float


@dataclass(frozen=True)
class StickSlipRatchet:
    """Parameters of eq. (5.3). Defaults are those of fig. 5.6: ``k = 1 s⁻²``, ``γ = 1 s⁻¹``,
    ``f = 2 Hz``, ``γ₀ = 1/500 s⁻¹`` (``γ₀⁻¹ = 500 s``), ``M = 10``, ``F* = 1``."""

    A: float
    epsilon: float
    D: float = 0.0
    k: float = 1.0
    gamma: float = 1.0
    gamma0: float = 1.0 / 500.0
    f: float = 2.0
    F_star: float = 1.0
    M: float = 10.0

    def __post_init__(self) -> None:
        if not -1 < self.epsilon < 1:
            raise ModelError(f"epsilon must be in (-1, 1), got {self.epsilon}")
        for name in ("k", "gamma", "gamma0", "f"):
            if not getattr(self, name) > 0:
                raise ModelError(f"{name} must be positive, got {getattr(self, name)}")
        if self.D < 0:
            raise ModelError(f"D must be non-negative, got {self.D}")
        if self.F_star < 0:
            raise ModelError(f"F_star must be non-negative, got {self.F_star}")
        if not self.M > max(1 + self.epsilon, 1 - self.epsilon):
            raise ModelError(f"M must exceed max(1+ε, 1−ε), got {self.M}")

    @property
    def thresholds(self) -> tuple:
        """``(HS upper, HS lower, LS half-width)``: ``γF*/(k(1+ε))``, ``−γF*/(k(1−ε))``,
        ``γF*/(Mk)``."""
        g, F, k, e = self.gamma, self.F_star, self.k, self.epsilon
        return g * F / (k * (1 + e)), -g * F / (k * (1 - e)), g * F / (self.M * k)

    def simulate(self, t_max: float, dt: float, *, seed: SeedLike = None, t_transient: Optional[float] = None,
                 record_every: int = 1, delta0: float = 0.0) -> RatchetRun:
        """Integrate eq. (5.3) up to ``t_max`` with steps ``dt`` (integrator in the module
        docstring). Initial condition (not given in the thesis): ``x₀ = 0``, ``Δx = delta0``,
        stick state ``s = 0``. The drift is ``(x₀(t_max) − x₀(t_transient))/(t_max − t_transient)``
        (``t_transient`` defaults to ``t_max/5``)."""
        if not (t_max > 0 and dt > 0):
            raise ModelError("t_max and dt must be positive")
        n_steps = int(round(t_max / dt))
        if n_steps < 1:
            raise ModelError("t_max must be at least one step")
        t_tr = t_max / 5 if t_transient is None else float(t_transient)
        if not 0 <= t_tr < t_max:
            raise ModelError(f"t_transient must be in [0, t_max), got {t_tr}")
        rng = as_rng(seed)
        A, om, D = float(self.A), 2 * math.pi * self.f, float(self.D)
        k, e, g, g0 = self.k, self.epsilon, self.gamma, self.gamma0
        hs_up, hs_lo, ls = self.thresholds
        sq2D = math.sqrt(2 * D)

        def rates(s: int, sig: int) -> tuple:
            K = k * (1 + sig * e)
            return K, K / g + s * K / g0

        def P(t: float, c: float) -> float:
            return A * (c * math.cos(om * t) + om * math.sin(om * t)) / (c * c + om * om)

        def noise(h: float, c: float) -> tuple:
            """(ε, ΔW) jointly Gaussian for a step h at rate c."""
            if D == 0:
                return 0.0, 0.0
            z1, z2 = rng.standard_normal(2)
            dW = math.sqrt(h) * z1
            var_e = D * (-math.expm1(-2 * c * h)) / c
            cov = sq2D * (-math.expm1(-c * h)) / c
            mean = cov / h * dW
            cvar = max(var_e - cov * cov / h, 0.0)
            return mean + math.sqrt(cvar) * z2, dW

        t = 0.0
        x0 = 0.0
        d = float(delta0)
        s = 0
        sig = 1 if (d > 0 or (d == 0 and A >= 0)) else -1
        if hs_lo < d < hs_up:
            pass
        else:
            s = 1
        n_rec = n_steps // record_every + 1
        rec_t = np.empty(n_rec)
        rec_x = np.empty(n_rec)
        rec_x0 = np.empty(n_rec)
        rec_s = np.empty(n_rec, dtype=np.int8)
        rec_t[0], rec_x[0], rec_x0[0], rec_s[0] = t, x0 + d, x0, s
        x0_tr = None
        n_sw = 0
        j = 1
        for step in range(1, n_steps + 1):
            t_end = step * dt
            h = t_end - t
            while h > 1e-15 * dt:
                K, c = rates(s, sig)
                E = math.exp(-c * h)
                Pt = P(t, c)
                eps_n, dW = noise(h, c)
                d_new = E * d + P(t + h, c) - E * Pt + eps_n
                # active thresholds in this regime
                thr = [0.0]
                if s == 0:
                    thr.append(hs_up if sig > 0 else hs_lo)
                else:
                    thr.append(ls if sig > 0 else -ls)
                tau, hit = h, None
                for r in thr:
                    if (d - r) * (d_new - r) < 0:
                        def path(u, r=r, c=c, Pt=Pt):
                            return math.exp(-c * u) * (d - Pt) + P(t + u, c) + (u / h) * eps_n - r
                        u = brentq(path, 0.0, h, xtol=1e-14 * max(h, 1e-300), rtol=1e-14)
                        if u < tau:
                            tau, hit = u, r
                if hit is None:
                    integ = (d - d_new + A * (math.sin(om * (t + h)) - math.sin(om * t)) / om + sq2D * dW) / c
                    x0 += s * K / g0 * integ
                    d, t, h = d_new, t + h, 0.0
                else:
                    frac = tau / h
                    d_hit = hit
                    integ = (d - d_hit + A * (math.sin(om * (t + tau)) - math.sin(om * t)) / om + sq2D * frac * dW) / c
                    x0 += s * K / g0 * integ
                    d, t = d_hit, t + tau
                    h = t_end - t
                    n_sw += 1
                    if hit == 0.0:
                        sig = 1 if d_new > 0 else -1
                    elif s == 0:
                        s = 1
                    else:
                        s = 0
            t = t_end
            if x0_tr is None and t >= t_tr:
                x0_tr, t_tr_actual = x0, t
            if step % record_every == 0:
                rec_t[j], rec_x[j], rec_x0[j], rec_s[j] = t, x0 + d, x0, s
                j += 1
        drift = (x0 - x0_tr) / (t - t_tr_actual) if t > t_tr_actual else float("nan")
        return RatchetRun(t=rec_t[:j], x=rec_x[:j], x0=rec_x0[:j], s=rec_s[:j], n_switches=n_sw, drift=float(drift))


def rocked_ratchet(A: float, D: float, *, V0: float = 1.0, k_tilde: float = 1.0, f: float = 0.1,
                   t_max: float = 1000.0, dt: float = 1e-2, n_particles: int = 100, seed: SeedLike = None,
                   t_transient: Optional[float] = None) -> float:
    """Rocked ratchet eq. (5.2), ``ẋ = −∂_x[V(x) + x A sin(2πft)] + ξ`` with
    ``V(x) = V₀[sin(k̃x) + ¼ sin(2k̃x)]`` and ``⟨ξξ'⟩ = 2Dδ``.

    Integrator: Euler–Maruyama with fixed step ``dt`` on an ensemble of ``n_particles``
    independent particles started uniformly over one period of V. Returns the mean drift velocity
    ``⟨x(t_max) − x(t_tr)⟩/(t_max − t_tr)`` (``t_tr`` defaults to ``t_max/5``).
    """
    if not (dt > 0 and t_max > 0):
        raise ModelError("dt and t_max must be positive")
    if D < 0:
        raise ModelError(f"D must be non-negative, got {D}")
    rng = as_rng(seed)
    n = int(round(t_max / dt))
    n_tr = int(round((t_max / 5 if t_transient is None else t_transient) / dt))
    x = rng.uniform(0, 2 * np.pi / k_tilde, size=int(n_particles))
    x_tr = x.copy()
    amp = math.sqrt(2 * D * dt)
    for i in range(n):
        t = i * dt
        force = -V0 * k_tilde * (np.cos(k_tilde * x) + 0.5 * np.cos(2 * k_tilde * x)) - A * math.sin(2 * math.pi * f * t)
        x = x + force * dt
        if D > 0:
            x = x + amp * rng.standard_normal(x.size)
        if i + 1 == n_tr:
            x_tr = x.copy()
    return float(np.mean(x - x_tr) / ((n - n_tr) * dt))

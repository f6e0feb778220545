r"""General multivariate Ornstein–Uhlenbeck process (thesis appendix B).

The process is eq. (B.1),

.. math::  d\mathbf X = -\hat A\,\mathbf X\,dt + \hat B\,d\mathbf W ,

with ``A`` an ``n × n`` drift matrix whose eigenvalues all have a positive real part (otherwise
there is no stationary state and :class:`OUProcess` refuses it) and ``B`` an ``n × m`` noise matrix;
``dW`` are ``m`` independent Wiener increments (``⟨η_i(t) η_j(t')⟩ = δ_ij δ(t − t')``).

Spectral convention (shared with :mod:`granrust.analysis`)
---------------------------------------------------------
The power spectral density is the one of eqs. (2.1), (3.6) and (3.9): for a signal ``x(t)``
sampled over a duration ``T``,

.. math::  S(f) = \lim_{T\to\infty} \frac{1}{2\pi T}
           \Big\langle\Big|\int_0^T x(t)\, e^{2\pi i f t}\,dt\Big|^2\Big\rangle
           = \frac{1}{2\pi}\int_{-\infty}^{\infty} C(\tau)\,e^{-2\pi i f\tau}\,d\tau ,

where ``C(τ) = ⟨x(t+τ) x(t)⟩`` is the stationary autocorrelation; for the OU process the matrix
form is eq. (3.9), ``Ŝ(f) = (1/2π) (A + 2πi f)^{-1} B Bᵀ (Aᵀ − 2πi f)^{-1}``.

* ``f`` is an ordinary frequency in Hz (cycles per unit time), **not** an angular frequency.
* Spectra are evaluated on the one-sided domain ``f ≥ 0`` as in eqs. (3.6)/(3.9), but *without*
  folding the negative frequencies (no factor 2): ``S(-f) = S(f)*``.
* Hence ``∫₀^∞ S_ii(f) df = ⟨x_i²⟩ / (4π)`` — the sentence of sec. 3.2.4 stating
  ``∫₀^∞ S df = ⟨ω²⟩`` is off by this factor (SEED-NOTES item 3) — and, for the integral
  ``θ(t) = ∫₀^t x dt'``, ``lim_{t→∞} ⟨Δθ²(t)⟩ / t = 2π S(0)`` (text after eq. 2.2).

Sampling uses the exact discretisation (``Φ = exp(−A Δt)`` and the exact step covariance), so any
step, including steps longer than the slowest relaxation time, is stable and unbiased.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Optional, Sequence, Union

import numpy as np
import scipy.linalg as sla
from scipy.signal import lfilter

from .errors import ModelError, UnstableDriftError

__all__ = [
    "OUProcess",
    "OUPath",
    "as_rng",
    "stationary_covariance",
    "psd_factor_sqrt",
]

ArrayLike = Union[np.ndarray, float, list]
SeedLike = Union[int, np.random.Generator, None]

_TWO_PI = 2.0 * np.pi


def as_rng(seed: SeedLike) -> np.random.Generator:
    """Return a numpy Generator from an int seed, a Generator (returned as is) or None."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)


def stationary_covariance(A: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Solve the Lyapunov equation eq. (B.5)/(4.5), ``A σ + σ Aᵀ = D`` with ``D = B Bᵀ``.

    Uses :func:`scipy.linalg.solve_continuous_lyapunov` (Bartels–Stewart); the result is
    symmetrised.
    """
    sigma = sla.solve_continuous_lyapunov(A, D)
    return 0.5 * (sigma + sigma.T)


def psd_factor_sqrt(M: np.ndarray) -> np.ndarray:
    """A factor ``L`` with ``L Lᵀ = M`` for a symmetric positive *semi*-definite ``M``.

    Eigenvalues below round-off (``≤ 0``) are clipped to zero, so singular covariances (noise-free
    components, e.g. positions) are handled, unlike a Cholesky factorisation.
    """
    M = 0.5 * (M + M.T)
    w, V = np.linalg.eigh(M)
    w = np.clip(w, 0.0, None)
    return V * np.sqrt(w)


def _as_times(t: ArrayLike, name: str = "t") -> np.ndarray:
    arr = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{name} must be finite")
    return arr


def _readout(c: Union[int, ArrayLike, None], n: int) -> np.ndarray:
    """Component index (int) or weight vector -> weight vector of length n."""
    if c is None:
        c = 0
    if isinstance(c, (int, np.integer)):
        if not 0 <= int(c) < n:
            raise ModelError(f"component index {c} out of range for a {n}-dimensional process")
        vec = np.zeros(n)
        vec[int(c)] = 1.0
        return vec
    vec = np.asarray(c, dtype=float).reshape(-1)
    if vec.shape != (n,):
        raise ModelError(f"readout weights must have length {n}, got shape {vec.shape}")
    return vec


@dataclass(frozen=True)
class OUPath:
    """A sampled trajectory: times ``t`` (N+1,), states ``x`` (N+1, n) and, if requested, the exact
    time integral ``integral[k] = ∫₀^{t_k} X dt`` (N+1, n) (e.g. the angle θ of an angular
    velocity ω)."""

    t: np.ndarray
    x: np.ndarray
    integral: Optional[np.ndarray] = None


@dataclass(frozen=True, eq=False)
class OUProcess:
    """Multivariate OU process ``dX = −A X dt + B dW`` (eq. B.1).

    Parameters
    ----------
    A:
        ``n × n`` drift matrix; every eigenvalue must have a strictly positive real part
        (:class:`UnstableDriftError` otherwise).
    B:
        ``n × m`` noise matrix (a 1-D array is taken as a diagonal).
    names:
        optional component names, for reports.

    See the module docstring for the spectral normalisation.
    """

    A: np.ndarray
    B: np.ndarray
    names: Optional[tuple] = field(default=None)

    def __post_init__(self) -> None:
        A = np.array(self.A, dtype=float)
        if A.ndim == 0:
            A = A.reshape(1, 1)
        B = np.array(self.B, dtype=float)
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ModelError(f"A must be a square matrix, got shape {A.shape}")
        n = A.shape[0]
        if B.ndim == 0:
            B = B.reshape(1, 1)
        if B.ndim == 1:
            if B.shape[0] != n:
                raise ModelError(f"B given as a diagonal must have length {n}, got {B.shape[0]}")
            B = np.diag(B)
        if B.ndim != 2 or B.shape[0] != n:
            raise ModelError(f"B must have {n} rows, got shape {B.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            raise ModelError("A and B must be finite")
        eig = np.linalg.eigvals(A)
        scale = max(np.abs(eig).max(), np.finfo(float).tiny)
        worst = eig[np.argmin(eig.real)]
        if worst.real <= 1e-13 * scale:
            raise UnstableDriftError(
                f"A is not stable: eigenvalue {worst:.6g} has non-positive real part, so "
                "dX = -A X dt + B dW has no stationary state"
            )
        if self.names is not None and len(self.names) != n:
            raise ModelError(f"names must have {n} entries, got {len(self.names)}")
        A.setflags(write=False)
        B.setflags(write=False)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)

    # ------------------------------------------------------------------ basic matrices
    @property
    def dim(self) -> int:
        """Number of variables n."""
        return self.A.shape[0]

    @cached_property
    def diffusion(self) -> np.ndarray:
        """``B Bᵀ`` (twice the diffusion matrix)."""
        return self.B @ self.B.T

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A (inverse relaxation times), sorted by real part."""
        ev = np.linalg.eigvals(self.A)
        return ev[np.argsort(ev.real)]

    @cached_property
    def covariance(self) -> np.ndarray:
        """Stationary covariance σ from the Lyapunov equation ``A σ + σ Aᵀ = B Bᵀ`` (eq. B.5)."""
        return stationary_covariance(self.A, self.diffusion)

    @cached_property
    def _eig(self):
        ev, V = np.linalg.eig(self.A)
        cond = np.linalg.cond(V)
        if not np.isfinite(cond) or cond > 1e4:
            return None
        return ev, V, np.linalg.inv(V)

    # ------------------------------------------------------------------ propagators
    def propagator(self, t: ArrayLike) -> np.ndarray:
        """``exp(−A t)`` for each entry of ``t`` (shape ``t.shape + (n, n)``); this is also the
        linear response matrix ``R(t)`` of the mean to an impulsive perturbation of ``X(0)``."""
        t = _as_times(t)
        flat = t.reshape(-1)
        out = np.empty((flat.size, self.dim, self.dim))
        eig = self._eig
        if eig is not None:
            ev, V, Vinv = eig
            E = np.exp(-np.multiply.outer(flat, ev))  # (nt, n)
            out[:] = np.real(np.einsum("ij,tj,jk->tik", V, E, Vinv))
        else:
            for k, tk in enumerate(flat):
                out[k] = sla.expm(-self.A * tk)
        return out.reshape(t.shape + (self.dim, self.dim))

    response = propagator

    def correlation(self, t: ArrayLike) -> np.ndarray:
        """Stationary correlation matrix ``G(t) = ⟨X(s+t) X(s)ᵀ⟩`` of eq. (B.4):
        ``exp(−A t) σ`` for ``t ≥ 0`` and ``σ exp(−Aᵀ |t|)`` for ``t < 0``."""
        t = _as_times(t)
        P = self.propagator(np.abs(t))
        sig = self.covariance
        pos = P @ sig
        neg = np.swapaxes(pos, -1, -2)  # σ exp(-Aᵀ|t|) = (exp(-A|t|) σ)ᵀ
        return np.where((t >= 0)[..., None, None], pos, neg)

    def autocorrelation(self, t: ArrayLike, c: Union[int, ArrayLike, None] = 0) -> np.ndarray:
        """``⟨y(s+t) y(s)⟩`` of the readout ``y = c·X`` (``c`` an index or a weight vector);
        e.g. the velocity autocorrelation (VACF) of a velocity component (eq. B.4)."""
        vec = _readout(c, self.dim)
        G = self.correlation(t)
        return np.einsum("i,...ij,j->...", vec, G, vec)

    vacf = autocorrelation

    # ------------------------------------------------------------------ spectra
    def spectrum(self, f: ArrayLike) -> np.ndarray:
        """Spectral matrix eq. (3.9), ``Ŝ(f) = (1/2π)(A + 2πi f)^{-1} B Bᵀ (Aᵀ − 2πi f)^{-1}``,
        for ``f`` in Hz; shape ``f.shape + (n, n)``, complex Hermitian. Normalisation: see the
        module docstring (``∫₀^∞ S_ii df = ⟨x_i²⟩/4π``)."""
        f = _as_times(f, "f")
        flat = f.reshape(-1)
        n = self.dim
        M = self.A[None, :, :] + 1j * _TWO_PI * flat[:, None, None] * np.eye(n)[None]
        D = np.broadcast_to(self.diffusion.astype(complex), M.shape)
        Y = np.linalg.solve(M, D)  # M^{-1} D
        S = np.linalg.solve(M, np.conj(np.swapaxes(Y, -1, -2)))  # M^{-1} D M^{-H}
        return (S / _TWO_PI).reshape(f.shape + (n, n))

    def psd(self, f: ArrayLike, c: Union[int, ArrayLike, None] = 0) -> np.ndarray:
        """Power spectral density ``cᵀ Ŝ(f) c`` of the readout ``y = c·X`` (eq. 3.9), real."""
        vec = _readout(c, self.dim)
        S = self.spectrum(f)
        return np.real(np.einsum("i,...ij,j->...", vec, S, vec))

    # ------------------------------------------------------------------ displacement
    def _double_integral(self, t: np.ndarray) -> np.ndarray:
        """``∫₀^t (t−s) exp(−A s) ds`` for each t, via the exponential of a block matrix (exact,
        no cancellation at small t, no overflow at large t)."""
        n = self.dim
        Z = np.zeros((3 * n, 3 * n))
        Z[:n, :n] = -self.A
        Z[:n, n:2 * n] = np.eye(n)
        Z[n:2 * n, 2 * n:] = np.eye(n)
        out = np.empty((t.size, n, n))
        for k, tk in enumerate(t.reshape(-1)):
            out[k] = sla.expm(Z * tk)[:n, 2 * n:]
        return out.reshape(t.shape + (n, n))

    def msd(self, t: ArrayLike, c: Union[int, ArrayLike, None] = 0) -> np.ndarray:
        """Mean squared displacement of ``θ(t) = ∫₀^t c·X dt'`` in the stationary state, eq. (2.2):
        ``⟨Δθ²(t)⟩ = 2 ∫₀^t (t−s) C(s) ds = 2 cᵀ [∫₀^t (t−s) e^{−As} ds] σ c``.

        The matrix integral is ``V diag(t² φ(λt)) V⁻¹`` with ``φ(z) = (z − 1 + e^{−z})/z²``
        (series for small z) when A is well diagonalisable, else the exponential of a block
        matrix; both are free of cancellation at small t and of overflow at large t."""
        t = _as_times(t)
        if np.any(t < 0):
            raise ModelError("t must be non-negative for the MSD")
        vec = _readout(c, self.dim)
        eig = self._eig
        if eig is None:
            J = self._double_integral(t)
            return 2.0 * np.einsum("i,...ij,jk,k->...", vec, J, self.covariance, vec)
        ev, V, Vinv = eig
        z = np.multiply.outer(t.reshape(-1), ev)
        small = np.abs(z) < 1e-3
        zs = np.where(small, 1.0, z)
        phi = np.where(small, 0.5 - z / 6 + z**2 / 24, (zs + np.expm1(-zs)) / zs**2)
        left = vec @ V  # cᵀ V
        right = Vinv @ (self.covariance @ vec)  # V⁻¹ σ c
        out = 2.0 * np.real((phi * (left * right)[None, :]).sum(axis=1)) * t.reshape(-1) ** 2
        return out.reshape(t.shape)

    def diffusion_coefficient(self, c: Union[int, ArrayLike, None] = 0) -> float:
        """``lim MSD/(2t) = cᵀ A^{-1} σ c = π S(0)`` for the integral of ``c·X``."""
        vec = _readout(c, self.dim)
        return float(vec @ np.linalg.solve(self.A, self.covariance) @ vec)

    # ------------------------------------------------------------------ thermodynamics
    def entropy_production_rate(self, odd: Optional[Sequence[bool]] = None) -> float:
        """Mean entropy production rate (k_B = 1) of the stationary state.

        With the time-reversal parities ``ε = diag(±1)`` (``odd[i]`` true for a variable that
        changes sign under time reversal, e.g. a velocity coupled to a memory force), the drift
        splits into an irreversible part ``A_irr = (A + εAε)/2`` and a reversible one; then
        ``⟨Σ̇⟩ = ⟨vᵀ D^{-1} v⟩`` with ``v(x) = (D σ^{-1} − A_irr) x`` and ``D = B Bᵀ/2`` (standard
        result for linear diffusions, e.g. Spinney & Ford 2012; the general form behind eq. 1.27,
        which is this formula with the tracer velocity odd and the auxiliary variables even).
        Requires an invertible ``B Bᵀ``.
        """
        n = self.dim
        D = 0.5 * self.diffusion
        if np.linalg.matrix_rank(D) < n:
            raise ModelError("entropy_production_rate needs noise on every variable (B Bᵀ invertible)")
        if odd is None:
            eps = np.ones(n)
        else:
            if len(odd) != n:
                raise ModelError(f"odd must have {n} entries, got {len(odd)}")
            eps = np.where(np.asarray(odd, dtype=bool), -1.0, 1.0)
        A_irr = 0.5 * (self.A + eps[:, None] * self.A * eps[None, :])
        sig = self.covariance
        K = D @ np.linalg.inv(sig) - A_irr
        return float(np.trace(K.T @ np.linalg.solve(D, K) @ sig))

    # ------------------------------------------------------------------ exact discretisation
    def exact_step(self, dt: float) -> tuple:
        """``(Φ, Q)`` with ``Φ = exp(−A Δt)`` and ``Q = ∫₀^Δt e^{−As} B Bᵀ e^{−Aᵀs} ds`` the exact
        step covariance, so ``X_{k+1} = Φ X_k + N(0, Q)`` (eq. B.2). Q is computed by Van Loan's
        block exponential when ``‖A‖Δt ≤ 2`` (no cancellation) and as ``σ − Φ σ Φᵀ`` otherwise
        (no overflow)."""
        dt = float(dt)
        if not dt > 0 or not np.isfinite(dt):
            raise ModelError(f"dt must be positive and finite, got {dt}")
        n = self.dim
        Phi = sla.expm(-self.A * dt)
        if np.linalg.norm(self.A, 1) * dt <= 2.0:
            M = np.zeros((2 * n, 2 * n))
            M[:n, :n] = -self.A
            M[:n, n:] = self.diffusion
            M[n:, n:] = self.A.T
            F = sla.expm(M * dt)
            Q = F[:n, n:] @ F[:n, :n].T
        else:
            sig = self.covariance
            Q = sig - Phi @ sig @ Phi.T
        return Phi, 0.5 * (Q + Q.T)

    def sample(
        self,
        n_steps: int,
        dt: float,
        *,
        seed: SeedLike = None,
        x0: Optional[ArrayLike] = None,
        integrate: bool = False,
        chunk: int = 1 << 18,
    ) -> OUPath:
        """Sample ``n_steps`` exact steps of length ``dt`` (eq. B.2), stable and unbiased for any
        ``dt``.

        ``x0=None`` starts from the stationary distribution ``N(0, σ)``. With ``integrate=True``
        the exact integral ``∫ X dt`` is returned too: the Wiener increment ``ΔW`` of each step is
        drawn jointly with the state noise and ``∫_step X dt = A^{-1}(X_k − X_{k+1} + B ΔW)``.

        The recursion ``X_{k+1} = Φ X_k + ξ_k`` is run in the Schur basis of Φ, one
        :func:`scipy.signal.lfilter` call per component and per chunk, so 10⁷ steps of a
        three-variable model take a few seconds.
        """
        n_steps = int(n_steps)
        if n_steps < 1:
            raise ModelError(f"n_steps must be >= 1, got {n_steps}")
        rng = as_rng(seed)
        n, m = self.B.shape
        Phi, Q = self.exact_step(dt)
        if integrate:
            Ainv = np.linalg.inv(self.A)
            K = Ainv @ (np.eye(n) - Phi) @ self.B  # Cov(ξ, ΔW)
            Lq = psd_factor_sqrt(Q - K @ K.T / dt)
        else:
            Lq = psd_factor_sqrt(Q)
        if x0 is None:
            x_init = psd_factor_sqrt(self.covariance) @ rng.standard_normal(n)
        else:
            x_init = np.asarray(x0, dtype=float).reshape(-1)
            if x_init.shape != (n,):
                raise ModelError(f"x0 must have length {n}, got shape {x_init.shape}")

        symmetric = np.allclose(self.A, self.A.T, rtol=0, atol=1e-14 * np.abs(self.A).max())
        if symmetric:
            lam, U = np.linalg.eigh(0.5 * (self.A + self.A.T))
            T = np.diag(np.exp(-lam * dt))
            U = U.astype(float)
        else:
            T, U = sla.schur(Phi.astype(complex), output="complex")
        diag_T = np.diag(T)
        strict = np.triu(T, 1)
        coupled = np.abs(strict).max() > 0 if n > 1 else False
        dtype = float if symmetric else complex

        x = np.empty((n_steps + 1, n))
        x[0] = x_init
        integral = np.empty((n_steps + 1, n)) if integrate else None
        if integrate:
            integral[0] = 0.0
        y_last = (np.conj(U).T @ x_init).astype(dtype)
        done = 0
        while done < n_steps:
            nc = min(chunk, n_steps - done)
            xi = rng.standard_normal((nc, n)) @ Lq.T
            if integrate:
                dW = rng.standard_normal((nc, m)) * np.sqrt(dt)
                xi = xi + dW @ K.T / dt
            w = xi @ np.conj(U)  # rows: Uᴴ ξ_k
            y = np.empty((nc, n), dtype=dtype)
            for i in range(n - 1, -1, -1):
                u = w[:, i]
                if coupled and i < n - 1:
                    prev = np.concatenate([y_last[None, i + 1:], y[:-1, i + 1:]], axis=0)
                    u = u + prev @ strict[i, i + 1:]
                y[:, i] = lfilter([1.0], [1.0, -diag_T[i]], u, zi=[diag_T[i] * y_last[i]])[0]
            xs = np.real(y @ U.T)
            x[done + 1:done + 1 + nc] = xs
            if integrate:
                x_prev = x[done:done + nc]
                incr = (x_prev - xs + dW @ self.B.T) @ Ainv.T
                integral[done + 1:done + 1 + nc] = integral[done] + np.cumsum(incr, axis=0)
            y_last = y[-1]
            done += nc
        t = dt * np.arange(n_steps + 1)
        return OUPath(t=t, x=x, integral=integral)

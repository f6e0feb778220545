r"""Fits of the collective-variable and tracer models to measured spectra (thesis sec. 3.2.3–3.2.5,
table 3.1).

Method (as in the thesis): least squares on the *log* of a log-binned spectrum, optionally joined
by the log of the MSD; positivity of every parameter by fitting its logarithm; ``q`` may be fixed
to the measured variance of ω (sec. 3.2.5). Starting guesses are read off the data (plateau
levels, half-drop, valley and peak frequencies, the high-frequency ``f^-2`` tail) and a few
starts around them are tried; the best is kept.

Statistics: for a raw periodogram the ordinates are independent ``S(f)·E`` with ``E ~ Exp(1)``
(χ² with 2 degrees of freedom). The mean of ``n`` of them in a bin has
``E[log mean] = log S + ψ(n) − log n`` and ``Var[log mean] = ψ'(n)``, so with
``raw_periodogram=True`` the binned log spectrum is bias-corrected and weighted by
``1/sqrt(ψ'(n))``; the reduced χ² is then ≈ 1 for a correct model and the parameter uncertainties
(from the Jacobian, scaled by the reduced χ²) are meaningful. For an already averaged spectrum
(Welch) pass ``raw_periodogram=False`` (weights ``sqrt(n)``, no correction).

Spectra are in the convention of :mod:`granrust.models.ou` (eq. 3.9, f in Hz).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np
from scipy.integrate import trapezoid
from scipy.optimize import least_squares
from scipy.special import digamma, polygamma

from .collective import TracerModel, TwoOU
from .errors import FitError

__all__ = ["FitReport", "log_bin_spectrum", "fit_two_ou", "fit_tracer"]

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class FitReport:
    """Result of a spectral fit.

    ``params``/``stderr`` map parameter names to values and 1-σ uncertainties (``nan`` for fixed
    parameters, listed in ``fixed``); ``model`` is the fitted :class:`TwoOU` or
    :class:`TracerModel`; ``f``, ``S``, ``counts`` are the log-binned data used and ``S_fit`` the
    fitted curve on ``f``; ``chi2_red`` is the weighted reduced χ² of the spectral part;
    ``unidentified`` lists the free parameters along an exactly flat direction of the cost (their
    ``stderr`` is ``inf``), see :func:`fit_tracer`. ``starts`` are the data-derived starting
    points tried.
    """

    model_name: str
    params: Dict[str, float]
    stderr: Dict[str, float]
    fixed: Tuple[str, ...]
    model: object
    f: np.ndarray
    S: np.ndarray
    counts: np.ndarray
    S_fit: np.ndarray
    chi2_red: float
    success: bool
    message: str
    n_starts: int
    msd_t: Optional[np.ndarray] = None
    msd: Optional[np.ndarray] = None
    msd_fit: Optional[np.ndarray] = None
    starts: Tuple[Dict[str, float], ...] = field(default=())
    unidentified: Tuple[str, ...] = field(default=())

    def curve(self, f: np.ndarray) -> np.ndarray:
        """The fitted spectrum at arbitrary frequencies."""
        return self.model.psd(np.asarray(f, dtype=float))


def log_bin_spectrum(f: np.ndarray, S: np.ndarray, bins_per_decade: int = 10,
                     f_min: Optional[float] = None, f_max: Optional[float] = None) -> tuple:
    """Log-bin a spectrum: returns ``(f_c, S_mean, counts)`` with ``f_c`` the geometric mean of the
    frequencies of a bin and ``S_mean`` the arithmetic mean of its ordinates (unbiased for a
    periodogram). Frequencies ``≤ 0`` and empty bins are dropped."""
    f = np.asarray(f, dtype=float).reshape(-1)
    S = np.asarray(S, dtype=float).reshape(-1)
    if f.shape != S.shape:
        raise FitError(f"f and S must have the same shape, got {f.shape} and {S.shape}")
    if bins_per_decade < 1:
        raise FitError(f"bins_per_decade must be >= 1, got {bins_per_decade}")
    keep = (f > 0) & np.isfinite(S)
    if f_min is not None:
        keep &= f >= f_min
    if f_max is not None:
        keep &= f <= f_max
    f, S = f[keep], S[keep]
    if f.size == 0:
        raise FitError("no positive frequencies in the requested range")
    lf = np.log10(f)
    lo = np.floor(lf.min() * bins_per_decade) / bins_per_decade
    edges = np.arange(lo, lf.max() + 1.0 / bins_per_decade + 1e-12, 1.0 / bins_per_decade)
    idx = np.clip(np.searchsorted(edges, lf, side="right") - 1, 0, edges.size - 2)
    counts = np.bincount(idx, minlength=edges.size - 1)
    sum_lf = np.bincount(idx, weights=lf, minlength=edges.size - 1)
    sum_S = np.bincount(idx, weights=S, minlength=edges.size - 1)
    nz = counts > 0
    return 10 ** (sum_lf[nz] / counts[nz]), sum_S[nz] / counts[nz], counts[nz]


# ---------------------------------------------------------------------- generic engine
def _prepare(f, S, bins_per_decade, f_min, f_max, raw_periodogram):
    fb, Sb, nb = log_bin_spectrum(f, S, bins_per_decade, f_min, f_max)
    if np.any(Sb <= 0):
        raise FitError("the binned spectrum must be positive to fit its logarithm")
    y = np.log(Sb)
    if raw_periodogram:
        y = y - (digamma(nb) - np.log(nb))
        w = 1.0 / np.sqrt(polygamma(1, nb))
    else:
        w = np.sqrt(nb.astype(float))
    return fb, Sb, nb, y, w


def _run(names: Sequence[str], fixed: Dict[str, float], build: Callable[[Dict[str, float]], object],
         fb, y, w, starts: Sequence[Dict[str, float]], msd_data, msd_weight: float, model_name: str,
         Sb, nb) -> FitReport:
    free = [n for n in names if n not in fixed]
    m = fb.size
    if m <= len(free):
        raise FitError(f"{m} spectral bins are not enough to fit {len(free)} parameters")
    if msd_data is not None:
        t_m, msd_m = (np.asarray(a, dtype=float).reshape(-1) for a in msd_data)
        ok = (t_m > 0) & (msd_m > 0)
        t_m, msd_m = t_m[ok], msd_m[ok]
        y_m = np.log(msd_m)

    def params_of(x):
        p = dict(fixed)
        p.update({n: float(np.exp(np.clip(v, -230.0, 230.0))) for n, v in zip(free, x)})
        return p

    def residuals(x, with_msd=True):
        p = params_of(x)
        try:
            model = build(p)
        except (ValueError, OverflowError):
            return np.full(m + (t_m.size if msd_data is not None and with_msd else 0), 1e6)
        with np.errstate(all="ignore"):
            r = w * (np.log(model.psd(fb)) - y)
        if not np.all(np.isfinite(r)):
            return np.full(m + (t_m.size if msd_data is not None and with_msd else 0), 1e6)
        if msd_data is not None and with_msd:
            r = np.concatenate([r, msd_weight * (np.log(model.msd(t_m)) - y_m)])
        return r

    best = None
    used = []
    for start in starts:
        x0 = np.log([max(start[n], 1e-300) for n in free])
        if not np.all(np.isfinite(residuals(x0))):
            continue
        used.append({n: start[n] for n in free})
        res = least_squares(residuals, x0, method="trf", jac="3-point", max_nfev=4000,
                            kwargs={"with_msd": False})
        if best is None or res.cost < best.cost:
            best = res
    if best is None:
        raise FitError("no valid starting point could be built from the data")
    # multi-start on the spectrum alone, then (if an MSD is given) the joint refinement
    if msd_data is not None:
        best = least_squares(residuals, best.x, method="trf", jac="3-point", max_nfev=4000)
    p = params_of(best.x)
    model = build(p)
    r_spec = best.fun[:m]
    chi2_red = float(np.sum(r_spec**2) / max(m - len(free), 1))
    dof = best.fun.size - len(free)
    s2 = float(np.sum(best.fun**2) / max(dof, 1))
    J = best.jac
    # parameter covariance in log space from the SVD of the weighted Jacobian; directions with
    # a relative singular value below 1e-6 are not identifiable from the data (their stderr is inf)
    _, sv, Vt = np.linalg.svd(J, full_matrices=False)
    good = sv > 1e-6 * sv[0]
    cov_log = (Vt[good].T / sv[good] ** 2) @ Vt[good] * s2
    err = np.sqrt(np.clip(np.diag(cov_log), 0, None))
    null = Vt[~good]
    unidentified = tuple(n for k, n in enumerate(free) if null.size and np.max(np.abs(null[:, k])) > 0.05)
    stderr = {n: float("nan") for n in names}
    for n, e in zip(free, err):
        stderr[n] = float("inf") if n in unidentified else p[n] * float(e)
    report = FitReport(
        model_name=model_name,
        params={n: p[n] for n in names},
        stderr=stderr,
        fixed=tuple(n for n in names if n in fixed),
        model=model,
        f=fb,
        S=Sb,
        counts=nb,
        S_fit=model.psd(fb),
        chi2_red=chi2_red,
        success=bool(best.success),
        message=str(best.message),
        n_starts=len(used),
        msd_t=t_m if msd_data is not None else None,
        msd=msd_m if msd_data is not None else None,
        msd_fit=model.msd(t_m) if msd_data is not None else None,
        starts=tuple(used),
        unidentified=unidentified,
    )
    return report


def _variance_from_spectrum(f, S) -> float:
    """``⟨x²⟩ ≈ 4π ∫₀^∞ S df`` (module convention), trapezoid on the data."""
    f = np.asarray(f, dtype=float).reshape(-1)
    S = np.asarray(S, dtype=float).reshape(-1)
    order = np.argsort(f)
    f, S = f[order], S[order]
    keep = f >= 0
    return float(4 * np.pi * trapezoid(S[keep], f[keep]))


def _smooth(y: np.ndarray, k: int = 3) -> np.ndarray:
    if y.size < k:
        return y
    pad = np.pad(y, (k // 2, k // 2), mode="edge")
    return np.convolve(pad, np.ones(k) / k, mode="valid")


def _half_drop(fb, Sb, level, start: int = 0) -> Optional[int]:
    below = np.nonzero(Sb[start:] < level)[0]
    return None if below.size == 0 else start + int(below[0])


# ---------------------------------------------------------------------- two OU (eq. 3.12b)
def _two_ou_starts(fb, Sb) -> list:
    ls = _smooth(np.log(Sb))
    Ss = np.exp(ls)
    S_low = float(Ss[0])
    i2 = _half_drop(fb, Ss, S_low / 2)
    if i2 is None:
        i2 = fb.size - 1
    tau2 = 1.0 / (_TWO_PI * fb[i2])
    slope = np.gradient(ls, np.log(fb))
    j0 = min(i2 + 1, fb.size - 1)
    if j0 < fb.size - 1:
        jm = j0 + int(np.argmax(slope[j0:]))
    else:
        jm = fb.size - 1
    S_mid = float(Ss[jm])
    i1 = _half_drop(fb, Ss, S_mid / 2, jm)
    tau1 = 1.0 / (_TWO_PI * fb[i1 if i1 is not None else fb.size - 1])
    if tau1 >= tau2:
        tau1 = tau2 / 100
    q1 = np.pi * S_mid / tau1
    q2 = np.pi * max(S_low - S_mid, 0.05 * S_low) / tau2
    starts = []
    for fac in (1.0, 0.3, 3.0):
        starts.append({"tau1": tau1 * fac, "q1": q1 / fac, "tau2": tau2, "q2": q2})
    return starts


def fit_two_ou(f: np.ndarray, S: np.ndarray, *, bins_per_decade: int = 10,
               f_min: Optional[float] = None, f_max: Optional[float] = None,
               msd: Optional[tuple] = None, msd_weight: float = 1.0,
               fix: Optional[Dict[str, float]] = None, raw_periodogram: bool = True) -> FitReport:
    """Fit the two-OU collective-variable model eqs. (3.11)/(3.12b) (``τ₁, q₁, τ₂, q₂``) to a
    measured PSD, as for the "Coll. Var." rows of table 3.1.

    ``msd=(t, msd)`` adds the log-MSD residuals of eq. (3.12a) with weight ``msd_weight`` per
    point (the multi-start runs on the spectrum, the joint fit refines its best result); ``fix`` maps parameter names to fixed values. Returns a :class:`FitReport` whose
    ``model`` is a :class:`TwoOU` (the labels are ordered so that ``τ₁ < τ₂``).
    """
    fb, Sb, nb, y, w = _prepare(f, S, bins_per_decade, f_min, f_max, raw_periodogram)
    names = ("tau1", "q1", "tau2", "q2")
    fixed = dict(fix or {})
    for k in fixed:
        if k not in names:
            raise FitError(f"unknown parameter to fix: {k!r} (expected one of {names})")
    starts = [{**s, **fixed} for s in _two_ou_starts(fb, Sb)]
    rep = _run(names, fixed, lambda p: TwoOU(**p), fb, y, w, starts, msd, msd_weight,
               "two_ou", Sb, nb)
    p = rep.params
    if p["tau1"] > p["tau2"] and not fixed:
        swapped = {"tau1": p["tau2"], "q1": p["q2"], "tau2": p["tau1"], "q2": p["q1"]}
        err = rep.stderr
        serr = {"tau1": err["tau2"], "q1": err["q2"], "tau2": err["tau1"], "q2": err["q1"]}
        rep = FitReport(**{**rep.__dict__, "params": swapped, "stderr": serr, "model": TwoOU(**swapped)})
    return rep


# ---------------------------------------------------------------------- tracer (eq. B.8)
def _tracer_starts(fb, Sb, q: float) -> list:
    ls = _smooth(np.log(Sb))
    Ss = np.exp(ls)
    n = fb.size
    # tau from the high-frequency tail S ≈ q / (π τ (2π f)²), if the f^-2 tail is reached
    top = slice(max(n - 3, 0), n)
    tail_slope = np.log(Sb[-1] / Sb[max(n - 4, 0)]) / np.log(fb[-1] / fb[max(n - 4, 0)])
    if tail_slope < -1.5:
        tau = q / (np.pi * float(np.median(Sb[top] * (_TWO_PI * fb[top]) ** 2)))
    else:
        tau = 1.0 / (_TWO_PI * fb[-1])
    # valley: the global minimum of the smoothed spectrum away from the ends; backscattering
    # peak: the maximum above the valley
    inner = slice(1, max(n - 2, 2))
    iv = 1 + int(np.argmin(Ss[inner]))
    ipk = iv + int(np.argmax(Ss[iv:]))
    f_pk = fb[ipk]
    S_low = float(np.median(Sb[:3]))
    i2 = _half_drop(fb, Ss, S_low / 2)
    f2 = fb[i2] if i2 is not None and i2 < iv else fb[0]
    tau2 = 1.0 / (_TWO_PI * f2)
    starts = []
    for alpha in (1.0, 3.0, 8.0):
        for fac in (1.0, 0.3, 3.0):
            tau1 = fac * (1 + alpha) / (tau * (_TWO_PI * f_pk) ** 2)
            tau1 = min(max(tau1, 3 * tau), tau2 / 3)
            q1 = max(np.pi * Ss[iv] * (1 + alpha) ** 2 - q * tau, 0.1 * q * tau) / tau1
            q2 = max(np.pi * S_low * (1 + alpha) ** 2 - q * tau - q1 * tau1, 0.1 * q1 * tau1) / tau2
            starts.append({"tau": tau, "q": q, "tau1": tau1, "q1": q1, "tau2": tau2, "q2": q2, "alpha": alpha})
    return starts


def fit_tracer(f: np.ndarray, S: np.ndarray, *, variance: Optional[float] = None,
               bins_per_decade: int = 10, f_min: Optional[float] = None, f_max: Optional[float] = None,
               msd: Optional[tuple] = None, msd_weight: float = 1.0,
               fix: Optional[Dict[str, float]] = None, raw_periodogram: bool = True) -> FitReport:
    """Fit the seven-parameter tracer model eqs. (3.15) (closed form B.8:
    ``τ, q, τ₁, q₁, τ₂, q₂, α``) to a measured PSD, as for the "Tracer" rows of table 3.1.

    ``variance`` (the measured ``⟨(ω − ⟨ω⟩)²⟩``) fixes ``q`` to it as in sec. 3.2.5; otherwise q
    is free and its starting guess is ``4π ∫ S df``. ``α`` is fitted as ``log α`` (``α > 0``,
    the condition for backscattering, sec. 3.2.4). Other options as in :func:`fit_two_ou`.

    Identifiability: eq. (B.8) is a ratio of a quadratic and a monic cubic in ``f̃²``, i.e. six
    coefficients, so the seven parameters have one exactly flat direction (the thesis remarks that
    fewer parameters are needed, sec. 3.2.4). With everything free the fit returns a point on it
    and lists the parameters involved in ``report.unidentified``. Fixing one parameter removes the
    degeneracy; fixing ``q`` (sec. 3.2.5) is the thesis' choice but it is ill-conditioned, since
    the flat direction is nearly orthogonal to q: a relative error δ in the fixed q moves
    ``τ₁, q₁, q₂, α`` by ~ 50–100 δ for table 3.1-like parameters (and q = ⟨ω²⟩ is only an
    approximation). The reported uncertainties include this amplification.
    """
    fb, Sb, nb, y, w = _prepare(f, S, bins_per_decade, f_min, f_max, raw_periodogram)
    names = ("tau", "q", "tau1", "q1", "tau2", "q2", "alpha")
    fixed = dict(fix or {})
    for k in fixed:
        if k not in names:
            raise FitError(f"unknown parameter to fix: {k!r} (expected one of {names})")
    if variance is not None:
        if not variance > 0:
            raise FitError(f"variance must be positive, got {variance}")
        fixed["q"] = float(variance)
    q0 = fixed.get("q", _variance_from_spectrum(f, S))
    if not q0 > 0:
        raise FitError("could not estimate a positive variance from the spectrum")
    starts = [{**s, **fixed} for s in _tracer_starts(fb, Sb, q0)]
    return _run(names, fixed, lambda p: TracerModel(**p), fb, y, w, starts, msd, msd_weight,
                "tracer", Sb, nb)

"""Local slope ``d log MSD / d log t`` and the regimes it reveals (ballistic, caged,
diffusive, superdiffusive), plus a diffusion-coefficient estimate."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._arrays import ArrayLike

#: Lower bounds of the local slope α for each regime (α below the first is "caged").
BALLISTIC_MIN = 1.8
SUPERDIFFUSIVE_MIN = 1.15
DIFFUSIVE_MIN = 0.85


@dataclass(frozen=True)
class SlopeCurve:
    """``alpha[k]`` is the local slope of ``log y`` against ``log t`` at ``t[k]`` (> 0)."""

    t: np.ndarray
    alpha: np.ndarray


@dataclass(frozen=True)
class Regime:
    """A time range ``[t_start, t_end]`` over which the local slope stays in one class."""

    kind: str
    t_start: float
    t_end: float
    mean_slope: float


def _positive(t: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    ta = np.asarray(t, dtype=np.float64)
    ya = np.asarray(y, dtype=np.float64)
    if ta.ndim != 1 or ta.shape != ya.shape:
        raise ValueError(f"y: expected 1-D arrays of equal length, got {ta.shape} and {ya.shape}")
    ok = (ta > 0) & (ya > 0) & np.isfinite(ta) & np.isfinite(ya)
    ta, ya = ta[ok], ya[ok]
    order = np.argsort(ta)
    ta, ya = ta[order], ya[order]
    if ta.size < 3:
        raise ValueError("t: need at least 3 points with t > 0 and y > 0")
    return ta, ya


def local_slope(t: ArrayLike, y: ArrayLike, window_decades: float = 0.2) -> SlopeCurve:
    """``α(t) = d log y / d log t``, by least squares over a sliding window in ``log t``.

    Each point's slope is the regression slope of ``log y`` on ``log t`` over the points
    within ``±window_decades/2`` decades (at least its two neighbours), which smooths the
    noise of an MSD estimate without mixing regimes. ``window_decades=0`` gives the plain
    centred difference (``np.gradient``). Points with ``t <= 0`` or ``y <= 0`` are dropped.
    Pass log-spaced lags (:func:`~granrust.analysis.msd.log_lags`): with all lags the
    window is crowded at long times, which is correct but slow to no benefit.
    """
    if window_decades < 0:
        raise ValueError(f"window_decades: must be >= 0, got {window_decades}")
    ta, ya = _positive(t, y)
    lx, ly = np.log10(ta), np.log10(ya)
    if window_decades == 0:
        return SlopeCurve(t=ta, alpha=np.gradient(ly, lx))
    n = lx.size
    half = 0.5 * window_decades
    lo = np.searchsorted(lx, lx - half - 1e-12, side="left")
    hi = np.searchsorted(lx, lx + half + 1e-12, side="right")
    idx = np.arange(n)
    lo = np.minimum(lo, np.maximum(idx - 1, 0))
    hi = np.maximum(hi, np.minimum(idx + 2, n))
    # guarantee >= 2 points even at the ends
    hi = np.where(hi - lo < 2, np.minimum(lo + 2, n), hi)
    lo = np.where(hi - lo < 2, np.maximum(hi - 2, 0), lo)
    c = np.concatenate([[0.0], np.cumsum(np.ones(n))])
    cx = np.concatenate([[0.0], np.cumsum(lx)])
    cy = np.concatenate([[0.0], np.cumsum(ly)])
    cxx = np.concatenate([[0.0], np.cumsum(lx * lx)])
    cxy = np.concatenate([[0.0], np.cumsum(lx * ly)])
    k = c[hi] - c[lo]
    sx, sy = cx[hi] - cx[lo], cy[hi] - cy[lo]
    sxx, sxy = cxx[hi] - cxx[lo], cxy[hi] - cxy[lo]
    alpha = (k * sxy - sx * sy) / (k * sxx - sx * sx)
    return SlopeCurve(t=ta, alpha=alpha)


def regime_of(alpha: float) -> str:
    """The regime name of a local slope: ballistic (α >= 1.8), superdiffusive
    (1.15 <= α < 1.8), diffusive (0.85 <= α < 1.15), caged (α < 0.85: sub-diffusion up to
    the cage plateau α ≈ 0)."""
    if alpha >= BALLISTIC_MIN:
        return "ballistic"
    if alpha >= SUPERDIFFUSIVE_MIN:
        return "superdiffusive"
    if alpha >= DIFFUSIVE_MIN:
        return "diffusive"
    return "caged"


def classify_regimes(slope: SlopeCurve, min_decades: float = 0.3) -> list[Regime]:
    """Split the time axis into runs of one regime (see :func:`regime_of`).

    Runs spanning fewer than ``min_decades`` decades (a slope passing through a class
    on its way elsewhere, or noise) are absorbed into the neighbouring run whose mean
    slope is closest, the merged run taking the regime of its mean slope, until none is
    left (or a single run remains).
    """
    t, a = np.asarray(slope.t), np.asarray(slope.alpha)
    if t.size == 0:
        return []
    lt = np.log10(t)
    kinds = [regime_of(float(x)) for x in a]
    runs: list[list[int]] = []  # [start, stop) index ranges
    for i, kind in enumerate(kinds):
        if runs and kinds[runs[-1][0]] == kind:
            runs[-1][1] = i + 1
        else:
            runs.append([i, i + 1])

    def span(r: list[int]) -> float:  # decades from the mid-gap before to the mid-gap after
        left = 0.5 * (lt[r[0] - 1] + lt[r[0]]) if r[0] > 0 else lt[r[0]]
        right = 0.5 * (lt[r[1] - 1] + lt[r[1]]) if r[1] < lt.size else lt[r[1] - 1]
        return float(right - left)

    labels = [kinds[r[0]] for r in runs]
    while len(runs) > 1:
        spans = [span(r) for r in runs]
        j = int(np.argmin(spans))
        if spans[j] >= min_decades:
            break
        mean_j = float(np.mean(a[runs[j][0] : runs[j][1]]))
        cands = [k for k in (j - 1, j + 1) if 0 <= k < len(runs)]
        k = min(cands, key=lambda c: abs(float(np.mean(a[runs[c][0] : runs[c][1]])) - mean_j))
        lo_i, hi_i = min(runs[j][0], runs[k][0]), max(runs[j][1], runs[k][1])
        label = regime_of(float(np.mean(a[lo_i:hi_i])))
        keep = min(j, k)
        runs[keep] = [lo_i, hi_i]
        labels[keep] = label
        del runs[max(j, k)], labels[max(j, k)]
        # merge equal neighbours created by the absorption
        i = 0
        while i < len(runs) - 1:
            if labels[i] == labels[i + 1]:
                runs[i][1] = runs[i + 1][1]
                del runs[i + 1], labels[i + 1]
            else:
                i += 1
    return [
        Regime(kind=lab, t_start=float(t[r[0]]), t_end=float(t[r[1] - 1]),
               mean_slope=float(np.mean(a[r[0] : r[1]])))
        for r, lab in zip(runs, labels)
    ]


def describe_regimes(regimes: list[Regime], unit: str = "s") -> str:
    """One line: ``ballistic 1e-04–3e-03 s (α=1.97); diffusive ...``."""
    return "; ".join(
        f"{r.kind} {r.t_start:.3g}–{r.t_end:.3g} {unit} (α={r.mean_slope:.2f})" for r in regimes
    )


def diffusion_coefficient(
    t: ArrayLike, msd: ArrayLike, t_range: tuple[float, float] | None = None, *, dim: int = 1
) -> float:
    """``D`` from a least-squares fit ``MSD = a + 2 dim D t`` over ``t_range``.

    Default range: the last decade of the given lags. Meaningful only where the local
    slope is ≈ 1; for a superdiffusive tail it is an effective, time-dependent value.
    With ``MSD/t -> 2π S(f->0)`` the spectral estimate is ``D = π S(0)`` (one dimension).
    """
    if dim < 1:
        raise ValueError(f"dim: must be >= 1, got {dim}")
    ta = np.asarray(t, dtype=np.float64)
    ma = np.asarray(msd, dtype=np.float64)
    if ta.ndim != 1 or ta.shape != ma.shape:
        raise ValueError(f"msd: expected 1-D arrays of equal length, got {ta.shape} and {ma.shape}")
    if t_range is None:
        tmax = float(ta.max())
        t_range = (tmax / 10.0, tmax)
    sel = (ta >= t_range[0]) & (ta <= t_range[1]) & np.isfinite(ma)
    if np.count_nonzero(sel) < 2:
        raise ValueError(f"t_range: fewer than 2 lags in {t_range}")
    slope = np.polyfit(ta[sel], ma[sel], 1)[0]
    return float(slope / (2.0 * dim))

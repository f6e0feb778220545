"""Velocity autocorrelation (VACF) by FFT and its link to the MSD, eq. 2.2.

Shape convention as in :mod:`granrust.analysis.msd`: axis 0 is time, the last axis of a
2-D/3-D array is the vector component (``v(t)·v(t+s)`` is summed over it), a middle axis
indexes particles (averaged).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._arrays import ArrayLike, check_positive, is_in_memory, iter_blocks, read_block, shape_of
from ._correlate import block_lag_sums
from .msd import OUT_OF_CORE_FFT_MAX_LAG, _group_plan, layout


@dataclass(frozen=True)
class VACFCurve:
    """``c[k] = <v(t0)·v(t0 + t[k])>`` at lag ``lag[k]`` samples; ``c[0]`` is ``<v^2>``."""

    lag: np.ndarray
    t: np.ndarray
    c: np.ndarray


def _mean_rows(source: ArrayLike, name: str) -> np.ndarray:
    shape = shape_of(source, name)
    n = shape[0]
    total = np.zeros(shape[1:])
    step = max(1, 2**20 // max(int(np.prod(shape[1:], dtype=np.int64)), 1))
    for a, b in iter_blocks(n, step):
        total = total + read_block(source, a, b, name).sum(axis=0)
    return total / n


def vacf(
    v: ArrayLike,
    dt: float = 1.0,
    max_lag: int | None = None,
    *,
    subtract_mean: bool = False,
    block_rows: int | None = None,
) -> VACFCurve:
    """Time-averaged VACF ``C(m) = (n - m)^-1 sum_i v[i]·v[i+m]`` for lags ``0..max_lag``.

    This is the ``C(t) = <ω(t)ω(0)>`` of sec. 2.1.2 (no mean removed, as in the thesis,
    unless ``subtract_mean``), computed by FFT in ``O(n log n)``, block by block for
    memmaps and h5py datasets (``max_lag`` defaults to ``n - 1`` in memory and
    ``min(n - 1, 2**20)`` otherwise).
    """
    dt = check_positive(dt, "dt")
    shape = shape_of(v, "v")
    n, m, d = layout(shape, "v")
    if max_lag is None:
        max_lag = n - 1 if is_in_memory(v) else min(n - 1, OUT_OF_CORE_FFT_MAX_LAG)
    L = int(max_lag)
    if not 0 <= L <= n - 1:
        raise ValueError(f"max_lag: must lie in [0, {n - 1}], got {max_lag}")
    offset = _mean_rows(v, "v") if subtract_mean else None
    rows, group = _group_plan(n, m, d, L, block_rows, is_in_memory(v))
    per = np.empty((L + 1, m))
    for p0 in range(0, m, group):
        p1 = min(p0 + group, m)
        cols = slice(p0, p1) if len(shape) == 3 else None
        off = None if offset is None else (offset[p0:p1] if len(shape) == 3 else offset)
        sums = block_lag_sums(v, L, rows, "corr", "v", offset=off, columns=cols)
        if len(shape) == 1:
            sums = sums.reshape(-1, 1)
        elif len(shape) == 2:
            sums = sums.sum(axis=-1).reshape(-1, 1)
        else:
            sums = sums.sum(axis=-1)
        per[:, p0:p1] = sums
    lag = np.arange(L + 1, dtype=np.int64)
    c = per.mean(axis=1) / (n - lag)
    return VACFCurve(lag=lag, t=lag * dt, c=c)


def msd_from_vacf(c: ArrayLike, dt: float, *, method: str = "discrete") -> np.ndarray:
    """MSD from the VACF by eq. 2.2, ``<Δθ(t)^2> = 2 ∫_0^t (t - t') C(t') dt'``.

    ``c[k] = C(k dt)``; returns the MSD at ``t = k dt`` for ``k = 0..len(c)-1``.

    ``method="discrete"`` (default) is the exact form of eq. 2.2 for positions built from
    the sampled velocity by ``x[k+1] = x[k] + v[k] dt``:
    ``MSD(m) = dt^2 [m C(0) + 2 sum_{k=1}^{m-1} (m - k) C(k)]`` — the identity the
    time-averaged estimators of :func:`vacf` and
    :func:`~granrust.analysis.msd.time_averaged_msd` obey up to end effects of relative
    size ``O(m / n)``. ``method="trapezoid"`` integrates the continuous eq. 2.2 with the
    trapezoidal rule (for a VACF known analytically on a grid).
    """
    dt = check_positive(dt, "dt")
    c = np.asarray(c, dtype=np.float64)
    if c.ndim != 1 or c.size == 0:
        raise ValueError("c: expected a non-empty 1-D array")
    m = np.arange(c.size, dtype=np.float64)
    if method == "discrete":
        k = np.arange(c.size, dtype=np.float64)
        s0 = np.concatenate([[0.0, 0.0], np.cumsum(c[1:])[:-1]]) if c.size > 1 else np.zeros(1)
        s1 = np.concatenate([[0.0, 0.0], np.cumsum(k[1:] * c[1:])[:-1]]) if c.size > 1 else np.zeros(1)
        return dt * dt * (m * c[0] + 2.0 * (m * s0[: c.size] - s1[: c.size]))
    if method == "trapezoid":
        # 2 ∫_0^t (t - t') C dt' = 2 [t I0(t) - I1(t)], I0 = ∫C, I1 = ∫t'C (cumulative trapezoid)
        t = m * dt
        i0 = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * dt)])
        tc = t * c
        i1 = np.concatenate([[0.0], np.cumsum(0.5 * (tc[1:] + tc[:-1]) * dt)])
        return 2.0 * (t * i0 - i1)
    raise ValueError(f"method: expected 'discrete' or 'trapezoid', got {method!r}")


def vacf_from_msd(msd: ArrayLike, dt: float) -> np.ndarray:
    """Inverse of the discrete eq. 2.2: ``C(k) = [M(k+1) - 2 M(k) + M(k-1)] / (2 dt^2)``.

    ``msd[k]`` is the MSD at lag ``k`` (``msd[0] = 0``), ``M(-1) = M(1)`` by symmetry;
    returns ``C`` at lags ``0..len(msd)-2``.
    """
    dt = check_positive(dt, "dt")
    mm = np.asarray(msd, dtype=np.float64)
    if mm.ndim != 1 or mm.size < 2:
        raise ValueError("msd: expected a 1-D array of at least 2 lags starting at lag 0")
    prev = np.concatenate([[mm[1]], mm[:-2]])
    return (mm[1:] - 2.0 * mm[:-1] + prev) / (2.0 * dt * dt)

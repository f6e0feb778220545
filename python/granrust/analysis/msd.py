"""Mean squared displacement (MSD) by the FFT method, in memory or block by block.

Shape convention (shared by :mod:`granrust.analysis.vacf`): axis 0 is time; a 1-D
array is one scalar trajectory (an angle θ(t)); a 2-D array ``(n, d)`` is one
trajectory in ``d`` dimensions (squared displacements are summed over the last
axis); a 3-D array ``(n, m, d)`` holds ``m`` particles, whose MSDs are averaged
unless ``per_particle=True``. For ``m`` scalar trajectories pass ``x[..., None]``.

Sources may be numpy arrays, ``np.memmap`` or ``h5py.Dataset``: only blocks of rows are
read, so a 10^8-sample series needs memory for one block plus the largest FFT lag.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._arrays import (
    DEFAULT_BLOCK_VALUES,
    ArrayLike,
    check_lags,
    check_positive,
    is_in_memory,
    iter_blocks,
    read_block,
    shape_of,
)
from ._correlate import block_lag_sums, direct_lag_sums

#: Largest lag computed by FFT for sources that are not in memory (larger lags stream).
OUT_OF_CORE_FFT_MAX_LAG = 2**20


@dataclass(frozen=True)
class MSDCurve:
    """An MSD estimate: ``msd[k]`` at lag ``lag[k]`` samples = ``t[k]`` seconds.

    ``pairs[k]`` is the number of displacement pairs per particle behind ``msd[k]``
    (``n - lag`` for the time average, 1 for the ensemble average from ``t0``);
    ``particles`` is the number of particles averaged. ``msd`` has shape
    ``(n_lags,)``, or ``(n_lags, m)`` for a per-particle result.
    """

    lag: np.ndarray
    t: np.ndarray
    msd: np.ndarray
    pairs: np.ndarray
    particles: int


def layout(shape: tuple[int, ...], name: str) -> tuple[int, int, int]:
    """``(n_times, n_particles, n_dims)`` of a source following the shape convention."""
    if len(shape) == 1:
        return shape[0], 1, 1
    if len(shape) == 2:
        return shape[0], 1, shape[1]
    if len(shape) == 3:
        return shape[0], shape[1], shape[2]
    raise ValueError(f"{name}: expected shape (n,), (n, d) or (n, m, d), got {shape}")


def log_lags(max_lag: int, per_decade: int = 10, *, include_zero: bool = False) -> np.ndarray:
    """Unique integer lags ``1..max_lag`` spaced evenly in log (plus 0 if asked).

    All lags below ``per_decade`` survive the rounding, so short times stay fully resolved.
    """
    max_lag = int(max_lag)
    if max_lag < 1:
        raise ValueError(f"max_lag: must be >= 1, got {max_lag}")
    if per_decade < 1:
        raise ValueError(f"per_decade: must be >= 1, got {per_decade}")
    count = int(np.ceil(np.log10(max_lag) * per_decade)) + 1
    lags = np.unique(np.round(np.logspace(0.0, np.log10(max_lag), max(count, 1))).astype(np.int64))
    lags = lags[(lags >= 1) & (lags <= max_lag)]
    if include_zero:
        lags = np.concatenate([[0], lags])
    return lags


def _group_plan(n: int, m: int, d: int, L: int, block_rows: int | None, in_memory: bool) -> tuple[int, int]:
    """Rows per block and particles per group for a memory budget of DEFAULT_BLOCK_VALUES."""
    if block_rows is not None:
        if int(block_rows) < 1:
            raise ValueError(f"block_rows: must be >= 1, got {block_rows}")
        rows = int(block_rows)
    elif in_memory and L >= n - 1:
        rows = n
    else:
        rows = max(L + 1, DEFAULT_BLOCK_VALUES // max(d, 1) - L, 1)
    rows = min(rows, n)
    group = max(1, DEFAULT_BLOCK_VALUES // max((rows + L) * d, 1))
    return rows, min(group, m)


def _sq_disp_sums(
    source: ArrayLike, lags: np.ndarray, fft_max_lag: int, block_rows: int | None, name: str
) -> np.ndarray:
    """Summed squared displacements per particle, shape ``(n_lags, m)``."""
    shape = shape_of(source, name)
    n, m, d = layout(shape, name)
    fft_lags = lags[lags <= fft_max_lag]
    slow_lags = lags[lags > fft_max_lag]
    L = int(fft_lags[-1]) if fft_lags.size else 0
    rows, group = _group_plan(n, m, d, L, block_rows, is_in_memory(source))
    out = np.empty((lags.size, m))
    stream_rows = max(1, DEFAULT_BLOCK_VALUES // max(m * d, 1)) if block_rows is None else int(block_rows)
    for p0 in range(0, m, group):
        p1 = min(p0 + group, m)
        cols = slice(p0, p1) if len(shape) == 3 else None
        parts = []
        if fft_lags.size:
            sums = block_lag_sums(source, L, rows, "msd", name, columns=cols)
            parts.append(sums[fft_lags])
        if slow_lags.size:
            parts.append(direct_lag_sums(source, slow_lags, stream_rows, name, columns=cols))
        sums = np.concatenate(parts, axis=0)
        if len(shape) == 1:
            sums = sums.reshape(-1, 1)
        elif len(shape) == 2:
            sums = sums.sum(axis=-1).reshape(-1, 1)
        else:
            sums = sums.sum(axis=-1)
        out[:, p0:p1] = sums
    return out


def time_averaged_msd(
    x: ArrayLike,
    dt: float = 1.0,
    lags: ArrayLike | None = None,
    *,
    max_lag: int | None = None,
    per_particle: bool = False,
    block_rows: int | None = None,
    fft_max_lag: int | None = None,
) -> MSDCurve:
    """Time-averaged MSD ``<|x(t0 + t) - x(t0)|^2>_{t0}`` (averaged over particles too).

    The estimator at lag ``m`` is ``(n - m)^-1 sum_{i<n-m} |x[i+m] - x[i]|^2``, the
    ``<Δθ(t)^2>`` of the thesis (sec. 2.1.2, eq. 2.2 left-hand side). It is computed by
    the FFT method, ``O(n log n)``: ``|a-b|^2 = a^2 + b^2 - 2ab`` with the lagged products
    from one FFT per block (see ``_correlate``), exact to rounding.

    Parameters
    ----------
    x : positions following the module's shape convention (array, memmap or h5py dataset).
    dt : sampling interval in seconds (``t = lag * dt``).
    lags : integer lags in samples (e.g. :func:`log_lags`); default all lags ``0..max_lag``.
    max_lag : largest lag when ``lags`` is None; default ``n - 1``.
    per_particle : return ``(n_lags, m)`` instead of the particle average.
    block_rows : rows per block (default from a ~16 MB budget; the whole series for an
        in-memory array and all lags).
    fft_max_lag : lags above it are computed by direct streaming sums, ``O(n)`` each, so
        that a long out-of-core series needs no FFT longer than about ``4 * fft_max_lag``;
        default ``n - 1`` in memory, ``2**20`` otherwise.
    """
    dt = check_positive(dt, "dt")
    shape = shape_of(x, "x")
    n, m, _ = layout(shape, "x")
    if n < 2:
        raise ValueError(f"x: need at least 2 samples, got {n}")
    if lags is None:
        top = n - 1 if max_lag is None else int(max_lag)
        if not 0 <= top <= n - 1:
            raise ValueError(f"max_lag: must lie in [0, {n - 1}], got {max_lag}")
        lag_arr = np.arange(top + 1, dtype=np.int64)
    else:
        lag_arr = check_lags(lags, n)
    if fft_max_lag is None:
        fft_max_lag = n - 1 if is_in_memory(x) else min(n - 1, OUT_OF_CORE_FFT_MAX_LAG)
    sums = _sq_disp_sums(x, lag_arr, int(fft_max_lag), block_rows, "x")
    sums[lag_arr == 0] = 0.0  # exact: removes the rounding residue of a^2 + a^2 - 2a^2
    pairs = (n - lag_arr).astype(np.float64)
    per = sums / pairs[:, None]
    values = per if per_particle else per.mean(axis=1)
    return MSDCurve(lag=lag_arr, t=lag_arr * dt, msd=values, pairs=pairs, particles=m)


def ensemble_msd(
    x: ArrayLike,
    dt: float = 1.0,
    lags: ArrayLike | None = None,
    *,
    t0: int = 0,
    per_particle: bool = False,
) -> MSDCurve:
    """Ensemble-averaged MSD from a fixed origin: ``<|x_i(t0 + t) - x_i(t0)|^2>_i``.

    The average runs over particles (or independent realisations stacked on axis 1), not
    over time origins — the estimator to use for a non-stationary (ageing, transient)
    process. Only the requested rows are read, block by block.
    """
    dt = check_positive(dt, "dt")
    shape = shape_of(x, "x")
    n, m, d = layout(shape, "x")
    t0 = int(t0)
    if not 0 <= t0 < n:
        raise ValueError(f"t0: must lie in [0, {n - 1}], got {t0}")
    lag_arr = np.arange(n - t0, dtype=np.int64) if lags is None else check_lags(lags, n - t0)
    origin = read_block(x, t0, t0 + 1, "x").reshape(1, m, d)
    out = np.empty((lag_arr.size, m))
    step = max(1, DEFAULT_BLOCK_VALUES // max(m * d, 1))
    for a, b in iter_blocks(lag_arr.size, step):
        rows = t0 + lag_arr[a:b]
        if isinstance(x, np.ndarray):  # arrays and memmaps index rows directly
            block = np.asarray(x[rows], dtype=np.float64)
        elif rows[-1] - rows[0] < 2 * step:  # h5py: read the covering slab and pick
            slab = read_block(x, int(rows[0]), int(rows[-1]) + 1, "x")
            block = slab[rows - rows[0]]
        else:  # sparse (log-spaced) rows: one read each
            block = np.stack([read_block(x, int(r), int(r) + 1, "x")[0] for r in rows])
        if not np.all(np.isfinite(block)):
            raise ValueError("x: contains NaN or infinite values")
        block = block.reshape(b - a, m, d)
        out[a:b] = np.sum((block - origin) ** 2, axis=-1)
    values = out if per_particle else out.mean(axis=1)
    return MSDCurve(lag=lag_arr, t=lag_arr * dt, msd=values, pairs=np.ones(lag_arr.size), particles=m)

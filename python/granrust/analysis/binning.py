"""Log binning (for plotting and fitting spectra and MSDs) and binned scatter plots."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._arrays import DEFAULT_BLOCK_VALUES, ArrayLike, iter_blocks, read_block, shape_of


@dataclass(frozen=True)
class Binned:
    """Per bin: representative abscissa ``x``, mean ``y``, standard error ``y_err``
    (sample std / sqrt(count); 0 for a single-sample bin), spread ``y_std`` and ``count``.
    Empty bins are dropped."""

    x: np.ndarray
    y: np.ndarray
    y_err: np.ndarray
    y_std: np.ndarray
    count: np.ndarray


def _reduce(idx: np.ndarray, xv: np.ndarray, yv: np.ndarray, nb: int) -> tuple[np.ndarray, ...]:
    cnt = np.bincount(idx, minlength=nb).astype(np.float64)
    sx = np.bincount(idx, weights=xv, minlength=nb)
    sy = np.bincount(idx, weights=yv, minlength=nb)
    syy = np.bincount(idx, weights=yv * yv, minlength=nb)
    return cnt, sx, sy, syy


def _finish(cnt: np.ndarray, sx: np.ndarray, sy: np.ndarray, syy: np.ndarray) -> Binned:
    keep = cnt > 0
    cnt, sx, sy, syy = cnt[keep], sx[keep], sy[keep], syy[keep]
    mean = sy / cnt
    var = np.maximum(syy / cnt - mean * mean, 0.0) * np.where(cnt > 1, cnt / np.maximum(cnt - 1, 1), 0.0)
    std = np.sqrt(var)
    return Binned(x=sx / cnt, y=mean, y_err=std / np.sqrt(cnt), y_std=std, count=cnt.astype(np.int64))


def log_bin(x: ArrayLike, y: ArrayLike, per_decade: int = 10) -> Binned:
    """Average ``y`` in bins evenly spaced in ``log10 x`` (``per_decade`` per decade).

    Points with ``x <= 0`` (the f = 0 or lag-0 bin) or non-finite values are skipped.
    The bin abscissa is the geometric mean of its ``x`` values, the right point for a
    power law. Use it to plot or fit a periodogram without over-weighting high f.
    """
    if per_decade < 1:
        raise ValueError(f"per_decade: must be >= 1, got {per_decade}")
    xa = np.asarray(x, dtype=np.float64).ravel()
    ya = np.asarray(y, dtype=np.float64).ravel()
    if xa.shape != ya.shape:
        raise ValueError(f"y: shape {ya.shape} differs from x {xa.shape}")
    ok = (xa > 0) & np.isfinite(xa) & np.isfinite(ya)
    if not np.any(ok):
        raise ValueError("x: no positive finite values to bin")
    lx, yv = np.log10(xa[ok]), ya[ok]
    lo = np.floor(lx.min() * per_decade) / per_decade
    idx = np.floor((lx - lo) * per_decade + 1e-9).astype(np.int64)
    nb = int(idx.max()) + 1
    cnt = np.bincount(idx, minlength=nb).astype(np.float64)
    slx = np.bincount(idx, weights=lx, minlength=nb)
    sy = np.bincount(idx, weights=yv, minlength=nb)
    syy = np.bincount(idx, weights=yv * yv, minlength=nb)
    out = _finish(cnt, slx, sy, syy)
    return Binned(x=10.0**out.x, y=out.y, y_err=out.y_err, y_std=out.y_std, count=out.count)


def binned_scatter(
    x: ArrayLike, y: ArrayLike, bins: int = 30, value_range: tuple[float, float] | None = None
) -> Binned:
    """Mean of ``y`` in ``bins`` equal-width bins of ``x`` (the binned scatter of fig. 5.5).

    ``x``, ``y``: 1-D of equal length, arrays or h5py datasets (read in blocks; a first
    pass finds the range when ``value_range`` is None). ``Binned.x`` is the mean ``x`` in
    each bin.
    """
    if bins < 1:
        raise ValueError(f"bins: must be >= 1, got {bins}")
    sx_shape, sy_shape = shape_of(x, "x"), shape_of(y, "y")
    if len(sx_shape) != 1 or sx_shape != sy_shape:
        raise ValueError(f"y: expected two 1-D series of equal length, got {sx_shape} and {sy_shape}")
    n = sx_shape[0]
    if n == 0:
        raise ValueError("x: empty")
    step = DEFAULT_BLOCK_VALUES
    if value_range is None:
        lo, hi = np.inf, -np.inf
        for a, b in iter_blocks(n, step):
            xb = read_block(x, a, b, "x")
            lo, hi = min(lo, float(xb.min())), max(hi, float(xb.max()))
    else:
        lo, hi = float(value_range[0]), float(value_range[1])
    if not hi > lo:
        hi = lo + 1.0 if hi == lo else hi
        if not hi > lo:
            raise ValueError(f"value_range: upper bound must exceed lower, got {value_range}")
    acc = [np.zeros(bins) for _ in range(4)]
    for a, b in iter_blocks(n, step):
        xb, yb = read_block(x, a, b, "x"), read_block(y, a, b, "y")
        inside = (xb >= lo) & (xb <= hi)
        xb, yb = xb[inside], yb[inside]
        idx = np.minimum(((xb - lo) / (hi - lo) * bins).astype(np.int64), bins - 1)
        for k, part in enumerate(_reduce(idx, xb, yb, bins)):
            acc[k] += part
    return _finish(*acc)

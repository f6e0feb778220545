"""Private block-wise FFT engine shared by the MSD and the VACF.

For a series ``y`` of ``n`` rows and every lag ``m <= L`` it accumulates either

* ``sum_i (y[i+m] - y[i])**2``  (squared displacements, ``kind="msd"``), or
* ``sum_i y[i] * y[i+m]``       (lagged products, ``kind="corr"``),

over ``i in [0, n-m)``. The series is cut into blocks of ``B`` base rows; block ``b``
reads rows ``[bB, bB + B + L)`` (the overlap holds the partners ``i+m`` of its base
rows), so every pair is counted once and memory is ``O(B + L)``. Within a block the
squared displacements are computed from the segment shifted by its first row, which
keeps the ``|a|^2 + |b|^2 - 2ab`` cancellation local (a drifting angle does not lose
digits to its large absolute value). Each block costs one FFT of length ``~B + L``, so
the whole pass is ``O(n log(B + L))``.
"""
from __future__ import annotations

import numpy as np
from scipy import fft as sfft

from ._arrays import ArrayLike, read_block


def block_lag_sums(
    source: ArrayLike,
    max_lag: int,
    block_rows: int,
    kind: str,
    name: str,
    offset: np.ndarray | None = None,
    columns: slice | None = None,
) -> np.ndarray:
    """Sums over pairs at lags ``0..max_lag``; shape ``(max_lag + 1, *channel_shape)``.

    ``columns`` selects a slice of the second axis (a group of particles) to bound memory.
    ``offset`` is subtracted from every row first (``kind="corr"`` only).
    """
    n = int(source.shape[0])
    L = int(max_lag)
    B = int(block_rows)
    totals: np.ndarray | None = None
    for start in range(0, n, B):
        nb = min(B, n - start)
        stop = min(start + nb + L, n)
        if columns is None:
            seg = read_block(source, start, stop, name)
        else:
            seg = np.asarray(source[start:stop, columns], dtype=np.float64)
            if not np.all(np.isfinite(seg)):
                raise ValueError(f"{name}: contains NaN or infinite values in rows {start}:{stop}")
        chan_shape = seg.shape[1:]
        seg = seg.reshape(seg.shape[0], -1)
        if totals is None:
            totals = np.zeros((L + 1, seg.shape[1]))
        ln = seg.shape[0]
        mmax = min(L, ln - 1)
        if kind == "msd":
            seg = seg - seg[0]
        elif offset is not None:
            seg = seg - np.asarray(offset, dtype=np.float64).reshape(1, -1)
        nfft = sfft.next_fast_len(nb + mmax, real=True)
        spec_base = sfft.rfft(seg[:nb], nfft, axis=0)
        spec_all = spec_base if ln == nb else sfft.rfft(seg, nfft, axis=0)
        corr = sfft.irfft(np.conj(spec_base) * spec_all, nfft, axis=0)[: mmax + 1]
        if kind == "msd":
            cum = np.zeros((ln + 1, seg.shape[1]))
            np.cumsum(seg * seg, axis=0, out=cum[1:])
            m = np.arange(mmax + 1)
            k = np.minimum(nb, ln - m)
            totals[: mmax + 1] += cum[k] + (cum[m + k] - cum[m]) - 2.0 * corr
        else:
            totals[: mmax + 1] += corr
    assert totals is not None
    return totals.reshape((L + 1, *chan_shape))


def direct_lag_sums(
    source: ArrayLike, lags: np.ndarray, block_rows: int, name: str, columns: slice | None = None
) -> np.ndarray:
    """``sum_i (y[i+m]-y[i])**2`` for each lag in ``lags`` by streaming, O(n) per lag."""
    n = int(source.shape[0])
    out: list[np.ndarray] = []
    for m in lags:
        m = int(m)
        acc: np.ndarray | None = None
        for start in range(0, n - m, block_rows):
            stop = min(start + block_rows, n - m)
            if columns is None:
                a = read_block(source, start, stop, name)
                b = read_block(source, start + m, stop + m, name)
            else:
                a = np.asarray(source[start:stop, columns], dtype=np.float64)
                b = np.asarray(source[start + m : stop + m, columns], dtype=np.float64)
                if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                    raise ValueError(f"{name}: contains NaN or infinite values")
            part = np.sum((b - a) ** 2, axis=0)
            acc = part if acc is None else acc + part
        if acc is None:  # m == n - 1 + 1 cannot happen after validation; lag n-1 has one pair
            raise ValueError(f"{name}: lag {m} has no pairs")
        out.append(acc)
    return np.stack(out)

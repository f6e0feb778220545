"""The running-average filter of eq. 3.13 and cumulative integration (eq. 3.2)."""
from __future__ import annotations

import numpy as np

from ._arrays import DEFAULT_BLOCK_VALUES, ArrayLike, check_positive, read_block, shape_of


def window_samples(dt: float, tau_f: float) -> int:
    """Number of samples ``round(tau_f / dt)`` (at least 1) of a window of ``tau_f`` s."""
    check_positive(dt, "dt")
    check_positive(tau_f, "tau_f")
    return max(1, int(round(tau_f / dt)))


def running_average(
    x: ArrayLike, dt: float, tau_f: float, *, out: np.ndarray | None = None
) -> np.ndarray:
    """Forward running average ``Ω_s(t) = τ_f^-1 ∫_t^{t+τ_f} Ω_c(t') dt'``, eq. 3.13.

    Discretely ``out[k] = mean(x[k : k + w])`` with ``w = round(tau_f/dt)`` samples, for
    ``k = 0 .. n - w`` (the last ``w - 1`` times have no complete window and are not
    returned). Axis 0 is time; extra axes are filtered independently. ``x`` may be an
    h5py dataset or memmap and ``out`` a preallocated array (e.g. ``np.memmap``) of shape
    ``(n - w + 1, ...)``: the series is processed block by block with a cumulative sum
    taken relative to each block's first sample (no loss of digits on long series).
    """
    shape = shape_of(x, "x")
    n = shape[0]
    w = window_samples(dt, tau_f)
    if w > n:
        raise ValueError(f"tau_f: window of {w} samples exceeds the series length {n}")
    n_out = n - w + 1
    if out is None:
        out = np.empty((n_out, *shape[1:]))
    elif tuple(out.shape) != (n_out, *shape[1:]):
        raise ValueError(f"out: expected shape {(n_out, *shape[1:])}, got {tuple(out.shape)}")
    per_row = int(np.prod(shape[1:], dtype=np.int64)) if len(shape) > 1 else 1
    rows = max(w, DEFAULT_BLOCK_VALUES // max(per_row, 1))
    for start in range(0, n_out, rows):
        stop = min(start + rows, n_out)
        seg = read_block(x, start, stop + w - 1, "x")
        ref = seg[0]
        cum = np.concatenate([np.zeros((1, *seg.shape[1:])), np.cumsum(seg - ref, axis=0)])
        out[start:stop] = (cum[w:] - cum[:-w]) / w + ref
    return out


def cumulative_integral(
    v: ArrayLike, dt: float, *, x0: float = 0.0, method: str = "rectangle"
) -> np.ndarray:
    """``Θ(t_k) = x0 + ∫_0^{t_k} Ω dt'`` (eq. 3.2) at the sample times, length ``n``.

    ``method="rectangle"``: ``Θ[k] = x0 + dt Σ_{j<k} v[j]`` — the positions for which
    the discrete eq. 2.2 (:func:`~granrust.analysis.vacf.msd_from_vacf`) is exact.
    ``method="trapezoid"``: ``Θ[k+1] = Θ[k] + dt (v[k] + v[k+1]) / 2``, second-order
    accurate for a smooth velocity.
    """
    dt = check_positive(dt, "dt")
    shape = shape_of(v, "v")
    n = shape[0]
    if method not in ("rectangle", "trapezoid"):
        raise ValueError(f"method: expected 'rectangle' or 'trapezoid', got {method!r}")
    out = np.empty(shape)
    out[0] = x0
    per_row = int(np.prod(shape[1:], dtype=np.int64)) if len(shape) > 1 else 1
    rows = max(2, DEFAULT_BLOCK_VALUES // max(per_row, 1))
    for start in range(0, n - 1, rows):
        stop = min(start + rows, n - 1)  # increments start..stop-1 -> out[start+1 .. stop]
        seg = read_block(v, start, stop + 1, "v")
        inc = seg[:-1] * dt if method == "rectangle" else 0.5 * dt * (seg[:-1] + seg[1:])
        out[start + 1 : stop + 1] = out[start] + np.cumsum(inc, axis=0)
    return out

"""Velocity power spectral density with the thesis' normalisation, eqs. 2.1 / 3.6.

Normalisation (SEED-NOTES item 3). For a velocity ``ω(t)`` sampled at ``dt`` over
``T = n dt`` the periodogram is eq. 2.1,

    S(f) = (2π T)^-1 |∫_0^T ω(t) e^{i 2π f t} dt|^2 ,   f >= 0,

i.e. ``S(f_k) = dt / (2π n) |FFT(ω)_k|^2`` at ``f_k = k / T``. Its expectation is
``(2π)^-1 ∫ C(s) e^{-i2πfs} ds`` (a two-sided density divided by 2π), so that

* ``MSD(t)/t -> 2π S(f -> 0)`` (sec. 2.1.2), i.e. ``D = π S(0)`` for ``MSD = 2 D t``;
* ``∫_0^∞ S(f) df = <ω^2> / (4π)`` — the mean square (the variance for a zero-mean
  signal), *not* ``<ω^2>`` as printed in sec. 3.2.4, which is off by 4π.

For an Ornstein–Uhlenbeck velocity of variance ``q`` and time ``τ`` this gives
``S(f) = q τ / (π [1 + (2π f τ)^2])`` (eq. 3.12b, one term; eq. 2.3 with
``q = D_tr/(γ_tr I)``, ``τ = I/γ_tr``). :func:`welch_psd` and :func:`cross_spectrum`
use the same normalisation. As in eq. 2.1 no mean is removed unless asked.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft as sfft
from scipy import signal

from ._arrays import DEFAULT_BLOCK_VALUES, ArrayLike, as_float_array, check_positive, read_block, shape_of

FOUR_PI = 4.0 * np.pi


@dataclass(frozen=True)
class Spectrum:
    """``s[k]`` is the spectral density at ``f[k]`` Hz (``f >= 0``, uniform from 0).

    ``s`` has shape ``(n_f, *channels)``; it is complex for a cross-spectrum.
    ``segments`` is the number of averaged periodograms (1 for :func:`periodogram`);
    ``nyquist_included`` says whether the last bin is exactly the Nyquist frequency.
    """

    f: np.ndarray
    s: np.ndarray
    segments: int
    nyquist_included: bool


def periodogram(v: ArrayLike, dt: float, *, subtract_mean: bool = False) -> Spectrum:
    """The periodogram of eq. 2.1 over the whole series (one FFT, loads ``v`` in memory).

    ``v``: shape ``(n,)`` or ``(n, *channels)`` with time on axis 0. For series longer
    than memory use :func:`welch_psd`, which reads blocks.
    """
    dt = check_positive(dt, "dt")
    x = as_float_array(v, "v", max_ndim=4)
    if subtract_mean:
        x = x - x.mean(axis=0)
    n = x.shape[0]
    spec = sfft.rfft(x, axis=0)
    s = (dt / (2.0 * np.pi * n)) * np.abs(spec) ** 2
    f = sfft.rfftfreq(n, dt)
    return Spectrum(f=f, s=s, segments=1, nyquist_included=(n % 2 == 0))


def default_nperseg(n: int) -> int:
    """Largest power of two <= n/8 (about 15 half-overlapping segments), at least 16."""
    if n < 16:
        return n
    return int(min(n, max(16, 2 ** int(np.floor(np.log2(max(n // 8, 1)))))))


def _welch_blocks(
    x: ArrayLike,
    y: ArrayLike | None,
    dt: float,
    nperseg: int | None,
    noverlap: int | None,
    window: str,
    detrend: str | bool,
) -> Spectrum:
    shape = shape_of(x, "x")
    n = shape[0]
    if y is not None and shape_of(y, "y") != shape:
        raise ValueError(f"y: shape {shape_of(y, 'y')} differs from x {shape}")
    nper = default_nperseg(n) if nperseg is None else int(nperseg)
    if not 2 <= nper <= n:
        raise ValueError(f"nperseg: must lie in [2, {n}], got {nperseg}")
    nover = nper // 2 if noverlap is None else int(noverlap)
    if not 0 <= nover < nper:
        raise ValueError(f"noverlap: must lie in [0, nperseg), got {noverlap}")
    step = nper - nover
    n_seg = (n - nper) // step + 1
    per_row = int(np.prod(shape[1:], dtype=np.int64)) if len(shape) > 1 else 1
    seg_per_block = max(1, DEFAULT_BLOCK_VALUES // max(nper * per_row, 1))
    total: np.ndarray | None = None
    f = None
    for k0 in range(0, n_seg, seg_per_block):
        k1 = min(k0 + seg_per_block, n_seg)
        a, b = k0 * step, (k1 - 1) * step + nper
        xb = read_block(x, a, b, "x")
        opts = dict(fs=1.0 / dt, window=window, nperseg=nper, noverlap=nover, detrend=detrend,
                    return_onesided=True, scaling="density", axis=0)
        if y is None:
            f, p = signal.welch(xb, **opts)
        else:
            f, p = signal.csd(xb, read_block(y, a, b, "y"), **opts)
        p = p * (k1 - k0)
        total = p if total is None else total + p
    assert total is not None and f is not None
    p = total / n_seg
    # scipy's one-sided density doubles every bin but f = 0 (and Nyquist for even nperseg)
    s = p / FOUR_PI
    s[0] *= 2.0
    if nper % 2 == 0:
        s[-1] *= 2.0
    return Spectrum(f=f, s=s, segments=n_seg, nyquist_included=(nper % 2 == 0))


def welch_psd(
    v: ArrayLike,
    dt: float,
    nperseg: int | None = None,
    *,
    noverlap: int | None = None,
    window: str = "hann",
    detrend: str | bool = False,
) -> Spectrum:
    """Welch average of windowed eq.-2.1 periodograms, in the thesis' normalisation.

    The segments, window and overlap are those of ``scipy.signal.welch`` (default
    ``nperseg`` from :func:`default_nperseg`, half overlap, Hann window, no detrending
    as in eq. 2.1); the density is divided by 4π (2π at f = 0 and Nyquist) so that
    ``∫_0^∞ S df = <v^2>/(4π)`` as for :func:`periodogram`. The series is read a block of
    segments at a time, so ``v`` may be a memmap or an h5py dataset of any length; the
    result equals the in-memory Welch estimate.
    """
    dt = check_positive(dt, "dt")
    return _welch_blocks(v, None, dt, nperseg, noverlap, window, detrend)


def cross_spectrum(
    x: ArrayLike,
    y: ArrayLike,
    dt: float,
    nperseg: int | None = None,
    *,
    noverlap: int | None = None,
    window: str = "hann",
    detrend: str | bool = False,
) -> Spectrum:
    """Cross-spectral density ``S_xy(f)`` in the normalisation of eq. 2.1 (complex).

    ``S_xy(f) = (2π T)^-1 conj(x̂(f)) ŷ(f)`` with ``x̂(f) = ∫ x e^{-i2πft} dt``, whose
    expectation is ``(2π)^-1 ∫ <x(t) y(t+s)> e^{-i2πfs} ds``; ``S_xx`` is
    :func:`welch_psd`. With ``nperseg=None`` it is Welch-averaged like
    :func:`welch_psd`; pass ``nperseg=len(x)`` and ``window="boxcar"`` for the raw
    cross-periodogram.
    """
    dt = check_positive(dt, "dt")
    return _welch_blocks(x, y, dt, nperseg, noverlap, window, detrend)


def spectrum_integral(spec: Spectrum) -> np.ndarray:
    """``∫_0^{f_max} S df`` by the rectangle rule with half weight at f = 0 and Nyquist.

    For a :func:`periodogram` this equals ``<v^2> / (4π)`` exactly (Parseval); for a
    Welch estimate it does so in expectation (window-weighted mean square).
    """
    f = np.asarray(spec.f)
    if f.size < 2:
        raise ValueError("spec: need at least two frequency bins")
    df = f[1] - f[0]
    w = np.full(f.size, df)
    w[0] = 0.5 * df
    if spec.nyquist_included:
        w[-1] = 0.5 * df
    return np.tensordot(w, np.asarray(spec.s), axes=(0, 0))


def zero_frequency_limit(spec: Spectrum, n_bins: int = 3) -> tuple[np.ndarray, float]:
    """Estimate ``S(f -> 0)``: the mean of ``S`` over the ``n_bins`` lowest ``f > 0``.

    Returns the estimate and the upper frequency used. The ``f = 0`` bin is skipped: it
    carries the squared mean of the signal, not the ``f -> 0`` limit of eq. 2.1's
    expectation when there is a drift. ``MSD/t -> 2π S(f -> 0)``.
    """
    if n_bins < 1 or n_bins >= len(spec.f):
        raise ValueError(f"n_bins: must lie in [1, {len(spec.f) - 1}], got {n_bins}")
    return np.mean(np.asarray(spec.s)[1 : n_bins + 1], axis=0), float(spec.f[n_bins])

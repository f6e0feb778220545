"""Centre-of-mass drift (fig. 5.2b) and the asymmetric friction slopes γ± (fig. 5.5)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._arrays import DEFAULT_BLOCK_VALUES, ArrayLike, iter_blocks, read_block, shape_of


@dataclass(frozen=True)
class DriftStats:
    """Time average ``mean`` = ⟨V^CM⟩ and time variance ``variance`` = σ²(V^CM) per
    component; ``mean_error`` is the batch-means standard error of the mean
    (``n_batches`` consecutive batches, so it accounts for the long correlations a
    sample-count error would ignore)."""

    mean: np.ndarray
    variance: np.ndarray
    mean_error: np.ndarray
    n_samples: int
    n_batches: int


def drift_velocity(velocity: ArrayLike, n_batches: int = 10) -> DriftStats:
    """⟨V⟩ and σ²(V) of a centre-of-mass velocity ``(n,)`` or ``(n, d)`` (fig. 5.2b).

    Read in blocks (h5py datasets welcome); the variance is the population variance
    ``<(V - <V>)^2>`` over time.
    """
    shape = shape_of(velocity, "velocity")
    if len(shape) not in (1, 2):
        raise ValueError(f"velocity: expected (n,) or (n, d), got {shape}")
    n = shape[0]
    if n_batches < 2 or n < n_batches:
        raise ValueError(f"n_batches: need 2 <= n_batches <= n={n}, got {n_batches}")
    edges = np.linspace(0, n, n_batches + 1).astype(np.int64)
    means, m2, counts = [], [], []
    for a, b in zip(edges[:-1], edges[1:]):
        bm = np.zeros(shape[1:])
        bs = np.zeros(shape[1:])
        k_tot = 0
        for s, e in iter_blocks(int(b - a), DEFAULT_BLOCK_VALUES):
            blk = read_block(velocity, int(a) + s, int(a) + e, "velocity")
            k = e - s
            mu = blk.mean(axis=0)
            ss = ((blk - mu) ** 2).sum(axis=0)
            tot = k_tot + k
            delta = mu - bm
            bs = bs + ss + delta**2 * k_tot * k / tot
            bm = bm + delta * k / tot
            k_tot = tot
        means.append(bm)
        m2.append(bs)
        counts.append(k_tot)
    means_a, m2_a, cnt = np.array(means), np.array(m2), np.array(counts, dtype=np.float64)
    shape_c = (-1,) + (1,) * (means_a.ndim - 1)
    mean = (means_a * cnt.reshape(shape_c)).sum(axis=0) / n
    total_ss = m2_a.sum(axis=0) + (cnt.reshape(shape_c) * (means_a - mean) ** 2).sum(axis=0)
    err = means_a.std(axis=0, ddof=1) / np.sqrt(n_batches)
    return DriftStats(
        mean=np.atleast_1d(mean), variance=np.atleast_1d(total_ss / n),
        mean_error=np.atleast_1d(err), n_samples=n, n_batches=n_batches,
    )


def drift_from_positions(time: ArrayLike, position: ArrayLike) -> np.ndarray:
    """Mean drift velocity ``(X(T) - X(0)) / T`` from the endpoints of a trajectory
    (equal to the time average of V for a continuous trajectory; needs no velocity)."""
    t = np.asarray(time, dtype=np.float64)
    shape = shape_of(position, "position")
    if t.ndim != 1 or t.size != shape[0] or t.size < 2:
        raise ValueError(f"time: expected {shape[0]} >= 2 increasing times, got shape {t.shape}")
    span = float(t[-1] - t[0])
    if span <= 0:
        raise ValueError("time: the last time must exceed the first")
    first = read_block(position, 0, 1, "position")[0]
    last = read_block(position, shape[0] - 1, shape[0], "position")[0]
    return np.atleast_1d((last - first) / span)


def ensemble_drift(stats: list[DriftStats]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Average over independent realisations (the error bars of fig. 5.2b).

    Returns ``(mean of ⟨V⟩, its standard error, mean of σ²(V), its standard error)``
    over the realisations (standard errors need at least two).
    """
    if len(stats) < 2:
        raise ValueError(f"stats: need at least two realisations, got {len(stats)}")
    means = np.array([s.mean for s in stats])
    vars_ = np.array([s.variance for s in stats])
    k = np.sqrt(len(stats))
    return means.mean(axis=0), means.std(axis=0, ddof=1) / k, vars_.mean(axis=0), vars_.std(axis=0, ddof=1) / k


@dataclass(frozen=True)
class FrictionSlopes:
    """``gamma_plus = |<F | v >= 0>| / <v | v >= 0>`` and ``gamma_minus`` likewise for
    ``v < 0`` (fig. 5.5 caption); ``n_plus``/``n_minus`` samples on each side. A drift goes
    the way of the smaller slope (less friction)."""

    gamma_plus: float
    gamma_minus: float
    n_plus: int
    n_minus: int


def friction_slopes(velocity: ArrayLike, force: ArrayLike) -> FrictionSlopes:
    """The slopes γ± of the force-velocity cloud of fig. 5.5 (1-D series, blocks).

    ``velocity`` is the x velocity of the particles touching the plate (the thesis uses
    ``Σ_j v_xj`` of the bottom layer), ``force`` the total x tangential plate force.
    """
    sv, sf = shape_of(velocity, "velocity"), shape_of(force, "force")
    if len(sv) != 1 or sv != sf:
        raise ValueError(f"force: expected two 1-D series of equal length, got {sv} and {sf}")
    sums = np.zeros(6)  # n+, Σv+, ΣF+, n-, Σv-, ΣF-
    for a, b in iter_blocks(sv[0], DEFAULT_BLOCK_VALUES):
        v, f = read_block(velocity, a, b, "velocity"), read_block(force, a, b, "force")
        pos = v >= 0
        sums += [pos.sum(), v[pos].sum(), f[pos].sum(), (~pos).sum(), v[~pos].sum(), f[~pos].sum()]
    n_p, n_m = int(sums[0]), int(sums[3])
    if n_p == 0 or n_m == 0:
        raise ValueError("velocity: needs samples of both signs to define γ+ and γ-")
    vp, fp = sums[1] / n_p, sums[2] / n_p
    vm, fm = sums[4] / n_m, sums[5] / n_m
    if vp == 0.0:
        raise ValueError("velocity: all non-negative samples are zero, γ+ undefined")
    return FrictionSlopes(gamma_plus=abs(fp) / vp, gamma_minus=abs(fm) / abs(vm), n_plus=n_p, n_minus=n_m)

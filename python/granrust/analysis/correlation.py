"""The covariance estimator ``C(x, y)`` of eq. 3.3 (order parameter of fig. 3.2a)."""
from __future__ import annotations

from ._arrays import DEFAULT_BLOCK_VALUES, ArrayLike, iter_blocks, read_block, shape_of


def _moments(x: ArrayLike, y: ArrayLike) -> tuple[int, float, float, float]:
    """``n`` and the centred sums ``Σx'^2, Σy'^2, Σx'y'`` by Chan's pairwise update."""
    n_tot = 0
    mx = my = 0.0
    sxx = syy = sxy = 0.0
    n = shape_of(x, "x")[0]
    for a, b in iter_blocks(n, DEFAULT_BLOCK_VALUES):
        xb, yb = read_block(x, a, b, "x"), read_block(y, a, b, "y")
        k = b - a
        bx, by = float(xb.mean()), float(yb.mean())
        dxb, dyb = xb - bx, yb - by
        bxx, byy, bxy = float(dxb @ dxb), float(dyb @ dyb), float(dxb @ dyb)
        dx, dy = bx - mx, by - my
        tot = n_tot + k
        sxx += bxx + dx * dx * n_tot * k / tot
        syy += byy + dy * dy * n_tot * k / tot
        sxy += bxy + dx * dy * n_tot * k / tot
        mx += dx * k / tot
        my += dy * k / tot
        n_tot = tot
    return n_tot, sxx, syy, sxy


def covariance_c(x: ArrayLike, y: ArrayLike) -> float:
    """``C(x, y) = 1 - <(x' - y')^2> / (<x'^2> + <y'^2>)``, eq. 3.3, with ``x' = x - <x>``.

    Equivalently ``2 <x'y'> / (<x'^2> + <y'^2>)``: 1 for ``y = x``, 0 for independent
    signals, ``1 - ε^2/(2 + ε^2)`` for ``y = x + ε·noise`` with unit variances, -1 for
    ``y = -x``. Unlike Pearson's coefficient it is not scale invariant: it also drops when
    ``y = a x`` with ``a != 1`` (``2a/(1 + a^2)``), which is the point of the thesis' use —
    the vane angle θ must *follow* Θ_c, not merely be proportional to it. The averages run
    over all samples (time); ``x``, ``y`` are 1-D series of equal length, arrays or h5py
    datasets (read in blocks).
    """
    sx, sy = shape_of(x, "x"), shape_of(y, "y")
    if len(sx) != 1 or sx != sy:
        raise ValueError(f"y: expected two 1-D series of equal length, got {sx} and {sy}")
    if sx[0] < 2:
        raise ValueError("x: need at least 2 samples")
    _, sxx, syy, sxy = _moments(x, y)
    if sxx + syy == 0.0:
        raise ValueError("x: x and y are both constant, C(x, y) is undefined")
    return float(2.0 * sxy / (sxx + syy))

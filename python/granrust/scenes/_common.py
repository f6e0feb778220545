"""Helpers shared by the scene builders (not public API)."""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from granrust import system as _system
from granrust.errors import SceneError
from granrust.observables import TRACKERS


def grain_radii(n: int, radius: float | Sequence[float], fractions: Sequence[float] | None,
                seed: int) -> np.ndarray:
    """Per-grain radii: one radius, or a mix of radii in the given number ``fractions``
    (equal numbers by default), rounded to whole grains (largest remainders) and
    shuffled with ``seed``."""
    if n < 0:
        raise SceneError(f"n_grains = {n}: must be >= 0")
    sizes = np.atleast_1d(np.asarray(radius, dtype=np.float64))
    if sizes.ndim != 1 or len(sizes) == 0 or not np.all(np.isfinite(sizes) & (sizes > 0)):
        raise SceneError(f"radius = {radius}: expected a positive radius or a list of them")
    if len(sizes) == 1:
        if fractions is not None and len(fractions) != 1:
            raise SceneError("fractions given for a single radius")
        return np.full(n, sizes[0])
    f = np.full(len(sizes), 1.0 / len(sizes)) if fractions is None else np.asarray(fractions, dtype=np.float64)
    if f.shape != sizes.shape or np.any(f < 0) or not math.isclose(f.sum(), 1.0, rel_tol=1e-9):
        raise SceneError(f"fractions = {fractions}: need one non-negative fraction per radius, summing to 1")
    counts = np.floor(f * n).astype(int)
    rest = n - counts.sum()
    counts[np.argsort(-(f * n - counts), kind="stable")[:rest]] += 1
    radii = np.repeat(sizes, counts)
    np.random.default_rng([seed, 7]).shuffle(radii)
    return radii


def kernel_class(name: str) -> Any:
    """A class of granrust.system that the scene needs (rigid bodies, lid)."""
    cls = getattr(_system, name, None)
    if cls is None:
        raise SceneError(f"this scene needs granrust.system.{name}, which the installed kernel lacks")
    return cls


def sphere_volume(radii: np.ndarray) -> float:
    return float(np.sum(4.0 / 3.0 * math.pi * np.asarray(radii) ** 3))


def check_arrays(n: int, positions: Any, velocities: Any, omegas: Any) -> tuple:
    out = []
    for name, a in (("positions", positions), ("velocities", velocities), ("omegas", omegas)):
        if a is None:
            out.append(None)
            continue
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (n, 3):
            raise SceneError(f"{name} must have shape ({n}, 3), got {a.shape}")
        out.append(a)
    return tuple(out)


def tracking(track: Sequence[str], bottom: int | None, axis: tuple[float, float],
             walls: Sequence[int] = ()) -> dict:
    """System keyword arguments for the accumulating observables in ``track`` (the
    ``wall_force`` of the ``bottom`` wall and of the extra ``walls``), about the vertical
    ``axis``; the flags are the kernel registry's (:data:`granrust.observables.TRACKERS`)."""
    unknown = sorted(set(track) - set(TRACKERS))
    if unknown:
        raise SceneError(f"track = {list(track)}: {unknown} cannot be tracked; expected some of {sorted(TRACKERS)}")
    kwargs: dict[str, Any] = {"axis": (float(axis[0]), float(axis[1]))}
    kwargs.update({TRACKERS[name]: True for name in track if name != "wall_force"})
    tracked_walls = set(map(int, walls))
    if "wall_force" in track:
        if bottom is None:
            raise SceneError("track = ['wall_force']: the scene has no bottom wall")
        tracked_walls.add(bottom)
    if tracked_walls:
        kwargs[TRACKERS["wall_force"]] = sorted(tracked_walls)
    return kwargs

"""Initial packings: lattices and random velocities."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granrust.errors import SceneError

# Fractional coordinates of the four sites of the face-centred cubic unit cell.
_FCC_BASIS = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]])


@dataclass(frozen=True)
class LatticePacking:
    """Positions of a packing in the periodic box ``[0, box)^3``."""

    positions: np.ndarray
    box: np.ndarray
    radius: float

    @property
    def volume_fraction(self) -> float:
        return len(self.positions) * 4.0 / 3.0 * math.pi * self.radius**3 / float(np.prod(self.box))


def fcc_box(cells: int, radius: float, volume_fraction: float) -> LatticePacking:
    """``4 cells^3`` spheres on a face-centred cubic lattice filling a cubic periodic box at
    the given volume fraction (at most the close-packed pi/(3 sqrt 2) = 0.7405, where
    neighbours touch)."""
    close_packed = math.pi / (3 * math.sqrt(2))
    if not 0 < volume_fraction <= close_packed:
        raise SceneError(f"volume_fraction = {volume_fraction}: must be in (0, {close_packed:.4f}]")
    if cells < 1:
        raise SceneError(f"cells = {cells}: must be >= 1")
    a = (16.0 / 3.0 * math.pi * radius**3 / volume_fraction) ** (1.0 / 3.0)
    grid = np.stack(np.meshgrid(*[np.arange(cells)] * 3, indexing="ij"), axis=-1).reshape(-1, 1, 3)
    positions = ((grid + _FCC_BASIS[None]) * a).reshape(-1, 3) + 0.25 * a
    return LatticePacking(positions=positions, box=np.full(3, cells * a), radius=radius)


def gaussian_velocities(n: int, sigma: float, seed: int, *, zero_momentum: bool = True) -> np.ndarray:
    """Independent Gaussian velocity components of standard deviation ``sigma``, optionally
    with the mean removed so that the total momentum is zero."""
    v = np.random.default_rng(seed).normal(0.0, sigma, size=(n, 3))
    if zero_momentum and n > 0:
        v -= v.mean(axis=0)
    return v

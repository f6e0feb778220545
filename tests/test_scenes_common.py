"""Packings shared by the scene tests (poured once per test session), and a check of the
cache itself. Imported by tests/test_scenes_*.py as a plain module."""
from __future__ import annotations

import functools

import numpy as np

from granrust.scenes import vibrated_cylinder


@functools.lru_cache(maxsize=None)
def _poured(n: int, seed: int) -> tuple:
    scene = vibrated_cylinder(n, drive="static", seed=seed)
    s = scene.system
    return s.position, s.velocity, s.omega, s.radius, scene.preparation["pour"]


def poured_cylinder(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
    """(positions, velocities, omegas, radii, pour record) of ``n`` grains poured into the
    thesis container with ``seed`` (copies: the cache is never modified)."""
    p, v, w, r, info = _poured(n, seed)
    return p.copy(), v.copy(), w.copy(), r.copy(), dict(info)


def test_cache_returns_independent_copies():
    a = poured_cylinder(20, 1)
    a[0][:] = 0.0
    b = poured_cylinder(20, 1)
    assert not np.all(b[0] == 0.0)

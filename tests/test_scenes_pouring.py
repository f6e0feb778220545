"""Filling the cone-based cylinder by random pouring (issue 3).

The full issue check runs here: 2,600 grains (about 8 s on one core) are poured, every
grain must end inside the container and the bulk packing fraction, measured by Monte Carlo
point sampling in the region at least two diameters away from the cone, the cylinder and
the free surface, must lie between 0.55 and 0.64 (random loose to random close packing
of frictional spheres).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from granrust.scenes import ConeCylinder, vibrated_cylinder
from granrust.scenes.pouring import KE_THRESHOLD_MGD, BoxColumn, FunnelColumn, random_insertion

D = 4e-3


def free_surface(positions: np.ndarray, radii: np.ndarray, c: ConeCylinder, cell: float = 2 * D) -> float:
    """Median over vertical columns (square cells of side ``cell`` well inside the cylinder)
    of the top of the highest grain in the column."""
    inner = c.rho(positions) < c.radius - 2 * D
    keys = np.floor(positions[inner, :2] / cell).astype(int)
    tops: dict[tuple[int, int], float] = {}
    for k, z in zip(map(tuple, keys), positions[inner, 2] + radii[inner]):
        tops[k] = max(tops.get(k, -np.inf), z)
    return float(np.median(list(tops.values())))


def bulk_packing_fraction(positions: np.ndarray, radii: np.ndarray, c: ConeCylinder, margin: float,
                          samples: int = 400_000, seed: int = 0) -> tuple[float, int]:
    """Fraction of random points covered by grains, among points at least ``margin`` from
    the walls and below the free surface by ``margin``."""
    rng = np.random.default_rng(seed)
    top = free_surface(positions, radii, c) - margin
    rho = c.radius * np.sqrt(rng.uniform(size=samples))
    phi = rng.uniform(0, 2 * math.pi, samples)
    z = rng.uniform(0, top, samples)
    q = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
    q = q[c.clearance(q, 0.0) >= margin]
    tree = cKDTree(positions)
    covered = np.zeros(len(q), dtype=bool)
    for r in np.unique(radii):
        sel = np.flatnonzero(radii == r)
        d, _ = cKDTree(positions[sel]).query(q)
        covered |= d < r
    del tree
    return float(covered.mean()), len(q)


def test_2600_grains_end_inside_the_container(thesis_pour):
    p, _, _, r, info = thesis_pour
    c = ConeCylinder()
    # overlap with a wall at most the contact's static compression (well below 1 % of R)
    assert np.all(c.inside(p, r, tolerance=0.01 * 2e-3))
    assert np.all(c.rho(p) + r <= c.radius * (1 + 1e-3))
    assert info["settled"] and info["final_mean_kinetic_energy"] < info["ke_threshold"]
    m = 8000 * 4 / 3 * math.pi * 2e-3**3
    assert info["ke_threshold"] == pytest.approx(KE_THRESHOLD_MGD * m * 9.81 * D, rel=1e-12)


def test_2600_grains_bulk_packing_fraction(thesis_pour):
    p, _, _, r, _ = thesis_pour
    c = ConeCylinder()
    phi, n = bulk_packing_fraction(p, r, c, margin=2 * D)
    assert n > 20_000  # the bulk region is large enough to measure
    assert 0.55 < phi < 0.64
    surface = free_surface(p, r, c)
    assert 0.025 < surface < 0.036   # about 31 mm: 2600 grains fill the funnel and ~19 mm above it


def test_packing_fraction_estimator_on_a_known_lattice():
    # the estimator itself, on a simple cubic lattice of touching spheres: pi / 6
    c = ConeCylinder()
    g = np.mgrid[-12:13, -12:13, 0:12].reshape(3, -1).T * D + (0.0, 0.0, 2e-3)
    g = g[c.clearance(g, 2e-3) >= 0]
    phi, _ = bulk_packing_fraction(g, np.full(len(g), 2e-3), c, margin=2 * D, samples=200_000)
    assert phi == pytest.approx(math.pi / 6, abs=0.01)


def test_pouring_is_reproducible_from_the_seed_and_mixes_radii():
    kw = dict(radius=[1.5e-3, 2e-3, 2.5e-3], max_pour_time=0.25)
    a = vibrated_cylinder(150, seed=5, **kw)
    b = vibrated_cylinder(150, seed=5, **kw)
    c = vibrated_cylinder(150, seed=6, **kw)
    assert np.array_equal(a.system.position, b.system.position)
    assert np.array_equal(a.system.radius, b.system.radius)
    assert not np.allclose(a.system.position, c.system.position)
    counts = [int(np.sum(np.isclose(a.system.radius, r))) for r in (1.5e-3, 2e-3, 2.5e-3)]
    assert counts == [50, 50, 50]
    assert np.all(ConeCylinder().inside(a.system.position, a.system.radius, tolerance=2e-5))


def test_random_insertion_leaves_no_overlap():
    rng = np.random.default_rng(1)
    radii = np.repeat([1e-3, 2e-3], 200)
    region = FunnelColumn(radius=0.045, slope=0.2757, z_top=0.05)
    p = random_insertion(radii, region, rng)
    d = np.linalg.norm(p[:, None] - p[None], axis=-1) - (radii[:, None] + radii[None])
    np.fill_diagonal(d, 1.0)
    assert d.min() >= 0
    assert np.all(ConeCylinder().clearance(p, radii) >= 0)
    # periodic: minimum-image distances
    box = BoxColumn(lo=(0.0, 0.0, 0.0), hi=(0.02, 0.02, 0.04), shrink=(False, False, True))
    q = random_insertion(np.full(100, 2e-3), box, rng, box=(0.02, 0.02, np.inf))
    dd = q[:, None] - q[None]
    dd[..., :2] -= 0.02 * np.round(dd[..., :2] / 0.02)
    dist = np.linalg.norm(dd, axis=-1)
    np.fill_diagonal(dist, 1.0)
    assert dist.min() >= 4e-3
    assert np.all((q[:, :2] >= 0) & (q[:, :2] < 0.02))

"""Contacts at rest carry exactly the Hertz force, with the default rules as with LAMMPS'.

The normal damping of the default rules acts on the end-of-step normal velocity, predicted
from the last step's accelerations of both grains (gravity and every other contact
included); at rest that velocity is zero and so is the damping, whatever else acts on the
grains. Each test starts away from equilibrium, lets the contacts' damping settle the
grains, checks that they are at rest, and compares every overlap with the Hertz overlap of
the load it carries, ``delta = (F / (kn sqrt(Reff)))^(2/3)`` (eq. 2.4 at rest), at the
default step 0.2 t_ray.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from granrust.scenes import TABLE_A1, TABLE_A3
from granrust.system import Lid, PlaneWall, System

R = 2e-3
RHO = 8000.0
G = 9.81
MASS = RHO * 4.0 / 3.0 * math.pi * R**3
#: Relative tolerance of a resting overlap (round-off of positions near 2 mm is 1e-16 m).
STATIC_TOL = 1e-9
#: A grain is at rest when its speed is below this (m/s): far below the g dt ~ 1e-4 m/s a
#: resting grain gains per step.
AT_REST = 1e-12


def hertz_overlap(load: float, kn: float, reff: float) -> float:
    return (load / (kn * math.sqrt(reff))) ** (2.0 / 3.0)


def settle(s: System, steps: int) -> None:
    s.run(steps)
    speed = np.abs(s.velocity).max()
    assert speed < AT_REST, f"the grains are not at rest after {steps} steps: |v| = {speed:.1e} m/s"


@pytest.mark.parametrize("convention", ["granrust", "lammps"])
def test_grain_on_a_wall_rests_at_the_hertz_overlap(convention):
    wall = TABLE_A1.wall
    expected = hertz_overlap(MASS * G, wall.kn, R)
    # Released with 30 % too little overlap: it sinks and the wall's damping settles it.
    s = System(np.array([[0.0, 0.0, R - 0.7 * expected]]), R, densities=RHO, contacts=TABLE_A1.grain,
               walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=wall)], convention=convention,
               domain=((-0.01, -0.01, -0.002), (0.01, 0.01, 0.02)))
    assert s.resolved_dt == pytest.approx(0.2 * 6.75e-5, rel=0.02)
    settle(s, 20000)
    overlap = R - s.position[0, 2]
    print(f"\n{convention}: overlap / Hertz - 1 = {overlap / expected - 1:.2e}")
    assert abs(overlap / expected - 1) < STATIC_TOL


@pytest.mark.parametrize("convention", ["granrust", "lammps"])
def test_stack_of_two_grains_rests_at_the_hertz_overlaps(convention):
    """The lower grain carries both weights on the wall, the pair contact one; both
    contacts have the strong damping of table A.3, which settles them quickly."""
    grain, wall = TABLE_A3.grain, TABLE_A3.wall
    wall_overlap = hertz_overlap(2 * MASS * G, wall.kn, R)
    pair_overlap = hertz_overlap(MASS * G, grain.kn, R / 2)
    z = np.array([R - 0.7 * wall_overlap, 0.0])
    z[1] = z[0] + 2 * R - 0.7 * pair_overlap
    s = System(np.column_stack([np.zeros(2), np.zeros(2), z]), R, densities=RHO, contacts=grain,
               walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=wall)], convention=convention,
               domain=((-0.01, -0.01, -0.002), (0.01, 0.01, 0.03)))
    settle(s, 30000)
    z = s.position[:, 2]
    errors = ((R - z[0]) / wall_overlap - 1, (2 * R - (z[1] - z[0])) / pair_overlap - 1)
    print(f"\n{convention}: wall overlap error {errors[0]:.2e}, pair overlap error {errors[1]:.2e}")
    assert max(abs(e) for e in errors) < STATIC_TOL


@pytest.mark.parametrize("convention", ["granrust", "lammps"])
def test_lid_on_grains_rests_at_the_hertz_overlaps(convention):
    """The 218 g lid of sec. 6.2 on 25 grains that do not touch each other (table A.3):
    each carries a 25th of the lid on its top and that plus its own weight on the plate."""
    wall = TABLE_A3.wall
    n_side, spacing = 5, 3 * R
    top_load = 0.218 * G / n_side**2
    top_overlap = hertz_overlap(top_load, wall.kn, R)
    plate_overlap = hertz_overlap(top_load + MASS * G, wall.kn, R)
    xy = (np.arange(n_side) + 0.5) * spacing
    x, y = np.meshgrid(xy, xy, indexing="ij")
    centre_z = R - 0.8 * plate_overlap
    pos = np.column_stack([x.ravel(), y.ravel(), np.full(n_side**2, centre_z)])
    length = n_side * spacing
    s = System(pos, R, densities=RHO, contacts=TABLE_A3.grain,
               walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=wall)],
               lid=Lid(height=centre_z + R - 0.8 * top_overlap, mass=0.218, params=wall),
               periodic=(True, True, False), domain=((0, 0, -0.002), (length, length, 0.03)), convention=convention)
    settle(s, 60000)
    lid = s.observe("lid")
    lid_z, lid_vz = lid["z"], lid["vz"]
    assert abs(lid_vz) < AT_REST
    z = s.position[:, 2]
    errors = np.concatenate([(R - z) / plate_overlap - 1, (z + R - lid_z) / top_overlap - 1])
    print(f"\n{convention}: largest overlap error {np.abs(errors).max():.2e} over the plate and lid contacts")
    assert np.abs(errors).max() < STATIC_TOL

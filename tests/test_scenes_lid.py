"""A lid resting on a packing: the bottom's load and Janssen screening (sec. 1.2.1, issue 3).

In a box periodic in x and y there are no side walls, so the bottom plate must carry the
whole weight of grains and lid: its normal force equals (sum m_i + M) g within 1 %.
In the cylinder with frictional walls part of the weight is carried by the side wall's
friction (Janssen), so the bottom carries less; with the walls' tangential interaction
off, the bottom carries it all again. The lid moves vertically only and rests on the
grains (its height stays put once settled).
"""
from __future__ import annotations

import numpy as np
import pytest

from granrust.scenes import LID_MASS, periodic_box, vibrated_cylinder
from granrust.system import STANDARD_GRAVITY as G


def mean_bottom_force(scene, steps: int = 2000, every: int = 100) -> tuple[float, float, float]:
    """Time-averaged vertical force of the grains on the bottom wall, and the lid's
    height at the start and end of the window."""
    s = scene.system
    z0 = s.observe("lid")["z"]
    forces = []
    for _ in range(steps // every):
        s.run(every)
        f = s.observe("wall_force", wall=scene.bottom_wall)
        forces.append(f["normal"][2] + f["tangential"][2])
    return float(np.mean(forces)), z0, s.observe("lid")["z"]


def test_bottom_of_a_periodic_box_carries_grains_and_lid():
    scene = periodic_box(300, drive="static", size=(0.03, 0.03), lid=True, seed=4, track=["wall_force"])
    s = scene.system
    weight = (float(np.sum(s.mass)) + LID_MASS) * G
    force, z0, z1 = mean_bottom_force(scene)
    # the force on the wall is minus the force on the grains: report its magnitude
    assert abs(force) == pytest.approx(weight, rel=0.01)
    assert z1 == pytest.approx(z0, abs=1e-5)                          # the lid rests
    top = float(np.max(s.position[:, 2] + s.radius))
    assert z1 == pytest.approx(top, abs=0.2e-3)                       # on the grains
    # independent of the observable: the grains' Hertz forces from their overlaps with the plate
    p, r = s.position, s.radius
    delta = np.clip(r - p[:, 2], 0.0, None)
    hertz = float(np.sum(scene.resolved["parameters"]["wall"]["kn"] * np.sqrt(r * delta) * delta))
    assert hertz == pytest.approx(weight, rel=0.02)


@pytest.fixture(scope="module")
def cylinder_packing():
    scene = vibrated_cylinder(1200, drive="static", seed=8)
    return scene.system.position


@pytest.mark.parametrize("tangential", [True, False])
def test_frictional_cylinder_walls_screen_the_bottom(cylinder_packing, tangential):
    scene = vibrated_cylinder(1200, drive="static", lid=True, seed=8, tangential_walls=tangential,
                              positions=cylinder_packing, track=["wall_force"])
    s = scene.system
    weight = (float(np.sum(s.mass)) + LID_MASS) * G
    force, _, _ = mean_bottom_force(scene)
    if tangential:
        assert abs(force) < 0.95 * weight
    else:
        assert abs(force) == pytest.approx(weight, rel=0.01)

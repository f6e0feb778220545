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

from test_scenes_common import poured_cylinder

from granrust.scenes import LID_MASS, TABLE_A1, periodic_box, vibrated_cylinder
from granrust.system import STANDARD_GRAVITY as G


def mean_bottom_force(scene, steps: int = 2000, every: int = 100, wall: int | None = None) -> tuple[float, float, float]:
    """Time-averaged vertical force of the grains on the bottom wall (or ``wall``), and the
    lid's height at the start and end of the window."""
    s = scene.system
    wall = scene.bottom_wall if wall is None else wall
    z0 = s.observe("lid")["z"]
    forces = []
    for _ in range(steps // every):
        s.run(every)
        f = s.observe("wall_force", wall=wall)
        forces.append(f["normal"][2] + f["tangential"][2])
    return float(np.mean(forces)), z0, s.observe("lid")["z"]


def test_bottom_of_a_periodic_box_carries_grains_and_lid():
    scene = periodic_box(300, drive="static", size=(0.03, 0.03), lid=True, seed=4, track=["wall_force"])
    s = scene.system
    weight = (float(np.sum(s.mass)) + LID_MASS) * G
    kn = scene.resolved["parameters"]["wall"]["kn"]
    z0 = s.observe("lid")["z"]
    # The lid's slow residual bounce on the column (its contacts are damped with the grains'
    # mass) modulates the bottom force by a few %: average over 20000 steps (0.27 s).
    observed, hertz = [], []
    for _ in range(100):
        s.run(200)
        f = s.observe("wall_force", wall=scene.bottom_wall)
        observed.append(f["normal"][2] + f["tangential"][2])
        # independent of the observable: the grains' Hertz forces from their overlaps with
        # the plate (plane z = 0, static)
        p, r = s.position, s.radius
        delta = np.clip(r - p[:, 2], 0.0, None)
        hertz.append(float(np.sum(kn * np.sqrt(r * delta) * delta)))
    z1 = s.observe("lid")["z"]
    # the force on the wall is minus the force on the grains: report its magnitude
    assert abs(np.mean(observed)) == pytest.approx(weight, rel=0.01)
    assert z1 == pytest.approx(z0, abs=0.01 * 4e-3)   # the lid rests (moves < 1 % of d in 0.27 s)
    top = float(np.max(s.position[:, 2] + s.radius))
    assert z1 == pytest.approx(top, abs=0.2e-3)                       # on the grains
    assert np.mean(hertz) == pytest.approx(weight, rel=0.02)


@pytest.mark.parametrize("tangential", [True, False])
def test_frictional_cylinder_walls_screen_the_bottom(tangential):
    p, v, w, _, _ = poured_cylinder(2600, 11)
    scene = vibrated_cylinder(2600, drive="static", lid=True, seed=11, tangential_walls=tangential,
                              params=TABLE_A1, positions=p, velocities=v, omegas=w,
                              track=["wall_force"], track_walls=[1])
    s = scene.system
    weight = (float(np.sum(s.mass)) + LID_MASS) * G
    bottom, _, _ = mean_bottom_force(scene)
    side, _, _ = mean_bottom_force(scene, wall=1)
    # force balance: the cone and the cylinder carry grains and lid together
    assert abs(bottom + side) == pytest.approx(weight, rel=0.005)
    if tangential:
        # the short column (about 20 mm above the funnel's rim in a 90 mm cylinder) is
        # screened by a few per cent only, but clearly
        assert abs(bottom) < 0.995 * weight
        assert abs(side) > 0.005 * weight
    else:
        assert abs(bottom) == pytest.approx(weight, rel=0.002)
        assert abs(side) < 1e-6 * weight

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

from granrust.scenes import LID_MASS, TABLE_A1, periodic_box, vibrated_cylinder
from granrust.system import STANDARD_GRAVITY as G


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


def mean_forces(scene, walls: tuple[int, ...], steps: int = 2000, every: int = 100) -> list[float]:
    """Time-averaged vertical force of the grains on each of ``walls``, over the same window."""
    s = scene.system
    samples = []
    for _ in range(steps // every):
        s.run(every)
        samples.append([sum(s.observe("wall_force", wall=w)[k][2] for k in ("normal", "tangential")) for w in walls])
    return [float(f) for f in np.mean(samples, axis=0)]


@pytest.mark.parametrize("tangential", [True, False])
def test_frictional_cylinder_walls_screen_the_bottom(thesis_pour, tangential):
    """Janssen screening needs friction mobilised by the grains sliding down along the wall.
    In this short, wide column (about 20 mm above the funnel's rim in a 90 mm cylinder) a
    218 g lid mobilises it only marginally: the wall's share is a few 1e-3 of the weight, of
    either sign, set by the lid's last rebound after it was put down (measured). A lid of
    four times that mass (872 g) compacts the column enough to load the wall clearly:
    0.93 % of the weight measured (twice the mass gave 0.7 % with the single-contact apex,
    0.17 % since the apex has its two contacts; eight times, 1.1 %)."""
    p, v, w, _, _ = thesis_pour
    lid_mass = 4 * LID_MASS
    scene = vibrated_cylinder(2600, drive="static", lid=lid_mass, seed=11, tangential_walls=tangential,
                              params=TABLE_A1, positions=p, velocities=v, omegas=w,
                              track=["wall_force"], track_walls=[1])
    s = scene.system
    weight = (float(np.sum(s.mass)) + lid_mass) * G
    bottom, side = mean_forces(scene, (scene.bottom_wall, 1))
    print(f"\ntangential walls {tangential}: bottom carries {abs(bottom) / weight:.4f} W, "
          f"the cylinder {-side / weight:+.4f} W")
    # force balance: the cone and the cylinder carry grains and lid together
    assert abs(bottom + side) == pytest.approx(weight, rel=0.005)
    if tangential:
        assert abs(bottom) < 0.995 * weight
        assert -side > 0.005 * weight
    else:
        assert abs(bottom) == pytest.approx(weight, rel=0.002)

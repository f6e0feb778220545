"""Angular momentum about the container axis, M_ax + M_rot (sec. 3.1.4, issue 3).

With the tangential interaction of the cone and cylinder walls off, the walls push along
their normals, which lie in planes through the axis, and gravity and the drive are
vertical: no external torque about the axis acts, and grain pairs conserve angular
momentum exactly (tangential force at the contact point). M_ax + M_rot must then stay at
its initial value to 1e-9 of its fluctuation scale (the standard deviation of M_ax over
the run) for 10^4 steps of a vibrated dense packing; with the walls' tangential
interaction on, it must not. M is computed here from the grains' positions, velocities
and spins, independently of the kernel's observable.
"""
from __future__ import annotations

import numpy as np
import pytest

from granrust.scenes import vibrated_cylinder

N = 800
STEPS = 10_000
EVERY = 100


@pytest.fixture(scope="module")
def packing():
    scene = vibrated_cylinder(N, seed=21, drive="static")
    s = scene.system
    return s.position, s.velocity, s.omega


def angular_momentum(system, axis=(0.0, 0.0)) -> tuple[float, float]:
    p, v, w = system.unwrapped_position, system.velocity, system.omega
    m, r = system.mass, system.radius
    x, y = p[:, 0] - axis[0], p[:, 1] - axis[1]
    m_ax = float(np.sum(m * (x * v[:, 1] - y * v[:, 0])))
    m_rot = float(np.sum(0.4 * m * r**2 * w[:, 2]))
    return m_ax, m_rot


def history(packing, tangential: bool) -> np.ndarray:
    p, v, w = packing
    scene = vibrated_cylinder(N, gamma=39.8, freq=200.0, seed=21, tangential_walls=tangential,
                              positions=p, velocities=v, omegas=w)
    s = scene.system
    out = [angular_momentum(s)]
    for _ in range(STEPS // EVERY):
        s.run(EVERY)
        out.append(angular_momentum(s))
        # the kernel's observable (about the scene's axis) agrees with this computation
        k = s.observe("angular_momentum")
        assert (k["m_ax"], k["m_rot"]) == pytest.approx(out[-1], rel=1e-10, abs=1e-20)
    return np.array(out)


def test_total_angular_momentum_is_conserved_without_wall_friction(packing):
    h = history(packing, tangential=False)
    total = h.sum(axis=1)
    scale = h[:, 0].std()
    assert scale > 0 and h[:, 1].std() > 0  # both parts fluctuate: the packing is vibrated
    drift = np.max(np.abs(total - total[0]))
    assert drift <= 1e-9 * scale, (drift, scale)


def test_wall_friction_breaks_the_conservation(packing):
    h = history(packing, tangential=True)
    total = h.sum(axis=1)
    scale = h[:, 0].std()
    assert np.max(np.abs(total - total[0])) > 1e-3 * scale

"""The builders' drive: the noise signal's start, reproducibility from the seed."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granrust.scenes import TABLE_A2, periodic_box, vibrated_cylinder
from granrust.scenes.drive import initial_displacement
from granrust.system import ContactParams, NoiseMotion

R = 2e-3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noise_start_displacement_is_where_the_kernel_puts_the_plate(seed):
    motion = NoiseMotion(gamma=39.8, seed=seed, components=512)
    u0 = initial_displacement(motion)
    assert abs(u0) > 1e-6  # a random multisine does not start at zero
    # a grain placed exactly on the plate's t = 0 surface, at rest, with an undamped wall
    # contact and a tiny step: after one step it is compressed by at most the plate's travel
    params = TABLE_A2.with_(wall=ContactParams(kn=617e5))
    scene = periodic_box(1, drive=motion, size=(0.02, 0.02), params=params, dt=1e-8,
                         positions=[[0.0, 0.0, R]], velocities=[[0.0, 0.0, 0.0]])
    s = scene.system
    assert s.position[0, 2] == pytest.approx(R + u0, abs=1e-15)
    v_max = 5 * 39.8 * 9.81 / math.sqrt(2) / (2 * math.pi * 200.0)  # generous bound on the plate's speed
    s.run(1)
    f_bound = 617e5 * math.sqrt(R) * (v_max * 1e-8) ** 1.5
    assert abs(s.force[0, 2]) <= f_bound
    # were the plate at its rest position instead, the grain would be compressed by |u0|
    assert 617e5 * math.sqrt(R) * abs(u0) ** 1.5 > 1e4 * f_bound


def test_noise_drive_is_reproducible_from_its_seed():
    base = vibrated_cylinder(200, drive="static", seed=3, max_pour_time=0.3).system
    p, v = base.position, base.velocity

    def run(noise_seed: int) -> np.ndarray:
        sc = vibrated_cylinder(200, gamma=30.0, drive=NoiseMotion(gamma=30.0, seed=noise_seed, components=256),
                               positions=p, velocities=v)
        sc.system.run(3000)
        return sc.system.position

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_noise_scene_records_the_gamma_definition():
    sc = vibrated_cylinder(50, gamma=25.0, drive="noise", seed=4, max_pour_time=0.3)
    d = sc.resolved["drive"]
    assert d["kind"] == "noise" and d["band"] == [200.0, 400.0] and d["gamma"] == 25.0
    assert d["gamma_definition"].startswith("sqrt(2) rms(acceleration) / g")


def test_noise_start_moves_grains_and_vane_with_the_container():
    motion = NoiseMotion(gamma=39.8, seed=1)
    u0 = initial_displacement(motion)
    at_rest = vibrated_cylinder(300, vane="free", drive="static", seed=3, max_pour_time=0.5)
    noisy = vibrated_cylinder(300, vane="free", drive=motion, seed=3, max_pour_time=0.5)
    assert np.allclose(noisy.system.position, at_rest.system.position + (0.0, 0.0, u0), atol=1e-15, rtol=0)
    a, b = at_rest.bodies[0], noisy.bodies[0]
    assert b.centre[2] == pytest.approx(a.centre[2] + u0, abs=1e-15) and b.angle == a.angle

"""The binding's typed specs (granrust._core.Contact, Wall, Drive, Clump, Lid, Tracking,
Grains, Domain): bad arguments raise SceneError naming the argument, and a system built
from the specs alone has the physics they describe (checked against closed forms)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from granrust import PlaneWall, SceneError, System, _core
from helpers_core import R, RHO

NAN = float("nan")
STEEL = dict(kn=153e6, kt=190e6, gamma_n=3.1e4, gamma_t=9.3e3, mu=0.5, alpha_n=0.0)
MASS = RHO * 4.0 / 3.0 * math.pi * R**3


def contact(**kw) -> _core.Contact:
    return _core.Contact(**{**STEEL, **kw})


def grains(position, velocity=None) -> _core.Grains:
    x = np.asarray(position, dtype=np.float64)
    n = len(x)
    v = np.zeros((n, 3)) if velocity is None else np.asarray(velocity, dtype=np.float64)
    return _core.Grains(x, v, np.zeros((n, 3)), np.full(n, R), np.full(n, MASS), np.zeros(n, dtype=np.int64))


def table() -> np.ndarray:
    return np.array([[[STEEL[k] for k in ("kn", "kt", "gamma_n", "gamma_t", "mu", "alpha_n")]]])


BOX = _core.Domain((-0.02, -0.02, -0.02), (0.02, 0.02, 0.02))


@pytest.mark.parametrize("make, pattern", [
    (lambda: contact(kn=0.0), r"invalid value contact\.kn = 0: must be finite and > 0"),
    (lambda: contact(mu=NAN), r"invalid value contact\.mu = NaN"),
    (lambda: _core.Wall.plane((0, 0, 0), (0, 0, 0), contact()), r"plane\.normal must be a non-zero vector"),
    (lambda: _core.Wall.plane((0, 0, NAN), (0, 0, 1), contact()), r"plane\.point\[2\] = NaN is not finite"),
    (lambda: _core.Wall.cylinder(-1.0, (0, 0), contact()), r"invalid value cylinder\.radius = -1: must be > 0"),
    (lambda: _core.Wall.cone((0, 0, 0), 2.0, contact()), r"invalid value cone\.slope = 2: must be in \(0, pi/2\)"),
    (lambda: _core.Wall.plane((0, 0, 0), (0, 0, 1), contact(), arm="middle"),
     r"arm = 'middle': expected 'contact' or 'surface'"),
    (lambda: _core.Wall.mesh(np.zeros((3, 2)), np.zeros((1, 3), dtype=np.int64), contact()),
     r"mesh\.vertices must have shape \(N, 3\)"),
    (lambda: _core.Drive.sine(1e-3, 50.0, 0.0, (0, 0, 0)), r"drive\.direction must be a non-zero vector"),
    (lambda: _core.Drive.noise(1.0, (400.0, 200.0), 8, 0, (0, 0, 1), 9.81), r"drive\.band = \[400\.0, 200\.0\]"),
    (lambda: _core.Drive.noise(1.0, (200.0, 400.0), 0, 0, (0, 0, 1), 9.81), r"drive\.components must be >= 1"),
    (lambda: _core.Clump([0, -1], (0, 0, 0)), r"body\.members has the invalid index -1"),
    (lambda: _core.Clump([0], (0, 0, 0), omega=NAN), r"body\.omega\[0\] = NaN is not finite"),
    (lambda: _core.Tracking((NAN, 0.0)), r"tracking\.collective_axis\[0\] = NaN is not finite"),
    (lambda: _core.Grains(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)), np.full(2, R), np.full(2, MASS),
                          np.array([0, -1])), r"invalid value species\[1\] = -1: must be a non-negative species index"),
    (lambda: _core.Grains(np.zeros((2, 2)), np.zeros((2, 3)), np.zeros((2, 3)), np.full(2, R), np.full(2, MASS),
                          np.zeros(2, dtype=np.int64)), r"position must have shape \(N, 3\), got \[2, 2\]"),
])
def test_a_bad_argument_is_named(make, pattern):
    with pytest.raises(SceneError, match=pattern):
        make()


def test_the_kernel_checks_what_a_spec_leaves_to_it():
    """Lengths, masses and the lid's plane are checked once, by the kernel, when used."""
    g = grains([[0.0, 0.0, 0.0]])
    tilted = _core.Wall.plane((0.0, 0.0, 0.01), (0.0, 1.0, -1.0), contact())
    with pytest.raises(SceneError, match=r"invalid value lid\.wall = 0: the index of an undriven horizontal plane"):
        _core.System(g, table(), BOX, (0.0, 0.0, -9.81), 1e-6, lid=_core.Lid(tilted, 0.1))
    flat = _core.Wall.plane((0.0, 0.0, 0.01), (0.0, 0.0, -1.0), contact())
    with pytest.raises(SceneError, match=r"invalid value lid\.mass = 0: must be finite and > 0"):
        _core.System(g, table(), BOX, (0.0, 0.0, -9.81), 1e-6, lid=_core.Lid(flat, 0.0))
    short = _core.Grains(np.zeros((1, 3)), np.zeros((2, 3)), np.zeros((1, 3)), np.full(1, R), np.full(1, MASS),
                         np.zeros(1, dtype=np.int64))
    with pytest.raises(SceneError, match=r"velocity has length 2, expected 1"):
        _core.System(short, table(), BOX, (0.0, 0.0, -9.81), 1e-6)
    with pytest.raises(SceneError, match=r"invalid value body\[0\]\.members = 5"):
        _core.System(g, table(), BOX, (0.0, 0.0, -9.81), 1e-6, bodies=[_core.Clump([5], (0, 0, 0))])


def test_the_python_front_names_the_wall_of_a_bad_spec():
    with pytest.raises(SceneError, match=r"walls\[1\]: plane\.normal must be a non-zero vector"):
        System(np.zeros((1, 3)), R, walls=[PlaneWall(point=(0.0, 0.0, -0.01), normal=(0.0, 0.0, 1.0)),
                                           PlaneWall(point=(0.0, 0.0, 0.01), normal=(0.0, 0.0, 0.0))])


def test_a_system_of_specs_falls_freely_and_is_driven_as_specified():
    """Grains and domain reach the kernel: free fall is z0 - g t^2 / 2 (velocity Verlet is
    exact for a constant force); a driven floor follows A sin(2 pi f t) (eq. 1.2)."""
    dt, steps, g = 1e-6, 2000, 9.81
    amplitude, frequency = 1e-4, 50.0
    floor = _core.Wall.plane((0.0, 0.0, -0.015), (0.0, 0.0, 1.0), contact(), driven=True)
    s = _core.System(grains([[0.0, 0.0, 0.0]], velocity=[[0.1, 0.0, 0.0]]), table(), BOX, (0.0, 0.0, -g), dt,
                     walls=[floor], drive=_core.Drive.sine(amplitude, frequency, 0.0, (0.0, 0.0, 2.0)),
                     tracking=_core.Tracking(energy=True))
    s.run(steps)
    t = steps * dt
    assert s.position[0] == pytest.approx([0.1 * t, 0.0, -0.5 * g * t**2], rel=1e-9, abs=1e-15)
    u, v = s.drive_state()
    w = 2 * math.pi * frequency
    assert u == pytest.approx([0.0, 0.0, amplitude * math.sin(w * t)], rel=1e-9, abs=1e-18)
    assert v == pytest.approx([0.0, 0.0, amplitude * w * math.cos(w * t)], rel=1e-9, abs=1e-15)


def test_a_cylinder_spec_turns_a_grain_back():
    """A grain flying at the inner face of a Wall.cylinder comes back along the radius."""
    wall = _core.Wall.cylinder(3 * R, (0.0, 0.0), contact(gamma_n=0.0, gamma_t=0.0, mu=0.0))
    s = _core.System(grains([[0.0, 0.0, 0.0]], velocity=[[0.5, 0.0, 0.0]]), table(), BOX, (0.0, 0.0, 0.0), 1e-6,
                     walls=[wall])
    s.run(12_000)  # the wall reached after 8 ms, half-way back by 12 ms
    vx, vy, vz = s.velocity[0]
    assert vx == pytest.approx(-0.5, rel=1e-3) and abs(vy) < 1e-12 and vz == 0.0
    assert abs(s.position[0, 0]) < 2 * R


def test_contact_params_reach_the_spec_unchanged():
    from granrust.materials import ROW, STEEL_WALL

    c = STEEL_WALL.to_core(True)
    assert tuple(getattr(c, k) for k in ROW) == STEEL_WALL.row() and c.clip_attraction is True
    with pytest.raises(SceneError, match=r"contact\.gamma_t = -1"):
        STEEL_WALL.__class__(kn=1e8, gamma_t=-1.0)


def test_every_snapshot_attribute_is_the_run_file_field():
    s = System(np.array([[0.0, 0.0, R], [2.5 * R, 0.0, R]]), R,
               walls=[PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0))])
    s.run(50)
    snap = s.snapshot()
    arrays = snap.to_arrays()
    assert len(arrays) == 23
    for name, value in arrays.items():
        got = getattr(snap, name)
        if isinstance(value, list) and value and isinstance(value[0], np.ndarray):
            assert all(np.array_equal(a, b) for a, b in zip(got, value)), name
        else:
            assert np.array_equal(np.asarray(got, dtype=float) if got is not None else np.nan,
                                  np.asarray(value, dtype=float) if value is not None else np.nan,
                                  equal_nan=True), name

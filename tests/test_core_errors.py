"""Bad input raises SceneError with its message; faults while stepping raise
SimulationDiverged with .step and .particle and leave the last good state (issue 2)."""
from __future__ import annotations

import re

import numpy as np
import pytest

from granrust import ContactParams, PlaneWall, SceneError, SimulationDiverged, System
from helpers_core import R

NAN, INF = float("nan"), float("inf")


def two(**kw):
    """Two separated grains; keyword overrides."""
    args = dict(positions=np.array([[0.0, 0, 0], [3 * R, 0, 0]]), radii=R, gravity=(0.0, 0.0, 0.0))
    args.update(kw)
    return System(**args)


def test_valid_input_builds():
    assert two().n == 2


@pytest.mark.parametrize("kw, pattern", [
    (dict(radii=np.array([R, -R])), r"radius\[1\].*> 0"),
    (dict(radii=np.array([R, 0.0])), r"radius\[1\].*> 0"),
    (dict(masses=np.array([1e-4, 0.0]), densities=None), r"mass\[1\].*> 0"),
    (dict(masses=np.array([-1e-4, 1e-4]), densities=None), r"mass\[0\].*> 0"),
    (dict(radii=np.array([R, NAN])), r"radius\[1\]"),
    (dict(velocities=np.array([[0, 0, 0], [INF, 0, 0]])), r"velocit.*\[1\].*not finite"),
    (dict(omegas=np.array([[0, NAN, 0], [0, 0, 0]])), r"omega\[0\].*not finite"),
    (dict(positions=np.array([[0.0, 0, 0], [3 * R, NAN, 0]])), r"position\[1\].*not finite"),
    (dict(gravity=(0.0, 0.0, NAN)), r"gravity.*not finite"),
    (dict(dt=NAN), r"dt"),
    (dict(domain=((-0.01, -0.01, -0.01), (0.01, 0.01, INF))), r"domain"),
    (dict(domain=((-0.01, -0.01, -0.01), (0.005, 0.01, 0.01))), r"particle 1 is outside the domain along axis 0"),
])
def test_bad_input_raises_with_message(kw, pattern):
    with pytest.raises(SceneError, match=pattern) as info:
        two(**kw)
    print(f"\n{info.value}")
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("name, value", [
    ("kn", 0.0), ("kn", -1.0), ("kt", -1.0), ("gamma_n", -1.0), ("gamma_t", -1.0), ("mu", -0.1),
    ("kn", NAN), ("mu", INF),
])
def test_bad_contact_parameters(name, value):
    good = dict(kn=153e6, kt=190e6, gamma_n=3.1e4, gamma_t=9.3e3, mu=0.5)
    with pytest.raises(SceneError, match=rf"{name}"):
        ContactParams(**{**good, name: value})


@pytest.mark.parametrize("point, normal", [((0.0, 0.0, NAN), (0.0, 0.0, 1.0)),
                                           ((0.0, 0.0, -INF), (0.0, 0.0, 1.0)),
                                           ((0.0, 0.0, -R), (0.0, NAN, 1.0))])
def test_non_finite_wall_geometry(point, normal):
    """NaN/inf anywhere: also in a wall's geometry."""
    with pytest.raises(SceneError):
        two(walls=[PlaneWall(point=point, normal=normal)])


@pytest.mark.parametrize("fraction, limit, ok", [(0.01, None, True), (0.03, None, False),
                                                 (0.03, 0.05, True), (0.06, 0.05, False)])
def test_initial_overlap_limit(fraction, limit, ok):
    pos = np.array([[0.0, 0, 0], [2 * R - fraction * R, 0, 0]])
    kw = {} if limit is None else dict(max_initial_overlap=limit)
    if ok:
        two(positions=pos, **kw)
    else:
        with pytest.raises(SceneError, match=r"initial overlap too deep between particle [01] and particle [01]") as info:
            two(positions=pos, **kw)
        print(f"\n{info.value}")
        assert f"limit {limit or 0.02}" in str(info.value)


def test_initial_wall_overlap_limit():
    wall = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0))
    two(positions=np.array([[0.0, 0, 0.99 * R], [3 * R, 0, R]]), walls=[wall])
    with pytest.raises(SceneError, match=r"initial overlap too deep between particle 1 and wall 0"):
        two(positions=np.array([[0.0, 0, R], [3 * R, 0, 0.95 * R]]), walls=[wall])


def test_time_step_above_stability_bound_states_both_numbers():
    bound = two().stable_dt
    two(dt=0.99 * bound)
    dt = 1.5 * bound
    with pytest.raises(SceneError, match=r"time step dt = (\S+) s is above the stability bound (\S+) s") as info:
        two(dt=dt)
    print(f"\n{info.value}")
    got_dt, got_bound = map(float, re.search(r"dt = (\S+) s is above the stability bound (\S+) s", str(info.value)).groups())
    assert got_dt == pytest.approx(dt, rel=1e-6)
    assert got_bound == pytest.approx(bound, rel=1e-6)
    # The default step (0.2 t_ray) is accepted; the bound itself is checked against the
    # measured onset of instability, from both sides, in test_core_stability.py.
    assert two().resolved_dt < bound


def test_stiffer_wall_lowers_the_bound():
    stiff = PlaneWall(point=(0.0, 0.0, -0.01), normal=(0.0, 0.0, 1.0),
                      params=ContactParams(kn=153e8))
    s = two()
    with pytest.raises(SceneError, match=r"wall 0"):
        two(walls=[stiff], dt=s.resolved_dt)


def test_escaping_grain_stops_with_step_and_particle():
    """Grain 2 of 3 flies out of a small non-periodic box at 10 m/s."""
    pos = np.array([[-0.005, -0.005, 0.0], [-0.005, 0.005, 0.0], [0.0, 0.0, 0.0]])
    vel = np.array([[0.0, 0, 0], [0, 0, 0], [10.0, 0, 0]])
    s = System(pos, R, velocities=vel, gravity=(0.0, 0.0, 0.0), domain=((-0.01,) * 3, (0.01,) * 3))
    dt = s.resolved_dt
    expected_step = int(np.floor(0.01 / (10.0 * dt))) + 1   # first step with x > 0.01
    with pytest.raises(SimulationDiverged) as info:
        s.run(1000)
    e = info.value
    print(f"\n{e} (.step={e.step}, .particle={e.particle})")
    assert e.particle == 2
    assert e.step == expected_step
    assert s.step == e.step - 1
    x = s.position
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(s.velocity))
    assert np.all(np.abs(x) <= 0.01)
    assert x[2, 0] == pytest.approx(10.0 * dt * s.step, rel=1e-12)


@pytest.mark.parametrize("steps", [3, 10])
def test_nan_during_stepping_stops_with_step_and_particle(steps):
    """Two grains meet with coincident centres (a 'tunnelling' jump at 740 m/s): the normal
    is 0/0 and the force NaN at that step; the run stops there and keeps the previous state.
    Found by the step's own second half kick when it is the call's last (3 steps), and by
    the next step's sweep, which does that kick, when it is not (10 steps)."""
    s0 = two()
    dt = s0.resolved_dt
    step = 2.0**-7  # 7.8 mm per step (> 2R): a power of two, so that the sums below are exact
    v = step / dt
    for _ in range(100):  # nudge v until v * dt rounds to exactly `step`
        if v * dt == step:
            break
        v = np.nextafter(v, np.inf if v * dt < step else -np.inf)
    x0 = 3 * step
    # Check in Python that the same float operations reach exactly 0 at step 3.
    x = -x0
    for _ in range(3):
        x += v * dt
    assert x == 0.0
    pos = np.array([[-x0, 0, 0], [x0, 0, 0], [0, 0.02, 0]])
    vel = np.array([[v, 0, 0], [-v, 0, 0], [0, 0, 0]])
    s = System(pos, R, velocities=vel, gravity=(0.0, 0.0, 0.0), domain=((-0.1,) * 3, (0.1,) * 3))
    with pytest.raises(SimulationDiverged) as info:
        s.run(steps)
    e = info.value
    print(f"\n{e} (.step={e.step}, .particle={e.particle})")
    assert e.step == 3
    assert e.particle in (0, 1)
    assert s.step == 2
    assert np.all(np.isfinite(s.position)) and np.all(np.isfinite(s.velocity)) and np.all(np.isfinite(s.force))
    assert s.position[0, 0] == pytest.approx(-step, rel=1e-9)

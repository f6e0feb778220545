"""A running System changed between preparation stages (issue 11): the drive switched on, a
lid put on and taken off, trackers started, the clock restarted. The grains and their contact
histories carry over; what a change does is what a system built with it from the same state
does (kernel tests: crates/dem-core/tests/preparation_stages.rs)."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from granrust.errors import SceneError
from granrust.materials import STEEL_STEEL, STEEL_WALL, ContactParams
from granrust.system import Lid, PlaneWall, SineMotion, System

R = 0.002


def settled_column(contacts: ContactParams, wall: ContactParams = STEEL_WALL, steps: int = 6000) -> System:
    """Nine grains in a 3 x 3 periodic square on a still floor, settled."""
    xs = (np.arange(3) + 0.5) * 2.2 * R
    pos = np.array([(x, y, R * 1.01) for x in xs for y in xs])
    side = 3 * 2.2 * R
    s = System(pos, R, contacts=contacts, walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=wall)],
               domain=((0, 0, -0.002), (side, side, 0.02)), periodic=(True, True, False), threads=1,
               velocities=np.random.default_rng(1).normal(0, 0.05, pos.shape))
    s.run(steps)
    return s


def test_drive_on_and_clock_restart_equal_a_system_built_from_that_state():
    without_friction = {"kt": 0.0, "gamma_t": 0.0, "mu": 0.0}  # no shear history, which a build would lose
    s = settled_column(dataclasses.replace(STEEL_STEEL, **without_friction),
                       dataclasses.replace(STEEL_WALL, **without_friction))
    drive = SineMotion.from_gamma(3.0, 100.0)
    s.set_drive(drive, driven=[0])
    s.restart_clock(0.0)
    assert s.time == 0.0 and s.step == 0 and s.walls[0].driven and s.drive is drive
    twin = dataclasses.replace(s)  # built from the fields: the state at the restart, the drive on
    s.run(2000)
    twin.run(2000)
    assert np.array_equal(s.position, twin.position) and np.array_equal(s.velocity, twin.velocity)
    assert np.abs(s.velocity).max() > 0.01, "Gamma = 3 shakes the grains"


def test_shear_histories_carry_over_the_drive_switch():
    s = settled_column(STEEL_STEEL)
    before = floor_shear(s.snapshot())
    s.set_drive(SineMotion.from_gamma(3.0, 100.0), driven=[0])
    after = floor_shear(s.snapshot())
    sheared = np.abs(before).sum(axis=1) > 0
    assert sheared.sum() >= 5, "the settled grains hold shear on the floor"
    assert np.array_equal(after, before)


def floor_shear(state) -> np.ndarray:
    """The floor's shear history of each grain, in tag order (a snapshot is in the kernel's order)."""
    out = np.empty((len(state.tag), 3))
    out[state.tag] = state.wall_shear[0]
    return out


def test_lid_and_trackers_on_a_running_system():
    s = settled_column(STEEL_STEEL)
    top = float(np.max(s.position[:, 2])) + R
    s.add_lid(Lid(height=top, mass=0.01, params=STEEL_WALL))
    s.set_tracking(track_energy=True, track_walls=[0])
    s.run(8000)
    lid_z = s.observe("lid")["z"]
    weight = (s.mass.sum() + 0.01) * 9.81
    floor = -s.observe("wall_force", wall=0)["normal"][2]
    assert lid_z < top and abs(floor / weight - 1) < 0.05, (floor, weight)
    e = s.observe("energy_balance")
    assert abs(e["residual"]) < 1e-2 * max(e["dissipated"], 1e-12)
    with pytest.raises(SceneError, match="lid already"):
        s.add_lid(Lid(height=top, mass=0.01))
    s.remove_lid()
    assert s.lid is None
    with pytest.raises(SceneError, match="moves no wall"):
        s.set_drive(SineMotion.from_gamma(3.0, 100.0), driven=[])

"""The thesis observables recorded in run files when a scene asks for them (issue 17):
``moment_of_inertia`` (I = sum m r^2, eq. 3.4, fig. 3.7), ``vane_kinetic_energy`` (I omega^2/2,
K_v of fig. 6.1b) and ``bottom_layer`` (sum of v_x over the bottom grains and each grain's
compenetration with the plate, fig. 5.5). Each recorded value is checked against the analysis
helper of ``granrust.analysis`` applied to the same run's frames, or against an analytic value
on a constructed state; a scene that does not ask for them records nothing new and steps
bitwise the same trajectory."""
from __future__ import annotations

import math

import numpy as np
import pytest

import granrust
from granrust import scenefile
from granrust.analysis import (
    axial_moment_of_inertia,
    bottom_layer,
    bottom_velocity_sum,
    compenetration_profile,
    vane_kinetic_energy,
)
from granrust.errors import SceneError
from granrust.frames import open_frames
from granrust.observables import REGISTRY
from granrust.system import PlaneWall, System, Vane

NEW = ("moment_of_inertia", "vane_kinetic_energy", "bottom_layer")

#: The fig. 5.3 crystal (TR defects, N = 60) at Gamma = 0.7, f = 100 Hz: 0.1 s, 7407 steps.
LAYER = """
[simulation]
duration = 0.1
dt = 1.35e-5
seed = 6

[container]
kind = "quasi2d"

[drive]
kind = "sine"
frequency = 100.0
gamma = 0.7

[grains]
fill = "hex"
defects = "TR"
velocity_sigma = 0.01

[record]
center_of_mass = 1.35e-3
frames = { interval = 1.35e-3 }
"""

THESIS_RECORD = """
moment_of_inertia = 1.35e-3
bottom_layer = { interval = 1.35e-3, wall = "bottom" }
"""


@pytest.fixture(scope="module")
def layer_runs(tmp_path_factory):
    """The same layer run twice: with the new observables recorded, and without them."""
    d = tmp_path_factory.mktemp("layer")
    with_new = granrust.run(LAYER + THESIS_RECORD, d / "with.h5", quiet=True, threads=1)
    without = granrust.run(LAYER, d / "without.h5", quiet=True, threads=1)
    return with_new, without


def _plate_height(run) -> np.ndarray:
    """z_p(t) of the bottom plate from the run file: its rest plane (the geometry attribute)
    plus the drive's displacement of each frame."""
    frames = open_frames(run.path)
    plane = next(w for w in frames.geometry["walls"] if w["kind"] == "plane" and w["normal"] == [0.0, 0.0, 1.0])
    assert plane["driven"] and frames.geometry["direction"] == [0.0, 0.0, 1.0]
    return plane["point"][2] + run.frames["wall_displacement"]


def test_bottom_layer_equals_the_plate_helpers_on_the_frames(layer_runs):
    run, _ = layer_runs
    rec = run.observables["bottom_layer"]
    pos, vel, radius = run.frames["position"], run.frames["velocity"], run.frames["radius"]
    assert np.array_equal(rec["time"], run.frames["time"])
    plate_z = _plate_height(run)
    idx = bottom_layer(pos, radius, plate_z)
    assert len(idx) == 9  # the crystal's bottom row: sites 1-9 of fig. 5.5a
    # At Gamma = 0.7 the plate never accelerates downwards faster than g: the bottom row stays
    # on it, so the instantaneous criterion of the record and the time-averaged one agree.
    assert np.all(rec["count"] == len(idx))
    assert np.allclose(rec["vx_sum"], bottom_velocity_sum(vel, idx), rtol=0, atol=1e-15)
    assert np.ptp(rec["vx_sum"]) > 1e-4  # the layer moves: not a check of zeros
    profile = compenetration_profile(pos, radius, plate_z, indices=idx)
    assert np.allclose(rec["compenetration"][:, idx].mean(axis=0), profile.overlap, rtol=1e-9, atol=1e-16)
    assert np.all(profile.overlap > 0)  # in contact with the plate (Hertz overlap under weight)
    others = np.setdiff1d(np.arange(pos.shape[1]), idx)
    assert np.all(rec["compenetration"][:, others] == 0)


def test_moment_of_inertia_equals_the_helper_on_the_frames(layer_runs):
    run, _ = layer_runs
    rec = run.observables["moment_of_inertia"]
    density = run.resolved["species"][0]["density"]
    masses = 4.0 / 3.0 * math.pi * run.frames["radius"] ** 3 * density
    # Frames hold unwrapped positions; r_i is measured, as Omega_c's, from the grains' positions
    # in the domain (in a periodic layer the two differ once a grain has crossed the boundary).
    lo, hi, periodic = open_frames(run.path).box
    pos = run.frames["position"].copy()
    pos[..., periodic] = lo[periodic] + np.mod(pos[..., periodic] - lo[periodic], (hi - lo)[periodic])
    expected = axial_moment_of_inertia(pos, masses, run.axis_origin)
    assert np.allclose(rec["axial"], expected, rtol=1e-12)
    assert np.ptp(rec["axial"]) > 0


def test_a_scene_that_does_not_ask_records_nothing_new_and_the_same_trajectory(layer_runs):
    with_new, without = layer_runs
    assert set(without.observables) == {"center_of_mass"}
    assert set(with_new.observables) == {"center_of_mass", "moment_of_inertia", "bottom_layer"}
    for name in NEW:  # computed from the state at record time: nothing accumulates per step
        assert REGISTRY[name].tracker is None
    for field in ("position", "velocity", "omega"):
        assert np.array_equal(with_new.frames[field], without.frames[field])


def _vane_system(omega: float) -> tuple[System, Vane]:
    vane = Vane(centre=(0.0, 0.0, 0.02), omega=omega)
    # Three grains thrown at the blade (it lies along x): collisions change omega.
    pos = np.array([[0.010, 0.008, 0.02], [-0.012, -0.008, 0.021], [0.005, 0.009, 0.019]])
    velocities = np.array([[0.0, -0.3, 0.0], [0.0, 0.4, 0.0], [0.1, -0.2, 0.0]])
    system = System(pos, 0.002, velocities=velocities, walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1))],
                    bodies=[vane], domain=((-0.1, -0.1, -0.01), (0.1, 0.1, 0.2)), gravity=(0.0, 0.0, 0.0))
    return system, vane


def test_vane_kinetic_energy_is_half_i_omega_squared():
    system, vane = _vane_system(omega=2.0)
    rho = np.hypot(*(vane.sphere_positions()[:, :2] - np.array(vane.centre[:2])).T)
    inertia = np.sum(vane.sphere_mass * (rho**2 + 0.4 * vane.sphere_radius**2))  # Vane's docstring
    assert inertia == pytest.approx(3.519e-7, rel=1e-3)
    values = system.observe("vane_kinetic_energy")
    assert values["inertia"] == pytest.approx(inertia, rel=1e-12)
    assert values["kinetic"] == pytest.approx(0.5 * inertia * 2.0**2, rel=1e-12)


def test_vane_kinetic_energy_series_gives_the_helpers_k_v():
    """The time average of the recorded I omega^2/2 minus I <omega>^2/2 is the helper's
    K_v = I Var(omega)/2 of the vane's omega series (sec. 6.2)."""
    system, _ = _vane_system(omega=2.0)
    kinetic, omega = [], []
    for _ in range(400):
        system.run(5)
        kinetic.append(system.observe("vane_kinetic_energy")["kinetic"])
        omega.append(system.observe("vane")["omega"])
    kinetic, omega = np.array(kinetic), np.array(omega)
    inertia = system.observe("vane_kinetic_energy")["inertia"]
    assert np.allclose(kinetic, 0.5 * inertia * omega**2, rtol=1e-13)
    assert np.ptp(omega) > 0.05  # the grains hit the blade
    k_v = vane_kinetic_energy(omega, inertia)
    assert kinetic.mean() - 0.5 * inertia * omega.mean() ** 2 == pytest.approx(k_v, rel=1e-9)


def test_scene_options_and_errors():
    resolved = scenefile.load(LAYER + 'bottom_layer = { interval = 1.35e-3, tolerance = 0.2 }\n').resolved
    assert resolved["record"]["bottom_layer"]["tolerance"] == 0.2
    assert resolved["record"]["bottom_layer"]["wall"] == "bottom"
    assert scenefile.load(LAYER + "bottom_layer = 1.35e-3\n").resolved["record"]["bottom_layer"]["tolerance"] == 0.5
    with pytest.raises(SceneError, match=r"\[record\]\.vane_kinetic_energy needs a \[vane\] section"):
        scenefile.load(LAYER + "vane_kinetic_energy = 1.35e-3\n")
    with pytest.raises(SceneError, match=r"\[record\]\.bottom_layer\.tolerance = -1"):
        scenefile.load(LAYER + "bottom_layer = { interval = 1.35e-3, tolerance = -1.0 }\n")
    built = scenefile.build(scenefile.load(LAYER))
    with pytest.raises(SceneError, match=r"\[record\]\.bottom_layer\.wall = 'floor'"):
        built.wall_index("floor", key="[record].bottom_layer.wall")
    with pytest.raises(SceneError, match="bottom_layer.wall.*wall 99 does not exist"):
        built.system.observe("bottom_layer", wall=99)

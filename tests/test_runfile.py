"""Run files: the checkpoint round trip and its atomicity, the reader, and the recorded
observables against the same quantities computed here from the recorded frames."""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")

from granrust import driver, runfile, scenefile  # noqa: E402

R, RHO = 0.002, 8000.0
MASS = RHO * 4.0 / 3.0 * math.pi * R**3
TOL = 0.05

SCENE = f"""
[simulation]
duration = 0.01
dt = 1e-5
seed = 11

[container]
kind = "box"
size = [0.025, 0.025, 0.04]

[drive]
kind = "sine"
frequency = 200.0
gamma = 20.0

[grains]
count = 60
fill = "lattice"
velocity_sigma = 0.3

[record]
collective_rotation = 1e-5
angular_momentum = 1e-5
center_of_mass = 1e-5
kinetic_energy = 1e-5
coordination = {{ interval = 1e-5, tolerance = {TOL} }}
frames = {{ interval = 1e-5 }}
"""


def full_snapshot():
    """A kernel snapshot with every field filled: pairs in contact, wall histories, a noise
    drive's phasors, a lid and both trackers."""
    from granrust import Lid, NoiseMotion, PlaneWall, System

    rng = np.random.default_rng(3)
    grid = np.array([[x, y, R] for x in range(4) for y in range(4)], dtype=float) * [2.05 * R, 2.05 * R, 1.0]
    floor = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), driven=True)
    s = System(grid + rng.normal(scale=1e-5, size=grid.shape), R, walls=[floor],
               drive=NoiseMotion(gamma=1.0, components=8), lid=Lid(height=3 * R, mass=0.01),
               track_collective=True, track_energy=True, domain=((-0.01, -0.01, -0.01), (0.03, 0.03, 0.03)))
    s.run(300)
    return s.snapshot()


def test_checkpoint_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(0)
    state = full_snapshot()
    arrays = {"position": rng.normal(size=(5, 3)), "tag": np.arange(5, dtype=np.uint32), "step": 12345,
              "big": 2**63 + 5, "wall_shear": [rng.normal(size=(5, 3)), np.zeros((0, 3))], "none": None,
              "flag": True, "name": "steel", "nested": {"a": 1.5, "b": (1, 2)}}
    ck = runfile.Checkpoint(state=state, driver={"step": 12345, "next": {"vane": 12350}, "counts": {"vane": 7},
                                                 "arrays": arrays},
                            scene="[simulation]\n", resolved="{}", status="running")
    path = tmp_path / "run.h5.ckpt"
    runfile.write_checkpoint(path, ck)
    back = runfile.read_checkpoint(path)
    assert back.step == 12345 and back.status == "running" and back.driver["next"] == {"vane": 12350}
    # the kernel state: every field, with its type
    got, want = back.state.to_arrays(), state.to_arrays()
    assert list(got) == list(want)
    assert len(want["pairs"]) > 0 and len(want["drive_phasor"]) == 8 and want["lid"] is not None
    assert want["collective"] is not None and want["energy"] is not None and len(want["wall_shear"]) == 2
    for key, value in want.items():
        if isinstance(value, list) and value and isinstance(value[0], np.ndarray):
            assert len(got[key]) == len(value) and all(np.array_equal(a, b) and a.dtype == b.dtype
                                                       for a, b in zip(got[key], value)), key
        elif isinstance(value, np.ndarray):
            assert got[key].dtype == value.dtype and np.array_equal(got[key], value), key
        else:
            assert got[key] == value and type(got[key]) is type(value), key
    # the nested values of the driver's arrays, stored exactly
    s = back.driver["arrays"]
    assert np.array_equal(s["position"], arrays["position"]) and s["tag"].dtype == np.uint32
    assert s["step"] == 12345 and isinstance(s["step"], int) and s["big"] == 2**63 + 5
    assert len(s["wall_shear"]) == 2 and np.array_equal(s["wall_shear"][0], arrays["wall_shear"][0])
    assert s["wall_shear"][1].shape == (0, 3)
    assert s["none"] is None and s["flag"] is True and s["name"] == "steel"
    assert s["nested"] == {"a": 1.5, "b": (1, 2)}


def test_a_damaged_checkpoint_state_names_the_file_and_the_field(tmp_path):
    import h5py

    path = tmp_path / "run.h5.ckpt"
    runfile.write_checkpoint(path, runfile.Checkpoint(state=full_snapshot(), driver={"step": 1}, scene="",
                                                      resolved="{}"))
    with h5py.File(path, "a") as h5:
        del h5["checkpoint/state/position"]
        h5["checkpoint/state/position"] = np.zeros((16, 2))
    with pytest.raises(runfile.RunFileError, match=r"run.h5.ckpt: position must have shape \(N, 3\), got \[16, 2\]"):
        runfile.read_checkpoint(path)


def test_a_failed_checkpoint_write_leaves_the_previous_one(tmp_path, monkeypatch):
    path = tmp_path / "run.h5.ckpt"
    state = full_snapshot()
    good = runfile.Checkpoint(state=state, driver={"step": 1, "arrays": {"x": np.ones(3)}}, scene="", resolved="{}")
    runfile.write_checkpoint(path, good)

    def boom(*a, **k):
        raise RuntimeError("killed mid-write")

    bad = runfile.Checkpoint(state=state, driver={"step": 2, "arrays": {"x": np.full(3, 2.0), "y": object()}},
                             scene="", resolved="{}")
    with pytest.raises(TypeError):
        runfile.write_checkpoint(path, bad)
    monkeypatch.setattr(runfile.os, "replace", boom)
    with pytest.raises(RuntimeError):
        runfile.write_checkpoint(path, runfile.Checkpoint(state=state, driver={"step": 3, "arrays": {"x": np.zeros(3)}},
                                                          scene="", resolved="{}"))
    back = runfile.read_checkpoint(path)
    assert back.step == 1 and np.array_equal(back.driver["arrays"]["x"], np.ones(3))


def test_reader_truncates_to_the_samples_present_in_every_field(tmp_path):
    path = str(tmp_path / "run.h5")
    w = runfile.RunWriter.create(path, attrs={"scene": "", "resolved": "{}", "version": "x", "seed": 0},
                                 shapes={"kinetic_energy": runfile.field_shapes("kinetic_energy", 4)})
    w.publish()
    for i in range(10):
        w.append("kinetic_energy", 0.1 * i, {"translational": i, "rotational": -i})
    w.flush()
    # a reader sees the flushed samples while the writer is open (SWMR)
    assert len(runfile.open_run(path)["kinetic_energy"]["time"]) == 10
    w._h5["observables/kinetic_energy/time"].resize((12,))  # as if killed between two fields' resizes
    w._h5.flush()
    run = runfile.open_run(path)
    ke = run["kinetic_energy"]
    assert {k: len(v) for k, v in ke.items()} == {"time": 10, "translational": 10, "rotational": 10}
    assert np.array_equal(ke["rotational"], -np.arange(10.0))
    w.close()


def _z_bruteforce(pos: np.ndarray, delta: float) -> float:
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    np.fill_diagonal(d, np.inf)
    return float(np.count_nonzero(d < 2 * R + delta)) / len(pos)


def test_observables_agree_with_the_frames(tmp_path):
    run = driver.run(SCENE, tmp_path / "run.h5", quiet=True)
    f = run.frames
    t = f["time"]
    assert len(t) == 1001 and np.array_equal(f["tags"], np.arange(60))
    assert np.allclose(t, np.arange(1001) * 1e-5, rtol=0, atol=1e-15)
    pos, vel, om = f["position"], f["velocity"], f["omega"]
    x0, y0 = run.axis_origin
    x, y = pos[..., 0] - x0, pos[..., 1] - y0
    vx, vy = vel[..., 0], vel[..., 1]
    ang = x * vy - y * vx
    for name in ("collective_rotation", "angular_momentum", "center_of_mass", "kinetic_energy", "coordination"):
        assert np.array_equal(run[name]["time"], t), name
    # Omega_c (eq. 3.1) and Theta_c (eq. 3.2)
    cr = run["collective_rotation"]
    omega_c = np.mean(ang / (x * x + y * y), axis=1)
    assert np.allclose(cr["omega_c"], omega_c, rtol=1e-12, atol=1e-12 * np.abs(omega_c).max())
    theta = np.unwrap(np.arctan2(y, x), axis=0)
    refs = {"mean unwrapped angle": np.mean(theta - theta[0], axis=1),
            "trapezoid": np.concatenate([[0.0], np.cumsum(0.5 * (omega_c[1:] + omega_c[:-1]) * 1e-5)]),
            "left sum": np.concatenate([[0.0], np.cumsum(omega_c[:-1] * 1e-5)])}
    scale = max(np.abs(v).max() for v in refs.values())
    errors = {k: np.abs(cr["theta_c"] - v).max() / scale for k, v in refs.items()}
    assert min(errors.values()) < 1e-10, errors
    assert np.abs(cr["theta_c"]).max() > 1e-4  # the grains did turn
    # M_ax, M_rot (sec. 3.1.4)
    am = run["angular_momentum"]
    m_ax = MASS * ang.sum(axis=1)
    m_rot = (0.4 * MASS * R * R * om[..., 2]).sum(axis=1)
    assert np.allclose(am["m_ax"], m_ax, rtol=1e-12, atol=1e-12 * np.abs(m_ax).max())
    assert np.allclose(am["m_rot"], m_rot, rtol=1e-12, atol=1e-12 * np.abs(m_rot).max())
    # X_CM, V_CM (equal masses)
    com = run["center_of_mass"]
    assert np.allclose(com["position"], pos.mean(axis=1), rtol=1e-13, atol=1e-16)
    assert np.allclose(com["velocity"], vel.mean(axis=1), rtol=1e-12, atol=1e-12 * np.abs(vel).max())
    # K, translational and rotational
    ke = run["kinetic_energy"]
    assert np.allclose(ke["translational"], 0.5 * MASS * (vel**2).sum(axis=(1, 2)), rtol=1e-12)
    assert np.allclose(ke["rotational"], 0.5 * 0.4 * MASS * R * R * (om**2).sum(axis=(1, 2)), rtol=1e-12)
    # Z(t) with tolerance delta = TOL R_min (sec. 5.2.1)
    z = np.array([_z_bruteforce(p, TOL * R) for p in pos])
    assert np.array_equal(run["coordination"]["z"], z)
    assert z.max() > 0 and z.min() < z.max()  # contacts open and close during the run


def test_unrecorded_observables_are_absent(tmp_path):
    text = SCENE.split("[record]")[0] + "[record]\nkinetic_energy = 1e-4\n"
    run = driver.run(text, tmp_path / "run.h5", quiet=True)
    assert list(run.observables) == ["kinetic_energy"] and run.frames is None
    with pytest.raises(KeyError, match="'vane' was not recorded"):
        run["vane"]
    resolved = run.resolved
    assert resolved["dt"] == 1e-5 and resolved["seed"] == 11 and resolved["build"]["n_grains"] == 60
    assert resolved["simulation"]["rayleigh_time"] == pytest.approx(6.7467e-5, rel=1e-4)
    assert scenefile.load(run.scene).resolved == {k: v for k, v in resolved.items() if k not in ("build", "version")}


def _kernel_has(*names: str) -> bool:
    from granrust.system import System

    return all(hasattr(System, n) for n in names)


@pytest.mark.skipif(not _kernel_has("observe"), reason="energy_balance needs System.observe (kernel)")
def test_energy_balance_residual_is_small_and_second_order(tmp_path):
    """The energy balance recorded in a run file (drive work - dissipated - change of
    kinetic + potential + elastic energy): its residual, relative to the energy that went
    through the system, falls at second order from dt = 0.2 t_ray to 0.05 t_ray (16x less;
    a first-order tally gives 4x). The scenes of tests/test_accuracy_energy.py check the
    order on a dense vibrated bed, a frictional gas and an oblique wall impact."""
    def relative_residual(fraction: float) -> float:
        text = SCENE.replace("dt = 1e-5", f'dt = "{fraction} t_ray"').replace("velocity_sigma = 0.3", "velocity_sigma = 0.01")
        text = text.split("[record]")[0] + "[record]\nenergy_balance = 1e-3\n"
        run = driver.run(text, tmp_path / f"eb{fraction}.h5", quiet=True, overrides={"simulation.duration": 0.05})
        eb = run["energy_balance"]
        through = np.abs(eb["drive_work"]).max() + np.abs(eb["dissipated"]).max()
        assert through > 0
        return float(np.abs(eb["residual"]).max() / through)

    small, large = relative_residual(0.05), relative_residual(0.2)
    print(f"\nresidual / throughput: {large:.2e} at 0.2 t_ray, {small:.2e} at 0.05 t_ray")
    assert small < 1e-4
    assert large / small > 10.0


def test_angular_momentum_is_conserved_without_tangential_walls(tmp_path):
    """Sec. 3.1.4: with the walls' tangential interaction off, the total angular momentum
    about the axis, M_ax + M_rot, keeps its initial value (zero) while both parts fluctuate."""
    import granrust.scenes as scenes

    if not hasattr(scenes, "vibrated_cylinder"):
        pytest.skip("needs granrust.scenes.vibrated_cylinder")
    path = Path(__file__).resolve().parents[1] / "examples" / "cylinder_conserving.toml"
    run = driver.run(path, tmp_path / "run.h5", quiet=True,
                     overrides={"grains.count": 300, "simulation.duration": 3000 * 1.35e-5})
    am = run["angular_momentum"]
    scale = np.abs(am["m_ax"]).max()
    assert scale > 1e-9
    assert np.abs(am["m_ax"] + am["m_rot"]).max() < 1e-9 * scale


def _dataset_bytes(path) -> int:
    """Bytes of data in a run file: every sample of every dataset, as float64/int64."""
    total = 0

    def add(name, obj):
        nonlocal total
        if isinstance(obj, h5py.Dataset):
            total += obj.size * obj.dtype.itemsize

    with h5py.File(path, "r") as h5:
        h5.visititems(add)
    return total


def test_file_size_stays_near_its_data_for_any_number_of_flushes(tmp_path):
    """500 samples of a scalar series and of 30-grain frames, flushed once or after every
    sample: the same file size (SWMR mode never reuses the old place of a rewritten chunk
    whose size changed, as a compressed chunk's does at every flush), within twice the data."""
    shapes = {"kinetic_energy": runfile.field_shapes("kinetic_energy", 30),
              "frames": {f: (30, 3) for f in runfile.FRAME_FIELDS}}
    rng = np.random.default_rng(1)
    samples = [(0.1 * i, rng.normal(size=(3, 30, 3)), rng.normal(size=2)) for i in range(500)]

    def write(path, flush_every: int) -> int:
        w = runfile.RunWriter.create(path, attrs={"scene": "", "resolved": "{}", "version": "x", "seed": 0},
                                     shapes=shapes, frame_tags=np.arange(30),
                                     expected={"kinetic_energy": 500, "frames": 500})
        w.publish()
        for i, (t, frame, ke) in enumerate(samples):
            w.append("kinetic_energy", t, {"translational": ke[0], "rotational": ke[1]})
            w.append("frames", t, dict(zip(runfile.FRAME_FIELDS, frame)), step=i)
            if (i + 1) % flush_every == 0:
                w.flush()
        w.close()
        return os.path.getsize(path)

    once, every_sample = write(tmp_path / "once.h5", 500), write(tmp_path / "every.h5", 1)
    data = _dataset_bytes(tmp_path / "every.h5")
    assert data > 1_000_000  # several chunks per dataset
    assert every_sample <= 1.05 * once
    assert every_sample <= 2 * data
    ke = runfile.open_run(tmp_path / "every.h5")["kinetic_energy"]
    assert np.array_equal(ke["translational"], [s[2][0] for s in samples])


def test_a_run_with_100_checkpoints_is_no_larger_than_without(tmp_path):
    """The scene above for 500 steps, checkpointed every 5 (100 checkpoints, each flushing
    the file), gives the same samples in a file as small as the run's without checkpoints."""
    short = {"simulation.duration": 0.005}
    plain = driver.run(SCENE, tmp_path / "plain.h5", quiet=True, overrides=short)
    checkpointed = driver.run(SCENE, tmp_path / "ckpt.h5", quiet=True, overrides=short, checkpoint_every="5steps")
    for name in plain.observables:
        for f, v in plain[name].items():
            assert np.array_equal(checkpointed[name][f], v), (name, f)
    size, data = os.path.getsize(tmp_path / "ckpt.h5"), _dataset_bytes(tmp_path / "ckpt.h5")
    assert size <= 1.05 * os.path.getsize(tmp_path / "plain.h5")
    assert size <= 2 * data

"""Checkpoints and exact resume: runs killed (SIGKILL) at random points while writing, runs
stopped and resumed in many pieces with other thread counts, and a diverging run, each
against an uninterrupted run of the same scene, bitwise."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")

from granrust import driver, runfile  # noqa: E402
from granrust.errors import SimulationDiverged  # noqa: E402

SCENE = """
[simulation]
duration = 0.1
dt = 1e-5
seed = 5

[container]
kind = "box"
size = [0.03, 0.03, 0.05]

[drive]
kind = "sine"
frequency = 200.0
gamma = 15.0

[grains]
count = 120
fill = "pour"

[record]
collective_rotation = 5e-5
angular_momentum = 1e-4
center_of_mass = 1e-4
kinetic_energy = 5e-5
coordination = { interval = 5e-4, tolerance = 0.05 }
frames = { interval = 5e-4, subset = 30 }
"""

STATE_KEYS = ("position", "velocity", "omega", "shear", "pairs", "tag")


def _channels(run: runfile.RunFile) -> dict[str, dict[str, np.ndarray]]:
    out = {name: run[name] for name in run.observables}
    if run.frames is not None:
        out["frames"] = run.frames
    return out


def _assert_prefix(run: runfile.RunFile, ref: dict) -> None:
    """Every sample in ``run`` equals the uninterrupted run's sample, bitwise."""
    got = _channels(run)
    assert set(got) == set(ref)
    for name, fields in got.items():
        for f, a in fields.items():
            b = ref[name][f]
            if f == "tags":
                assert np.array_equal(a, b)
                continue
            assert len(a) <= len(b), (name, f)
            assert np.array_equal(a, b[: len(a)]), (name, f)


def _assert_same(path: str, ref_path: str) -> None:
    a, b = _channels(runfile.open_run(path)), _channels(runfile.open_run(ref_path))
    for name in b:
        for f in b[name]:
            assert a[name][f].shape == b[name][f].shape, (name, f)
            assert np.array_equal(a[name][f], b[name][f]), (name, f)
    ca, cb = (runfile.read_checkpoint(runfile.checkpoint_path(p)) for p in (path, ref_path))
    assert ca.status == cb.status == "complete" and ca.step == cb.step
    for k in STATE_KEYS:
        assert np.array_equal(getattr(ca.state, k), getattr(cb.state, k)), k
    for wa, wb in zip(ca.state.wall_shear, cb.state.wall_shear):
        assert np.array_equal(wa, wb)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("ref") / "ref.h5")
    result = driver.execute(SCENE, path, quiet=True, checkpoint_every="1000steps")
    assert result.status == "complete" and result.step == 10000
    return path


def _ckpt_step(path: str) -> int:
    try:
        ck = runfile.read_checkpoint(runfile.checkpoint_path(path))
    except OSError:  # caught between os.replace and the reader's open: try again
        return -1
    return -1 if ck is None else ck.step


def test_sigkill_at_random_points_then_resume_is_bitwise(tmp_path, reference):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    out = str(tmp_path / "run.h5")
    ref = _channels(runfile.open_run(reference))
    rng = random.Random(20240607)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "granrust.cli", "run", str(scene), "--out", out, "--quiet",
           "--checkpoint-every", "300steps"]
    kills = 0
    last = -1
    for _ in range(4):
        proc = subprocess.Popen(cmd, env=env, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 30
        # let this process get a random number of checkpoints further, then kill it at a random
        # moment (while it steps, samples, flushes or writes the next checkpoint)
        target = last + 300 * rng.randint(1, 5)
        while _ckpt_step(out) < target and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.002)
        time.sleep(rng.uniform(0.0, 0.03))
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
        if kills == 1 and proc.returncode == -signal.SIGKILL:
            from granrust import cli

            assert cli.main(["info", out]) == 0  # `granrust info` reads a killed writer's file
        run = runfile.open_run(out)  # the file always opens ...
        _assert_prefix(run, ref)  # ... and holds exactly the uninterrupted run's samples so far
        ck = runfile.read_checkpoint(runfile.checkpoint_path(out))
        assert ck is not None and all(run.lengths[c] >= n for c, n in ck.driver["counts"].items())
        last = ck.step
        if ck.status == "complete":
            break
        cmd = [sys.executable, "-m", "granrust.cli", "resume", out, "--quiet", "--checkpoint-every", "300steps"]
    assert kills >= 2
    result = driver.execute_resume(out, quiet=True)
    assert result.status == "complete"
    _assert_same(out, reference)


def test_stop_and_resume_in_many_pieces_with_other_threads(tmp_path, reference):
    out = str(tmp_path / "run.h5")
    stops = [1, 1234, 1235, 2900, 6001, 9999]  # anywhere, sample steps or not
    result = driver.execute(SCENE, out, quiet=True, stop_step=stops[0], threads=1, checkpoint_every="700steps")
    for i, stop in enumerate(stops[1:] + [None]):
        assert result.status == "interrupted" and result.step == stops[i]
        ck = runfile.read_checkpoint(runfile.checkpoint_path(out))
        assert ck.status == "interrupted" and ck.step == result.step
        result = driver.execute_resume(out, quiet=True, stop_step=stop, threads=1 + i % 2,
                                       checkpoint_every=f"{130 + 37 * i}steps")
    assert result.status == "complete"
    _assert_same(out, reference)
    # resuming a complete run does nothing
    assert driver.execute_resume(out, quiet=True).status == "complete"


DIVERGING = """
[simulation]
duration = 0.01
dt = 1e-5

[container]
kind = "box"
size = [0.03, 0.03, 0.03]
top = false

[grains]
count = 50
fill = "lattice"
velocity_sigma = 30.0

[record]
kinetic_energy = 1e-4
"""


def test_a_diverging_run_stops_with_step_and_grain_and_its_checkpoint_is_usable(tmp_path):
    out = str(tmp_path / "run.h5")
    with pytest.raises(SimulationDiverged) as err:
        driver.run(DIVERGING, out, quiet=True, checkpoint_every="50steps")
    step, grain = err.value.step, err.value.particle
    assert 0 < step < 1000 and 0 <= grain < 50
    first = runfile.open_run(out)
    ke = first["kinetic_energy"]
    assert len(ke["time"]) == (step - 1) // 10 + 1  # samples up to the last good step
    assert all(np.all(np.isfinite(values)) for values in ke.values())  # and none from the fault
    ck = runfile.read_checkpoint(runfile.checkpoint_path(out))
    assert ck.status == "running" and ck.step == (step - 1) // 50 * 50
    # The checkpoint before the fault continues the same trajectory: the same fault, same grain.
    with pytest.raises(SimulationDiverged) as again:
        driver.resume(out, quiet=True)
    assert (again.value.step, again.value.particle) == (step, grain)
    second = runfile.open_run(out)["kinetic_energy"]
    assert all(np.array_equal(second[k], ke[k]) for k in ke)


def test_mesh_container_run_resumes_bitwise(tmp_path, monkeypatch):
    """A run in an STL container (examples/mesh_cup.toml, 60 grains), stopped and resumed from
    another working directory (the resolved scene holds the mesh's absolute path and digest),
    equals the uninterrupted run."""
    example = Path(__file__).resolve().parents[1] / "examples" / "mesh_cup.toml"
    short = {"grains.count": 60, "simulation.duration": 0.02}
    ref, out = str(tmp_path / "ref.h5"), str(tmp_path / "run.h5")
    assert driver.execute(str(example), ref, quiet=True, overrides=short).status == "complete"
    assert driver.execute(str(example), out, quiet=True, overrides=short, stop_step=777).status == "interrupted"
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    assert driver.execute_resume(out, quiet=True, threads=1).status == "complete"
    _assert_same(out, ref)

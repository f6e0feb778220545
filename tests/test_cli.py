"""The `granrust` command line: run / resume / info / analyze / demo, exit codes, Ctrl-C."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")

from granrust import cli, runfile  # noqa: E402

SCENE = """
[simulation]
duration = 0.02
dt = 1e-5
seed = 2

[container]
kind = "box"
size = [0.03, 0.03, 0.05]

[drive]
kind = "sine"
frequency = 200.0
gamma = 10.0

[grains]
count = 80

[record]
kinetic_energy = 1e-4
center_of_mass = 1e-4
collective_rotation = 1e-4
frames = { interval = 1e-3, subset = 10 }
"""


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return path


def test_run_then_info(tmp_path, scene, capsys):
    out = tmp_path / "run.h5"
    assert cli.main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    assert "complete, 2000 steps" in capsys.readouterr().err
    assert cli.main(["info", str(out)]) == 0
    info = capsys.readouterr().out
    assert "kinetic_energy" in info and "201 samples" in info and "frames" in info and "21 samples" in info
    assert "status complete" in info and "step 2000 of 2000" in info
    # a cleanly finished file opens with plain h5py, with the documented attributes
    with h5py.File(out, "r") as h5:
        assert {"scene", "resolved", "version", "seed", "axis_origin"} <= set(h5.attrs)
        ds = h5["observables/kinetic_energy/translational"]
        # chunked, not compressed (runfile.py, "File size"), no longer a chunk than the series
        assert ds.maxshape == (None,) and ds.compression is None and ds.chunks == (201,)
        assert h5["frames/position"].shape == (21, 10, 3)
    # refusing to overwrite
    assert cli.main(["run", str(scene), "--out", str(out), "--quiet"]) == 1
    assert "exists" in capsys.readouterr().err


def test_bad_scene_exits_2_naming_the_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENE.replace("count = 80", "count = -5"))
    assert cli.main(["run", str(bad), "--out", str(tmp_path / "x.h5")]) == 2
    assert "[grains].count = -5: must be a positive integer" in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()  # nothing ran
    bad.write_text(SCENE.replace("[container]\n", "").replace('kind = "box"\nsize = [0.03, 0.03, 0.05]\n', ""))
    assert cli.main(["run", str(bad), "--out", str(tmp_path / "x.h5")]) == 2
    assert "missing required section [container]" in capsys.readouterr().err
    assert cli.main(["run", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "x.h5"),
                     "--checkpoint-every", "often"]) == 2


def test_ctrl_c_writes_a_checkpoint_exits_130_and_resume_matches(tmp_path, scene):
    """`granrust run` stopped by Ctrl-C, then `granrust resume` stopped by Ctrl-C again
    further on: every sample and the final state equal those of an uninterrupted run of
    the same scene to the same step, bitwise."""
    from granrust import driver

    long_scene = tmp_path / "long.toml"
    long_scene.write_text(SCENE.replace("duration = 0.02", "duration = 10.0"))
    out = str(tmp_path / "run.h5")

    def ctrl_c(verb: list[str], past_step: int) -> runfile.Checkpoint:
        """Run `granrust <verb>` with a checkpoint every 500 steps, press Ctrl-C once a
        checkpoint past ``past_step`` is on disk; the checkpoint it leaves."""
        proc = subprocess.Popen([sys.executable, "-m", "granrust.cli", *verb, "--quiet", "--checkpoint-every", "500steps"],
                                stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            ck = runfile.read_checkpoint(runfile.checkpoint_path(out)) if os.path.exists(out) else None
            if ck is not None and ck.step > past_step:
                break
            time.sleep(0.01)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 130, err
        assert "checkpoint written" in err
        ck = runfile.read_checkpoint(runfile.checkpoint_path(out))
        assert ck.status == "interrupted" and past_step < ck.step < 1_000_000
        return ck

    first = ctrl_c(["run", str(long_scene), "--out", out], 0)
    run = runfile.open_run(out)
    assert run.lengths["kinetic_energy"] == first.step // 10 + 1  # every sample up to the stop is in the file
    second = ctrl_c(["resume", out], first.step)
    # the uninterrupted run of the same scene to the same step
    ref = str(tmp_path / "ref.h5")
    assert driver.execute(str(long_scene), ref, quiet=True, stop_step=second.step).status == "interrupted"
    a, b = runfile.open_run(out), runfile.open_run(ref)
    assert a.lengths == b.lengths and a.lengths["kinetic_energy"] == second.step // 10 + 1
    for name in b.observables:
        for field, values in b[name].items():
            assert np.array_equal(a[name][field], values), (name, field)
    for field, values in b.frames.items():
        assert np.array_equal(a.frames[field], values), ("frames", field)
    reference = runfile.read_checkpoint(runfile.checkpoint_path(ref))
    assert reference.step == second.step
    second_state, reference_state = second.state.to_arrays(), reference.state.to_arrays()
    assert second_state.keys() == reference_state.keys()
    for key, values in reference_state.items():
        assert np.array_equal(np.asarray(second_state[key]), np.asarray(values)), key


def test_analyze_and_demo(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    # no frames: granrust.plots.plot_msd fails on a series whose first grain has no positive MSD
    scene.write_text(SCENE.replace("frames = { interval = 1e-3, subset = 10 }", ""))
    out = tmp_path / "run.h5"
    assert cli.main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    plots = tmp_path / "plots"
    assert cli.main(["analyze", str(out), "--plots", str(plots)]) == 0
    assert "granrust run" in capsys.readouterr().out
    assert any(p.suffix == ".png" for p in plots.iterdir())
    demo = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(demo), "--seconds", "1", "--quiet"]) == 0
    assert (demo / "run.h5").exists() and any(p.suffix == ".png" for p in (demo / "plots").iterdir())
    run = runfile.open_run(demo / "run.h5")
    assert run.lengths["kinetic_energy"] > 1 and run.checkpoint["status"] in ("interrupted", "complete")
    # The thesis' scene, from the examples the package ships (not a fallback): the vane.
    assert run.lengths["vane"] > 1 and run.resolved["container"]["kind"] == "cone_cylinder"
    assert (demo / "plots" / "vane_trajectory.png").exists() or any("vane" in p.name for p in (demo / "plots").iterdir())


def test_python_api_mirrors_the_cli(tmp_path, scene):
    from granrust import driver

    run = driver.run(scene, tmp_path / "api.h5", quiet=True)
    assert cli.main(["run", str(scene), "--out", str(tmp_path / "cli.h5"), "--quiet"]) == 0
    other = runfile.open_run(tmp_path / "cli.h5")
    for name in run.observables:
        for f, v in run[name].items():
            assert isinstance(v, np.ndarray) and np.array_equal(v, other[name][f])
    import granrust

    if hasattr(granrust, "run"):  # re-exported by granrust/__init__.py
        assert granrust.open is runfile.open_run and granrust.run is driver.run


# ----------------------------------------------------------------------------- broken files
def granrust(*args: object, timeout: float = 60) -> subprocess.CompletedProcess:
    """The command line in a subprocess: a hang fails the test after ``timeout`` s instead
    of blocking the suite."""
    return subprocess.run([sys.executable, "-m", "granrust.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def interrupted_run(tmp_path_factory) -> Path:
    """A run stopped at step 1234 of 2000 (checkpoint written), to copy and damage."""
    from granrust import driver

    path = tmp_path_factory.mktemp("interrupted") / "run.h5"
    assert driver.execute(SCENE, path, quiet=True, stop_step=1234).status == "interrupted"
    return path


def _copy_run(run: Path, directory: Path, *, keep: float = 1.0, checkpoint: bool = True) -> Path:
    """A copy of a run file cut to the fraction ``keep`` of its bytes, with its checkpoint."""
    copy = directory / "copy.h5"
    data = run.read_bytes()
    copy.write_bytes(data[: int(len(data) * keep)])
    if checkpoint:
        Path(runfile.checkpoint_path(copy)).write_bytes(Path(runfile.checkpoint_path(run)).read_bytes())
    return copy


def _zero_index_blocks(path: Path) -> None:
    """Zero every byte of the second half of a run file that is not sample data: the chunk
    indices of the later samples (HDF5 metadata, checksummed)."""
    data = np.frombuffer(path.read_bytes(), dtype=np.uint8).copy()
    sample = np.zeros(len(data), dtype=bool)
    with runfile.reading(path) as h5:
        def mark(name: str, obj: object) -> None:
            if isinstance(obj, h5py.Dataset) and obj.chunks:
                for i in range(obj.id.get_num_chunks()):
                    chunk = obj.id.get_chunk_info(i)
                    sample[chunk.byte_offset:chunk.byte_offset + chunk.size] = True
        h5.visititems(mark)
    index = np.flatnonzero(~sample)
    index = index[index > len(data) // 2]
    assert len(index) > 100
    data[index] = 0
    path.write_bytes(data.tobytes())


@pytest.mark.parametrize("keep", [0.3, 0.6])
def test_a_truncated_run_file_is_reported_at_once_naming_it(tmp_path, interrupted_run, keep):
    """`info`, `analyze` and `resume` on a run file cut to 30 or 60 % of its bytes (an
    interrupted copy) exit with 1 at once, naming the file as truncated (HDF5's SWMR reader
    retried the missing blocks for more than 10 minutes); `resume` leaves the file as it was
    and no RUN.h5.tmp, and says how to start again."""
    path = _copy_run(interrupted_run, tmp_path, keep=keep)
    before = path.read_bytes()
    for args in (["info", path], ["analyze", path, "--plots", tmp_path / "plots"], ["resume", path, "--quiet"]):
        done = granrust(*args)
        assert done.returncode == 1, done.stderr
        assert f"run file {path}: truncated: {len(before)} of its {interrupted_run.stat().st_size} bytes" in done.stderr
        assert "Traceback" not in done.stderr
    assert f"granrust resume --restart {path}" in done.stderr
    assert path.read_bytes() == before and not Path(f"{path}.tmp").exists()


def test_a_damaged_file_of_a_killed_writer_is_reported_at_once(tmp_path):
    """A killed writer's run file (HDF5 marks it open for writing, so it is read in SWMR
    mode, whose reader retries a block that fails its checksum) with its later chunk
    indices zeroed: `info` exits with 1 at once, naming the file as damaged, where it
    slept for ever; the intact file reads."""
    path = tmp_path / "live.h5"
    shapes = {"kinetic_energy": runfile.field_shapes("kinetic_energy", 10),
              "center_of_mass": runfile.field_shapes("center_of_mass", 10)}
    writer = runfile.RunWriter.create(path, attrs={"scene": "", "resolved": "{}", "version": "x", "seed": 0},
                                      shapes=shapes)
    writer.publish()
    for i in range(3000):
        writer.append("kinetic_energy", 0.1 * i, {"translational": i, "rotational": -i})
        writer.append("center_of_mass", 0.1 * i, {"position": np.full(3, i), "velocity": np.full(3, -i)})
        if i % 10 == 0:
            writer.flush()
    writer.flush()
    killed = tmp_path / "killed.h5"
    killed.write_bytes(path.read_bytes())  # what SIGKILL leaves: the writer has not closed it
    writer.close()
    done = granrust("info", killed)
    assert done.returncode == 0 and "kinetic_energy             3000 samples" in done.stdout, done.stderr
    _zero_index_blocks(killed)
    done = granrust("info", killed)
    assert done.returncode == 1, done.stderr
    assert f"run file {killed}: damaged or truncated" in done.stderr and "Traceback" not in done.stderr


def test_resume_of_a_damaged_run_file_fails_and_leaves_no_temporary_file(tmp_path, interrupted_run):
    path = _copy_run(interrupted_run, tmp_path)
    _zero_index_blocks(path)
    before = path.read_bytes()
    done = granrust("resume", path, "--quiet")
    assert done.returncode == 1, done.stderr
    assert f"run file {path}: damaged or truncated" in done.stderr and "Traceback" not in done.stderr
    assert path.read_bytes() == before and not Path(f"{path}.tmp").exists()


def test_messages_name_a_non_hdf5_file_and_a_truncated_checkpoint(tmp_path, interrupted_run):
    fake = tmp_path / "fake.h5"
    fake.write_text("not a run file\n")
    for verb in ("info", "resume"):
        done = granrust(verb, fake)
        assert done.returncode == 1
        assert f"run file {fake}: not an HDF5 file" in done.stderr, done.stderr
    assert "granrust run SCENE.toml" in done.stderr  # no scene to restart from: run the scene again
    path = _copy_run(interrupted_run, tmp_path)
    ckpt = Path(runfile.checkpoint_path(path))
    ckpt.write_bytes(ckpt.read_bytes()[: ckpt.stat().st_size // 2])
    done = granrust("resume", path, "--quiet")
    assert done.returncode == 1 and f"checkpoint {ckpt}: truncated" in done.stderr, done.stderr
    assert f"granrust resume --restart {path}" in done.stderr
    done = granrust("info", path)  # the samples are still shown, the checkpoint's fault too
    assert done.returncode == 1 and "kinetic_energy" in done.stdout
    assert f"checkpoint unreadable: checkpoint {ckpt}: truncated" in done.stdout


def test_resume_without_a_checkpoint_is_refused_unless_restart(tmp_path, interrupted_run):
    """A run file copied without its checkpoint: `resume` exits with 1 and leaves it as it
    was; `resume --restart` runs its scene again from the start, to the end."""
    path = _copy_run(interrupted_run, tmp_path, checkpoint=False)
    before = path.read_bytes()
    done = granrust("resume", path, "--quiet")
    assert done.returncode == 1
    assert f"run file {path}: no checkpoint to continue from ({path}.ckpt does not exist" in done.stderr
    assert f"`granrust resume --restart {path}` runs its scene again from the start" in done.stderr
    assert path.read_bytes() == before and not Path(f"{path}.ckpt").exists()
    done = granrust("resume", path, "--quiet", "--restart")
    assert done.returncode == 0 and "complete, 2000 steps" in done.stderr, done.stderr
    run = runfile.open_run(path)
    assert run.checkpoint["status"] == "complete" and run.lengths["kinetic_energy"] == 201
    done = granrust("resume", path, "--quiet", "--restart")  # a checkpoint now: nothing restarts
    assert done.returncode == 0 and "complete, 2000 steps (0 particle-steps/s" in done.stderr


def test_bad_containers_are_refused_naming_the_key_and_the_file(tmp_path):
    """A cone-based cylinder narrower than a grain, an STL with a NaN vertex: exit 2 with a
    message naming [container].diameter, or the file and the facet; no traceback."""
    narrow = tmp_path / "narrow.toml"
    narrow.write_text(SCENE.replace('kind = "box"\nsize = [0.03, 0.03, 0.05]',
                                    'kind = "cone_cylinder"\ndiameter = 0.0035\nvolume = 4e-7'))
    done = granrust("run", narrow, "--out", tmp_path / "narrow.h5", "--quiet")
    assert done.returncode == 2 and "[container].diameter = 0.0035: too narrow to pour grains" in done.stderr
    from granrust.scenes.mesh import cone_cylinder_mesh, write_stl

    vertices, triangles = cone_cylinder_mesh(0.02, 0.01, 0.04, segments=24)
    vertices[5, 2] = np.nan
    with np.errstate(invalid="ignore"):  # the facet normals of the NaN vertex
        write_stl(str(tmp_path / "cup.stl"), vertices, triangles)
    cup = tmp_path / "cup.toml"
    cup.write_text(SCENE.replace('kind = "box"\nsize = [0.03, 0.03, 0.05]', 'kind = "mesh"\npath = "cup.stl"'))
    done = granrust("run", cup, "--out", tmp_path / "cup.h5", "--quiet")
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    first = int(np.flatnonzero((triangles == 5).any(axis=1))[0]) + 1
    assert f"{tmp_path / 'cup.stl'}: facet {first} of {len(triangles)} (counted from 1 in file order) has a " \
           "non-finite vertex" in done.stderr


def test_shipped_examples_run_by_name_from_anywhere(tmp_path, capsys, monkeypatch):
    """The example scenes ship with the package: `granrust examples` lists them and a name
    stands for its file in any working directory; an unknown name says what exists."""
    from granrust import scenefile

    monkeypatch.chdir(tmp_path)
    assert cli.main(["examples"]) == 0
    listed = capsys.readouterr().out
    assert "vane " in listed and "quasi2d_pour" in listed
    assert scenefile.load("box").source == str(scenefile.EXAMPLES_DIR / "box.toml")
    assert scenefile.load("vane.toml").resolved["container"]["kind"] == "cone_cylinder"
    assert cli.main(["run", "nosuch", "--out", "x.h5", "--quiet"]) == cli.EXIT_SCENE
    assert "no shipped example" in capsys.readouterr().err and "vane" in listed

"""Snapshots: `[record] frames`, `granrust export` (extended XYZ, VTU/PVD, LAMMPS dump, wall
meshes) and `granrust render`. Every exported file is read back by a reader independent
of the writer (meshio, or a parser written here) and compared with the run file."""
from __future__ import annotations

import math
import os
import shlex
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")
meshio = pytest.importorskip("meshio")

import granrust  # noqa: E402
from granrust import driver, runfile, scenefile  # noqa: E402
from granrust.errors import SceneError  # noqa: E402
from granrust.frames import open_frames  # noqa: E402

FREQUENCY, GAMMA, G = 200.0, 10.0, 9.81
AMPLITUDE = GAMMA * G / (2 * math.pi * FREQUENCY) ** 2
SIZE = (0.02, 0.02, 0.03)
BOX = f"""
[simulation]
duration = 0.01
dt = 1e-5
seed = 2
threads = 1

[container]
kind = "box"
size = [{SIZE[0]}, {SIZE[1]}, {SIZE[2]}]

[drive]
kind = "sine"
frequency = {FREQUENCY}
gamma = {GAMMA}

[grains]
count = 30
fill = "lattice"
velocity_sigma = 0.05

[record]
kinetic_energy = 1e-3
center_of_mass = 1e-3
frames = {{ interval = 2e-3 }}
"""
N_FRAMES = 6  # steps 0, 200, ..., 1000


def cli(*args: object, timeout: float = 60) -> subprocess.CompletedProcess:
    """The command line in a subprocess (a hang fails after ``timeout`` s)."""
    env = dict(os.environ, PYTHONPATH=str(Path(granrust.__file__).resolve().parents[1]))
    return subprocess.run([sys.executable, "-m", "granrust.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env)


@pytest.fixture(scope="module")
def box_run(tmp_path_factory) -> str:
    path = str(tmp_path_factory.mktemp("box") / "run.h5")
    assert driver.execute(BOX, path, quiet=True).status == "complete"
    return path


@pytest.fixture(scope="module")
def box_frames(box_run) -> dict[str, np.ndarray]:
    return runfile.open_run(box_run).frames


# ----------------------------------------------------------------------------- readers
def read_extxyz(path: Path) -> list[tuple[dict[str, str], list[list[str]]]]:
    """Frames of an extended-XYZ file as (header key -> value, rows of fields)."""
    lines = path.read_text().splitlines()
    out, k = [], 0
    while k < len(lines):
        n = int(lines[k])
        header = dict(item.split("=", 1) for item in shlex.split(lines[k + 1]))
        out.append((header, [line.split() for line in lines[k + 2:k + 2 + n]]))
        k += 2 + n
    return out


def read_lammps_dump(path: Path) -> list[dict[str, object]]:
    """Frames of a LAMMPS text dump: time, step, box bounds (flags, lo/hi), columns."""
    lines = path.read_text().splitlines()
    frames, k = [], 0
    while k < len(lines):
        frame: dict[str, object] = {}
        while not lines[k].startswith("ITEM: ATOMS"):
            item = lines[k]
            if item == "ITEM: TIME":
                frame["time"], k = float(lines[k + 1]), k + 2
            elif item == "ITEM: TIMESTEP":
                frame["step"], k = int(lines[k + 1]), k + 2
            elif item == "ITEM: NUMBER OF ATOMS":
                frame["n"], k = int(lines[k + 1]), k + 2
            elif item.startswith("ITEM: BOX BOUNDS"):
                frame["flags"] = item.split()[3:]
                frame["bounds"] = np.array([[float(x) for x in lines[k + 1 + a].split()] for a in range(3)])
                k += 4
            else:
                raise AssertionError(f"unexpected line {item!r}")
        names = lines[k].split()[2:]
        rows = [line.split() for line in lines[k + 1:k + 1 + frame["n"]]]
        frame["columns"] = {name: [row[c] for row in rows] for c, name in enumerate(names)}
        frames.append(frame)
        k += 1 + frame["n"]
    return frames


def floats(values: list[str]) -> np.ndarray:
    return np.array([float(v) for v in values])


# ----------------------------------------------------------------------------- recording
def test_frames_hold_every_grain_in_tag_order_consistent_with_the_observables(box_run, box_frames):
    run = runfile.open_run(box_run)
    f = box_frames
    dt = 1e-5
    assert f["position"].shape == (N_FRAMES, 30, 3) and np.array_equal(f["tags"], np.arange(30))
    assert np.array_equal(f["step"], 200 * np.arange(N_FRAMES)) and np.allclose(f["time"], f["step"] * dt, rtol=1e-12)
    assert np.all(f["radius"] == 0.002) and np.all(f["species"] == 0)
    one = open_frames(box_run).read(3)  # frames one by one, as export and render read them
    assert one.time == f["time"][3] and one.step == 600 and np.array_equal(one.omega, f["omega"][3])
    # The frames against independently computed observables, at the frames' times (every other sample):
    # the centre of mass is the mean position, the kinetic energies are sums of 1/2 m v^2 and 1/5 m R^2 w^2.
    mass = 8000.0 * 4 / 3 * math.pi * f["radius"] ** 3
    com, ke = run["center_of_mass"], run["kinetic_energy"]
    assert np.array_equal(com["time"][::2], f["time"])
    assert np.allclose(f["position"].mean(axis=1), com["position"][::2], rtol=1e-12, atol=1e-15)
    assert np.allclose(0.5 * np.einsum("g,fgk->f", mass, f["velocity"] ** 2), ke["translational"][::2], rtol=1e-10)
    assert np.allclose(0.2 * np.einsum("g,fgk->f", mass * f["radius"] ** 2, f["omega"] ** 2), ke["rotational"][::2],
                       rtol=1e-10, atol=1e-30)
    assert ke["rotational"][-1] > 0  # the grains spin: omega is really tested
    # the container's displacement, z = A sin(2 pi f t) (eq. 1.2; phase 0 for a box)
    assert np.allclose(f["wall_displacement"], AMPLITUDE * np.sin(2 * math.pi * FREQUENCY * f["time"]), rtol=0,
                       atol=1e-12 * AMPLITUDE)


def test_a_typo_in_record_frames_is_refused_naming_the_key():
    with pytest.raises(SceneError, match=r"unknown key \[record\]\.frames\.intervl \(did you mean 'interval'\?\)"):
        scenefile.load(BOX.replace("{ interval = 2e-3 }", "{ intervl = 2e-3 }"))
    with pytest.raises(SceneError, match=r"unknown key \[record\]\.framez \(did you mean 'frames'\?\)"):
        scenefile.load(BOX.replace("frames = {", "framez = {"))
    with pytest.raises(SceneError, match=r"\[record\]\.frames\.interval = 2\.5e-05 s is not within 1 %"):
        scenefile.load(BOX.replace("{ interval = 2e-3 }", "{ interval = 2.5e-5 }"))


def test_a_resumed_run_has_the_frames_of_the_uninterrupted_one(tmp_path, box_run, box_frames):
    out = str(tmp_path / "run.h5")
    assert driver.execute(BOX, out, quiet=True, stop_step=450).status == "interrupted"  # between two frames
    assert runfile.open_run(out).lengths["frames"] == 3
    assert driver.execute_resume(out, quiet=True).status == "complete"
    resumed = runfile.open_run(out).frames
    assert set(resumed) == set(box_frames)
    for name, values in box_frames.items():
        assert np.array_equal(resumed[name], values), name
    with h5py.File(out, "r") as a, h5py.File(box_run, "r") as b:
        assert a.attrs["geometry"] == b.attrs["geometry"]


# ----------------------------------------------------------------------------- export
def test_extended_xyz_reads_back_exactly(tmp_path, box_run, box_frames):
    done = cli("export", box_run, "--format", "extxyz", "--out", tmp_path, "--frames", "1:6:2")
    assert done.returncode == 0, done.stderr
    blocks = read_extxyz(tmp_path / "grains.xyz")
    assert len(blocks) == 3
    f = box_frames
    for (header, rows), i in zip(blocks, (1, 3, 5)):
        assert header["Properties"] == "species:S:1:pos:R:3:radius:R:1:velo:R:3:omega:R:3:id:I:1"
        assert float(header["Time"]) == f["time"][i] and int(header["Step"]) == f["step"][i]
        assert header["pbc"] == "F F F"
        lattice = np.array(header["Lattice"].split(), dtype=float).reshape(3, 3)
        origin = np.array(header["Origin"].split(), dtype=float)
        assert np.all(np.diag(lattice) > SIZE) and np.all(origin < 0)  # the domain holds the box
        cols = list(zip(*rows))
        assert set(cols[0]) == {"steel"}
        assert np.array_equal(np.column_stack([floats(c) for c in cols[1:4]]), f["position"][i])
        assert np.array_equal(floats(cols[4]), f["radius"])
        assert np.array_equal(np.column_stack([floats(c) for c in cols[5:8]]), f["velocity"][i])
        assert np.array_equal(np.column_stack([floats(c) for c in cols[8:11]]), f["omega"][i])
        assert [int(c) for c in cols[11]] == list(f["tags"])
    assert sorted(p.name for p in tmp_path.glob("walls_*.stl")) == [f"walls_00000{i}.stl" for i in (1, 3, 5)]


def test_lammps_dump_reads_back_exactly(tmp_path, box_run, box_frames):
    assert cli("export", box_run, "--format", "lammps-dump", "--out", tmp_path).returncode == 0
    dump = read_lammps_dump(tmp_path / "grains.dump")
    f = box_frames
    assert len(dump) == N_FRAMES
    with h5py.File(box_run, "r") as h5:
        lo, hi = np.asarray(__import__("json").loads(h5.attrs["geometry"])["domain"])
    for i, frame in enumerate(dump):
        assert frame["step"] == f["step"][i] and frame["time"] == f["time"][i] and frame["n"] == 30
        assert frame["flags"] == ["ff", "ff", "ff"]
        assert np.array_equal(frame["bounds"], np.column_stack([lo, hi]))
        c = frame["columns"]
        assert list(c) == "id type x y z radius vx vy vz omegax omegay omegaz".split()
        assert [int(x) - 1 for x in c["id"]] == list(f["tags"]) and set(c["type"]) == {"1"}
        assert np.array_equal(np.column_stack([floats(c[k]) for k in "xyz"]), f["position"][i])
        assert np.array_equal(floats(c["radius"]), f["radius"])
        assert np.array_equal(np.column_stack([floats(c["v" + k]) for k in "xyz"]), f["velocity"][i])
        assert np.array_equal(np.column_stack([floats(c["omega" + k]) for k in "xyz"]), f["omega"][i])


def test_vtu_series_and_wall_meshes_follow_the_run(tmp_path, box_run, box_frames):
    assert cli("export", box_run, "--format", "vtu", "--out", tmp_path).returncode == 0
    f = box_frames
    for stem in ("grains", "walls"):
        sets = ET.parse(tmp_path / f"{stem}.pvd").getroot().findall("./Collection/DataSet")
        assert [float(d.get("timestep")) for d in sets] == list(f["time"])
        assert [d.get("file") for d in sets] == [f"{stem}_{i:06d}.vtu" for i in range(N_FRAMES)]
    lx, ly, lz = SIZE
    for i in range(N_FRAMES):
        grains = meshio.read(tmp_path / f"grains_{i:06d}.vtu")
        assert np.array_equal(grains.points, f["position"][i])
        assert np.array_equal(grains.point_data["radius"], f["radius"])
        assert np.array_equal(grains.point_data["velocity"], f["velocity"][i])
        assert np.array_equal(grains.point_data["omega"], f["omega"][i])
        assert np.array_equal(grains.point_data["id"], f["tags"])
        # the six walls of the box, each clipped to the box, moved by z = A sin(2 pi f t)
        walls = meshio.read(tmp_path / f"walls_{i:06d}.vtu")
        z = AMPLITUDE * math.sin(2 * math.pi * FREQUENCY * f["time"][i])
        which = walls.cell_data["surface"][0]
        tri = walls.cells_dict["triangle"]
        assert sorted(set(which)) == list(range(6))
        expected = {0: (2, 0.0), 1: (2, lz), 2: (0, 0.0), 3: (0, lx), 4: (1, 0.0), 5: (1, ly)}  # box's wall order
        for w, (axis, value) in expected.items():
            corners = walls.points[tri[which == w]].reshape(-1, 3) - (0.0, 0.0, z)
            assert np.allclose(corners[:, axis], value, rtol=0, atol=1e-15), w
            lo, hi = corners.min(axis=0), corners.max(axis=0)
            span = [a for a in range(3) if a != axis]
            assert np.allclose(lo[span], 0.0, atol=1e-15) and np.allclose(hi[span], np.array(SIZE)[span], atol=1e-15)
            area = 0.5 * np.linalg.norm(np.cross(*(walls.points[tri[which == w]][:, 1:] -
                                                   walls.points[tri[which == w]][:, :1]).transpose(1, 0, 2)), axis=1)
            assert math.isclose(area.sum(), np.prod(np.array(SIZE)[span]), rel_tol=1e-12), w
    # the STL of the other formats: the same surfaces (in single precision)
    assert cli("export", box_run, "--format", "extxyz", "--out", tmp_path / "x", "--frames", "4").returncode == 0
    stl = meshio.read(tmp_path / "x" / "walls_000004.stl")
    ref = meshio.read(tmp_path / "walls_000004.vtu")
    assert len(stl.cells_dict["triangle"]) == len(ref.cells_dict["triangle"])
    assert np.allclose(np.sort(stl.points[stl.cells_dict["triangle"]].reshape(-1, 3), axis=0),
                       np.sort(ref.points[ref.cells_dict["triangle"]].reshape(-1, 3), axis=0), rtol=0, atol=1e-8)


PERIODIC = """
[simulation]
duration = 0.01
dt = 1e-5
seed = 3
threads = 1

[container]
kind = "periodic_box"
size = [0.016, 0.016, 0.03]

[grains]
count = 20
fill = "lattice"
velocity_sigma = 1.0

[record]
frames = { interval = 5e-3 }
"""


def test_periodic_axes_are_wrapped_and_flagged(tmp_path):
    path = tmp_path / "run.h5"
    assert driver.execute(PERIODIC, path, quiet=True).status == "complete"
    f = runfile.open_run(path).frames
    for fmt in ("extxyz", "lammps-dump"):
        assert cli("export", path, "--format", fmt, "--out", tmp_path / fmt).returncode == 0
    blocks = read_extxyz(tmp_path / "extxyz" / "grains.xyz")
    dump = read_lammps_dump(tmp_path / "lammps-dump" / "grains.dump")
    assert blocks[0][0]["pbc"] == "T T F" and dump[0]["flags"] == ["pp", "pp", "ff"]
    lo, hi = dump[0]["bounds"][:, 0], dump[0]["bounds"][:, 1]
    assert np.allclose(lo[:2], 0.0) and np.allclose(hi[:2], 0.016)  # the period
    moved = 0
    for i, (header, rows) in enumerate(blocks):
        pos = np.array([[float(x) for x in row[1:4]] for row in rows])
        assert np.array_equal(pos, np.column_stack([floats(dump[i]["columns"][k]) for k in "xyz"]))
        assert np.all(pos[:, :2] >= lo[:2]) and np.all(pos[:, :2] < hi[:2])
        images = (f["position"][i] - pos)[:, :2] / (hi - lo)[:2]
        assert np.allclose(images, np.round(images), atol=1e-9) and np.array_equal(pos[:, 2], f["position"][i][:, 2])
        moved += int(np.any(np.round(images) != 0))
    assert moved > 0  # some grain crossed the period: the wrapping was exercised


def test_the_vane_and_the_cone_based_cylinder_as_moving_surfaces(tmp_path):
    path = tmp_path / "vane.h5"
    scene = scenefile.load(scenefile.EXAMPLES_DIR / "vane.toml", overrides={
        "grains.count": 60, "simulation.duration": 0.01, "simulation.threads": 1,
        "record": {"frames": {"interval": 5e-3}, "vane": 5e-3}})
    assert driver.execute(scene, path, quiet=True).status == "complete"
    run = runfile.open_run(path)
    f = run.frames
    assert np.array_equal(f["vane_theta"][:, 0], run["vane"]["theta"])
    assert abs(f["vane_theta"][-1, 0]) > 0  # it turned
    assert cli("export", path, "--format", "vtu", "--out", tmp_path / "vtu").returncode == 0
    c = run.resolved["container"]
    radius, height = c["diameter"] / 2, c["height"]
    slope = run.resolved["build"]["builder_resolved"]["container"]["slope_rad"]
    amplitude, frequency = run.resolved["drive"]["amplitude"], run.resolved["drive"]["frequency"]
    vane = run.resolved["build"]["builder_resolved"]["vane"]
    for i, t in enumerate(f["time"]):
        walls = meshio.read(tmp_path / "vtu" / f"walls_{i:06d}.vtu")
        which, tri = walls.cell_data["surface"][0], walls.cells_dict["triangle"]
        z0 = amplitude * math.sin(2 * math.pi * frequency * t)
        cone, cylinder, blade = (walls.points[np.unique(tri[which == k])] for k in range(3))
        rho = np.hypot(cone[:, 0], cone[:, 1])
        assert np.allclose(cone[:, 2] - z0, rho * math.tan(slope), atol=1e-15) and math.isclose(rho.max(), radius)
        assert np.allclose(np.hypot(cylinder[:, 0], cylinder[:, 1]), radius)
        assert np.allclose(np.sort(np.unique(np.round(cylinder[:, 2] - z0, 12))), [round(radius * math.tan(slope), 12),
                                                                                  height])
        # the blade, fixed in the lab frame, turned by theta: its long axis along angle + theta
        along = np.linalg.svd(blade[:, :2] - blade[:, :2].mean(axis=0))[2][0]
        angle = (math.atan2(along[1], along[0]) - vane["angle"] - f["vane_theta"][i, 0]) % math.pi
        assert min(angle, math.pi - angle) < 1e-9
        assert np.allclose(blade.mean(axis=0), vane["centre"], atol=1e-12)
    # the side and top views draw it
    done = cli("render", path, "--out", tmp_path / "png", "--frames", "-1")
    assert done.returncode == 0 and (tmp_path / "png" / "frame_000002.png").stat().st_size > 0


# ----------------------------------------------------------------------------- render and errors
def test_render_writes_png_frames_and_refuses_a_movie_without_ffmpeg(tmp_path, box_run):
    import matplotlib.image
    from matplotlib import animation

    done = cli("render", box_run, "--out", tmp_path / "png", "--frames", "0:6:2")
    assert done.returncode == 0, done.stderr
    pngs = sorted((tmp_path / "png").iterdir())
    assert [p.name for p in pngs] == ["frame_000000.png", "frame_000002.png", "frame_000004.png"]
    for p in pngs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        image = matplotlib.image.imread(p)
        assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 200
        assert image[..., :3].std() > 0.05  # something is drawn
    movie = tmp_path / "movie.mp4"
    done = cli("render", box_run, "--out", movie, "--frames", "0:2")
    if animation.writers.is_available("ffmpeg"):
        assert done.returncode == 0 and movie.stat().st_size > 0
    else:
        assert done.returncode == 2 and "needs ffmpeg" in done.stderr and "give a directory" in done.stderr
        assert not movie.exists() and not (tmp_path / "movie").exists()


def test_export_errors_name_the_cause(tmp_path, box_run):
    plain = tmp_path / "plain.h5"
    assert driver.execute(BOX.replace("frames = { interval = 2e-3 }", ""), plain, quiet=True).status == "complete"
    for verb in (["export", plain, "--format", "vtu"], ["render", plain]):
        done = cli(*verb, "--out", tmp_path / "out")
        assert done.returncode == 1 and "no frames recorded" in done.stderr and "[record]" in done.stderr
        assert "frames = { interval" in done.stderr
    old = tmp_path / "old.h5"  # the frames layout before radius, species and geometry were stored
    old.write_bytes(Path(box_run).read_bytes())
    with h5py.File(old, "a") as h5:
        del h5["frames/radius"], h5.attrs["geometry"]
    done = cli("export", old, "--format", "vtu", "--out", tmp_path / "out")
    assert done.returncode == 1 and "older granrust" in done.stderr and "/frames/radius" in done.stderr
    assert "geometry" in done.stderr and "run its scene again" in done.stderr
    done = cli("export", box_run, "--format", "pdb", "--out", tmp_path / "out")
    assert done.returncode == 2 and "--format = 'pdb'" in done.stderr
    for spec in ("7", "1:2:3:4", "a,b", "3:3"):
        done = cli("export", box_run, "--format", "extxyz", "--out", tmp_path / "out", "--frames", spec)
        assert done.returncode == 2 and f"--frames = {spec!r}" in done.stderr, spec


def test_a_noise_drive_displacement_is_the_kernels_multisine(tmp_path):
    from granrust.scenes.drive import initial_displacement
    from granrust.system import NoiseMotion, PlaneWall, System

    noisy = BOX.replace(f'kind = "sine"\nfrequency = {FREQUENCY}\ngamma = {GAMMA}', 'kind = "noise"\ngamma = 2.0')
    noisy = noisy.replace("interval = 2e-3", "interval = 1e-4")
    path = tmp_path / "noise.h5"
    assert driver.execute(noisy, path, quiet=True).status == "complete"
    f = runfile.open_run(path).frames
    motion = NoiseMotion(gamma=2.0, seed=2)  # [drive].seed 0 + [simulation].seed 2
    d = f["wall_displacement"]
    assert math.isclose(d[0], initial_displacement(motion), rel_tol=1e-12)
    # the multisine from the phases the kernel starts with, continued analytically:
    # z(t) = sum_k a_k / w_k^2 sin(phi_k + w_k t) (a_k = a_rms sqrt(2 / M), a_rms = Gamma g / sqrt 2)
    probe = System(np.zeros((1, 3)), 1e-3, walls=[PlaneWall(point=(0.0, 0.0, -1.0), normal=(0.0, 0.0, 1.0),
                                                            driven=True)], drive=motion,
                   domain=((-0.01, -0.01, -0.01), (0.01, 0.01, 0.01)), dt=1e-6)
    phasor = probe.snapshot().drive_phasor
    phi = np.arctan2(phasor[:, 1], phasor[:, 0])
    m = motion.components
    w = 2 * math.pi * (200.0 + (np.arange(m) + 0.5) * 200.0 / m)
    a_k = 2.0 * G / math.sqrt(2) * math.sqrt(2.0 / m)
    expected = np.sin(phi[None, :] + w[None, :] * f["time"][:, None]) @ (a_k / w**2)
    assert np.std(d) > 1e-7  # it moves (~ Gamma g / w^2)
    assert np.allclose(d, expected, rtol=0, atol=1e-9 * np.abs(expected).max())

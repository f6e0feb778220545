"""End-to-end test of `granrust analyze` (analyze_file) on a small synthetic run file.

The file follows the run-file layout of the production driver: root attributes
scene/resolved/version/seed, /observables/<name>/{time, fields}, /frames/...
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")
mimage = pytest.importorskip("matplotlib.image")

from granrust.analysis.report import analyze_file, main_analyze  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
N = 4000  # observable samples
DT = 5e-4
N_FRAMES = 200
N_SUB = 12


def _ou(rng: np.random.Generator, n: int, dt: float, tau: float, var: float) -> np.ndarray:
    a = np.exp(-dt / tau)
    x = np.empty(n)
    x[0] = np.sqrt(var) * rng.normal()
    noise = np.sqrt(var * (1 - a * a)) * rng.normal(size=n)
    for k in range(1, n):
        x[k] = a * x[k - 1] + noise[k]
    return x


def write_run(path: Path, *, with_frames: bool = True, only: tuple[str, ...] | None = None) -> None:
    rng = np.random.default_rng(7)
    t = np.arange(N) * DT
    omega_c = 2.0 + _ou(rng, N, DT, 0.01, 4.0)
    theta_c = np.concatenate([[0.0], np.cumsum(omega_c[:-1]) * DT])
    omega = omega_c + _ou(rng, N, DT, 0.002, 1.0)
    theta = np.concatenate([[0.0], np.cumsum(omega[:-1]) * DT])
    with h5py.File(path, "w") as h5:
        h5.attrs["scene"] = "[simulation]\nduration = 2.0\n"
        h5.attrs["resolved"] = json.dumps({"simulation": {"duration": 2.0, "dt": DT}})
        h5.attrs["version"] = "0.1.0"
        h5.attrs["seed"] = 1
        obs = h5.create_group("observables")
        g = obs.create_group("vane")
        g["time"], g["theta"], g["omega"] = t, theta, omega
        if only is not None:
            return
        g = obs.create_group("collective_rotation")
        g["time"], g["omega_c"], g["theta_c"] = t, omega_c, theta_c
        g = obs.create_group("angular_momentum")
        g["time"], g["m_ax"], g["m_rot"] = t, 1e-3 * omega_c, -1e-3 * omega_c + 1e-5 * rng.normal(size=N)
        g = obs.create_group("center_of_mass")
        vel = np.stack([1e-3 + 1e-2 * _ou(rng, N, DT, 0.002, 1.0), 1e-2 * rng.normal(size=N),
                        1e-2 * rng.normal(size=N)], axis=1)
        g["time"], g["velocity"] = t, vel
        g["position"] = np.concatenate([np.zeros((1, 3)), np.cumsum(vel[:-1], axis=0) * DT]) + [0, 0, 0.01]
        g = obs.create_group("kinetic_energy")
        g["time"], g["translational"], g["rotational"] = t, 1 + 0.1 * rng.random(N), 0.2 + 0.01 * rng.random(N)
        g = obs.create_group("coordination")
        g["time"], g["z"] = t, 5 + 0.1 * rng.normal(size=N)
        g = obs.create_group("wall_force")
        fx = np.where(vel[:, 0] >= 0, -2.0, -3.0) * vel[:, 0] + 1e-4 * rng.normal(size=N)
        g["time"], g["tangential"] = t, np.stack([fx, 0 * fx, 0 * fx], axis=1)
        g["normal"] = np.stack([0 * fx, 0 * fx, 1 + 0 * fx], axis=1)
        g = obs.create_group("energy_balance")
        g["time"] = t
        for f in ("drive_work", "dissipated", "kinetic", "potential", "elastic", "residual"):
            g[f] = rng.random(N)
        if with_frames:
            fr = h5.create_group("frames")
            tf = np.arange(N_FRAMES) * 0.01
            fr["time"] = tf
            fr["tags"] = np.arange(N_SUB)
            radius = 0.01 + 0.02 * rng.random(N_SUB)
            phi0 = rng.uniform(0, 2 * np.pi, N_SUB)
            # grains rotate rigidly with small jitter; half of them also random-walk in angle
            walk = np.cumsum(rng.normal(scale=0.05, size=(N_FRAMES, N_SUB)), axis=0) * (np.arange(N_SUB) % 2)
            phi = phi0 + 0.5 * tf[:, None] + walk
            pos = np.stack([radius * np.cos(phi), radius * np.sin(phi), 0.01 + 0 * phi], axis=-1)
            pos[..., :2] += 2e-4 * rng.normal(size=(N_FRAMES, N_SUB, 2))
            fr["position"] = pos
            fr["velocity"] = np.zeros_like(pos)
            fr["omega"] = np.zeros_like(pos)


EXPECTED_PNGS = {
    "vane_msd.png", "vane_psd.png", "vane_trajectory.png", "vane_local_slope.png",
    "collective_rotation_msd.png", "collective_rotation_psd.png", "collective_rotation_trajectory.png",
    "theta_vs_theta_c.png", "angular_momentum_psd.png", "center_of_mass.png", "center_of_mass_xy.png",
    "kinetic_energy.png", "coordination.png", "energy_balance.png", "force_vs_velocity.png",
    "frames_angles.png", "frames_xy.png", "frames_angular_msd.png", "frames_xy_msd.png",
}


def _assert_valid_png(path: Path) -> None:
    with open(path, "rb") as fh:
        assert fh.read(8) == PNG_SIGNATURE, f"{path.name} is not a PNG"
    img = mimage.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100, path.name
    # non-uniform pixels: something was drawn; and more than axes alone (several distinct colours)
    flat = img[..., :3].reshape(-1, 3)
    assert np.ptp(flat, axis=0).max() > 0.5, f"{path.name} is blank"
    # distinct colours at two decimals, each packed into one integer (np.unique over rows
    # sorts them lexically and took most of this test's time)
    levels = np.round(flat * 100).astype(np.int64)
    colours = (levels[:, 0] * 101 + levels[:, 1]) * 101 + levels[:, 2]
    assert len(np.unique(colours)) > 10, f"{path.name} has hardly any content"


def test_analyze_file_writes_the_standard_figures_and_summary(tmp_path: Path) -> None:
    run = tmp_path / "run.h5"
    write_run(run)
    out = tmp_path / "plots"
    text = analyze_file(run, out)
    written = {p.name for p in out.glob("*.png")}
    assert EXPECTED_PNGS <= written, f"missing: {sorted(EXPECTED_PNGS - written)}"
    for name in sorted(written):
        _assert_valid_png(out / name)
    assert (out / "summary.txt").read_text(encoding="utf-8") == text
    for needle in ("[vane]", "[collective_rotation]", "MSD regimes", "C(θ, Θ_c) =", "D (MSD slope",
                   "drift <V>", "γ+ =", "diffusing grains", "var(omega)"):
        assert needle in text, needle
    # the synthetic wall force is -2 v (v >= 0) and -3 v (v < 0): γ± are recovered
    line = next(s for s in text.splitlines() if "γ+ =" in s)
    gp = float(line.split("γ+ = ")[1].split(",")[0])
    gm = float(line.split("γ- = ")[1].split(" ")[0])
    assert gp == pytest.approx(2.0, rel=0.02) and gm == pytest.approx(3.0, rel=0.02)
    # θ and Θ_c share the drifting collective part: strongly correlated (eq. 3.3)
    c = float(text.split("C(θ, Θ_c) = ")[1].split(" ")[0])
    assert 0.5 < c <= 1.0


def test_analyze_cli_entry_point_and_partial_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = tmp_path / "small.h5"
    write_run(run, with_frames=False, only=("vane",))
    out = tmp_path / "figs"
    assert main_analyze([str(run), "--plots", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "[vane]" in printed and "[frames]" not in printed
    assert (out / "vane_msd.png").is_file() and not (out / "frames_xy_msd.png").exists()
    assert not (out / "theta_vs_theta_c.png").exists()
    with pytest.raises(SystemExit):
        main_analyze([str(tmp_path / "missing.h5"), "--plots", str(out)])

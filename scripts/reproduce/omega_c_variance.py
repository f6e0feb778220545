"""Why is the blade-free Var Omega_c of table 3.1 larger than the thesis' q1 + q2? The candidates,
each measured on one run of the cylinder scene (N = 2600, f = 200 Hz, table A.1, the one-history
preparation of ``granrust.scenes.cylinder``):

- **definition**: Omega_c of eq. 3.1, (1/N) sum_i (r_i x v_i)_z / r_i^2, against the rigid-body
  angular velocity M_c^ax / I = sum m (r x v)_z / sum m r^2 (eq. 3.4; weights r^2 instead of
  1/r^2) and against Omega_c without the grains nearer the axis than r_min, or without those in
  the funnel's apex (the 1/r^2 weight makes grains near the axis dominate; the apex is on it);
- **sampling and filtering**: Omega_c of every step against its samples every 5e-4 s, and the
  finite difference of the angles theta_i over the sampling interval (what a post-processing of
  LAMMPS' positions dumped every 5e-4 s gives: the average of Omega_c over the interval);
  the part of the variance below 100 Hz and below 50 Hz (Welch spectrum integrated);
- **what the table compares**: the thesis' q1 + q2 are the amplitudes of the two Lorentzians
  fitted to the spectrum, not a measured variance; the fitted amplitudes here are printed beside
  the measured variance.

    PYTHONPATH=python python scripts/reproduce/omega_c_variance.py --gamma 19.5 --duration 2.5 --out /tmp/omega_c

Writes ``omega_c_G<gamma>.npz`` (the series) and prints a markdown table. The thesis' values
(table 3.1): q1 + q2 = 1.28e-3, 1.50e-3, 2.01e-3, 3.61e-3 s^-2 at Gamma = 19.5, 30.6, 39.8, 59.8.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from granrust import scenefile  # noqa: E402
from granrust.analysis import welch_psd  # noqa: E402
from granrust.models.fit import fit_two_ou  # noqa: E402

THESIS_Q = {19.5: 1.1e-3 + 1.8e-4, 30.6: 1.4e-3 + 9.9e-5, 39.8: 2.0e-3 + 6.1e-6, 59.8: 3.6e-3 + 5.4e-6}
SAMPLE = 5e-4
#: Exclusion radii for the near-axis test, in grain radii (R = 2 mm).
R_MIN = (1.0, 2.5, 5.0)
#: Per-step window (s) for the sampling test.
WINDOW = 0.1


def collective(pos: np.ndarray, vel: np.ndarray, mass: np.ndarray, radius: float) -> dict[str, float]:
    """The candidate collective angular velocities of one state (axis through x = y = 0)."""
    x, y = pos[:, 0], pos[:, 1]
    r2 = x * x + y * y
    lz = x * vel[:, 1] - y * vel[:, 0]
    theta_dot = np.where(r2 > 0, lz / np.where(r2 > 0, r2, 1.0), 0.0)
    out = {"omega_c": float(theta_dot.mean()), "rigid": float(np.sum(mass * lz) / np.sum(mass * r2))}
    for k in R_MIN:
        keep = r2 >= (k * radius) ** 2
        out[f"omega_c_r{k:g}"] = float(theta_dot[keep].mean())
    apex = _at_apex(pos, radius)
    out["omega_c_no_apex"] = float(theta_dot[~apex].mean())
    return out


def _at_apex(pos: np.ndarray, radius: float) -> np.ndarray:
    """The grains in the funnel's apex: centres below 3 R (the apex is at z = 0; a grain resting
    in it has its centre at R / cos(15.8 deg) = 1.04 R) and within 2.5 R of the axis."""
    return (pos[:, 2] < 3.0 * radius) & (np.hypot(pos[:, 0], pos[:, 1]) < 2.5 * radius)


def prepare(gamma: float, seed: int, threads: int, grains: int):
    scene = scenefile.load(ROOT / "examples" / "cylinder.toml",
                           overrides={"drive.gamma": gamma, "simulation.seed": seed, "grains.count": grains})
    t0 = time.perf_counter()
    built = scenefile.build(scene, threads=threads)
    return built.system, time.perf_counter() - t0


def run(gamma: float, duration: float, skip: float, seed: int, threads: int, grains: int) -> dict[str, np.ndarray]:
    s, t_build = prepare(gamma, seed, threads, grains)
    assert s.axis == (0.0, 0.0) or tuple(s.axis) == (0.0, 0.0), s.axis
    mass, radius = s.mass, float(np.min(s.radius))
    k = int(round(SAMPLE / s.dt))
    s.run(int(round(skip / s.dt)))
    series: dict[str, list[float]] = {}
    theta_prev = None
    fd: list[float] = []
    count = np.zeros(len(R_MIN))
    apex = 0.0
    t0 = time.perf_counter()
    for _ in range(int(round((duration - skip) / (k * s.dt)))):
        s.run(k)
        pos, vel = s.position, s.velocity
        for name, value in collective(pos, vel, mass, radius).items():
            series.setdefault(name, []).append(value)
        kernel = s.observe("collective_rotation")["omega_c"] if s.track_collective else None
        if kernel is not None:
            series.setdefault("kernel", []).append(kernel)
        theta = np.arctan2(pos[:, 1], pos[:, 0])
        if theta_prev is not None:
            d = np.angle(np.exp(1j * (theta - theta_prev)))  # the shortest turn, as an unwrapped dump gives
            fd.append(float(d.mean() / (k * s.dt)))
        theta_prev = theta
        r = np.hypot(pos[:, 0], pos[:, 1])
        count += np.array([np.sum(r < q * radius) for q in R_MIN])
        apex += np.sum(_at_apex(pos, radius))
    t_run = time.perf_counter() - t0
    # Every step over a short window, for the sampling test.
    per_step = []
    for _ in range(int(round(WINDOW / s.dt))):
        s.run(1)
        per_step.append(collective(s.position, s.velocity, mass, radius)["omega_c"])
    n = len(series["omega_c"])
    out = {key: np.asarray(v) for key, v in series.items()}
    out.update(fd=np.asarray(fd), per_step=np.asarray(per_step), near_axis=count / n, at_apex=np.float64(apex / n), dt=np.float64(s.dt),
               sample=np.float64(k * s.dt), t_build=np.float64(t_build), t_run=np.float64(t_run),
               gamma=np.float64(gamma), n_grains=np.int64(s.n))
    return out


def band_variance(x: np.ndarray, dt: float, f_max: float) -> float:
    """The part of Var x below ``f_max``: the Welch spectrum (1 s segments) integrated, with the
    one-sided normalisation of :func:`welch_psd` (eq. 2.1: int_0^inf S df = Var/(4 pi), SEED-NOTES 3)."""
    nper = min(int(round(1.0 / dt)), len(x) // 2)
    spec = welch_psd(x - x.mean(), dt, nperseg=nper)
    f, s_ = spec.f, spec.s
    total = np.trapezoid(s_, f)
    band = np.trapezoid(s_[f <= f_max], f[f <= f_max])
    return float(np.var(x) * band / total)


def fitted_q(x: np.ndarray, dt: float) -> tuple[float, float]:
    """The two Lorentzians' amplitudes q1 + q2 fitted (f <= 100 Hz, as table3_1.py) and the
    larger-tau component's q."""
    nper = min(int(round(1.0 / dt)), len(x) // 4)
    spec = welch_psd(x - x.mean(), dt, nperseg=nper)
    rep = fit_two_ou(spec.f[1:], spec.s[1:], raw_periodogram=False, f_max=100.0)
    q = [float(rep.params[p]) for p in ("q1", "q2")]
    return sum(q), q[1]


def report(d: dict[str, np.ndarray]) -> str:
    dt = float(d["sample"])
    gamma = float(d["gamma"])
    lines = [f"Gamma = {gamma:g}, N = {int(d['n_grains'])}, {len(d['omega_c'])} samples every {dt:g} s "
             f"(build {float(d['t_build']):.0f} s, run {float(d['t_run']):.0f} s of wall); thesis q1 + q2 = "
             f"{THESIS_Q.get(gamma, float('nan')):.3g} s^-2", "",
             "| series | Var [s^-2] | below 100 Hz | below 50 Hz |", "|---|---|---|---|"]
    names = ["omega_c", "fd", "rigid", *[f"omega_c_r{k:g}" for k in R_MIN], "omega_c_no_apex"]
    for name in (n for n in names if n in d):
        x = d[name]
        lines.append(f"| {name} | {np.var(x):.3g} | {band_variance(x, dt, 100.0):.3g} | {band_variance(x, dt, 50.0):.3g} |")
    ps = d["per_step"]
    k = int(round(dt / float(d["dt"])))
    boxcar = ps[: len(ps) // k * k].reshape(-1, k).mean(axis=1)
    lines += ["", f"per step over {WINDOW:g} s: Var = {np.var(ps):.3g}; its samples every {dt:g} s: "
              f"{np.var(ps[::k]):.3g}; its averages over {dt:g} s: {np.var(boxcar):.3g}",
              "grains nearer the axis than " + ", ".join(f"{q:g} R: {c:.1f}" for q, c in zip(R_MIN, d["near_axis"]))
              + (f"; in the apex (z < 3 R, r < 2.5 R): {float(d['at_apex']):.1f}" if "at_apex" in d else ""),
              ]
    quarters = {name: [float(np.var(c)) for c in np.array_split(d[name], 4)] for name in ("omega_c", "omega_c_r1")}
    lines.append("Var over the run's four quarters (max/min): " + "; ".join(
        f"{name} " + ", ".join(f"{v:.3g}" for v in q) + f" ({max(q) / min(q):.1f})" for name, q in quarters.items()))
    if "kernel" in d:
        lines.append(f"kernel's Omega_c against eq. 3.1 here: max |difference| = {np.max(np.abs(d['kernel'] - d['omega_c'])):.2g} s^-1")
    try:
        q_sum, q_slow = fitted_q(d["omega_c"], dt)
        lines.append(f"two-OU fit of Omega_c (f <= 100 Hz): q1 + q2 = {q_sum:.3g} s^-2 (larger-tau component {q_slow:.3g})")
    except Exception as exc:  # a fit that fails is reported, not hidden
        lines.append(f"two-OU fit failed: {exc}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gamma", type=float, nargs="+", default=[19.5])
    ap.add_argument("--duration", type=float, default=2.5, help="simulated seconds after the pour (default 2.5)")
    ap.add_argument("--skip", type=float, default=0.5, help="transient left out (s, default 0.5)")
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--grains", type=int, default=2600)
    ap.add_argument("--out", type=Path, default=Path("/tmp/omega_c"))
    ap.add_argument("--report-only", action="store_true", help="only reread the .npz files")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    for gamma in a.gamma:
        path = a.out / f"omega_c_G{gamma:g}.npz"
        if not a.report_only and not path.exists():
            np.savez(path, **run(gamma, a.duration, a.skip, a.seed, a.threads, a.grains))
        print(report(dict(np.load(path))), "\n", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

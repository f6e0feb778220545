"""``granrust analyze RUN.h5 --plots DIR``: standard figures and a text summary of a run.

Reads the run-file layout of the production driver: ``/observables/<name>/time`` and
``/observables/<name>/<field>`` (first axis = time), optional ``/frames/{time, tags,
position, velocity, omega}`` and root attributes ``scene``, ``resolved``, ``version``,
``seed`` (and ``axis_origin``). Every dataset is read lazily — block by block through
the analysis functions, or decimated for drawing — so a 10^8-sample run does not have
to fit in memory. Whatever observables the run recorded get their figures; missing
ones are skipped.
"""
from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import plots
from .angles import angular_positions
from .binning import binned_scatter
from .cage import cage_size_and_time, diffusing_fraction
from .correlation import covariance_c
from .drift import drift_velocity, friction_slopes
from .msd import log_lags, time_averaged_msd
from .regimes import classify_regimes, describe_regimes, diffusion_coefficient, local_slope
from .spectra import welch_psd, zero_frequency_limit

#: Largest lag of the report's MSDs, as a fraction of the series length.
MAX_LAG_FRACTION = 0.2
#: Points drawn per trajectory.
MAX_PLOT_POINTS = 20000


class _Columns:
    """Lazy view of the leading columns of the last axis of a dataset (e.g. x, y of
    ``/frames/position``), sliceable along axis 0 like a numpy array."""

    def __init__(self, ds: Any, ncols: int) -> None:
        self._ds = ds
        self._ncols = ncols
        self.shape = (*tuple(ds.shape[:-1]), ncols)

    def __getitem__(self, key: Any) -> np.ndarray:
        return np.asarray(self._ds[key])[..., : self._ncols]


def _sampling(time_ds: Any) -> tuple[float, bool]:
    """Mean sampling interval and whether the time axis is uniform (to 1e-6)."""
    n = int(time_ds.shape[0])
    if n < 2:
        return float("nan"), False
    t0, tn = float(time_ds[0]), float(time_ds[n - 1])
    dt = (tn - t0) / (n - 1)
    if not dt > 0:
        return dt, False
    step = 1 << 20
    prev = None
    for a in range(0, n, step):
        blk = np.asarray(time_ds[a : min(a + step, n)], dtype=np.float64)
        if prev is not None:
            blk = np.concatenate([[prev], blk])
        if blk.size > 1 and np.max(np.abs(np.diff(blk) - dt)) > 1e-6 * dt:
            return dt, False
        prev = blk[-1]
    return dt, True


def _decimated(ds: Any, max_points: int = MAX_PLOT_POINTS) -> np.ndarray:
    n = int(ds.shape[0])
    step = max(1, int(np.ceil(n / max_points)))
    return np.asarray(ds[::step], dtype=np.float64)


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def _series_analysis(
    name: str, group: Any, angle_key: str, vel_key: str, out: Path, unit: str, lines: list[str]
) -> dict[str, Any]:
    """MSD, local slope, regimes, D, PSD of one (angle, angular velocity) pair."""
    time_ds, angle, vel = group["time"], group[angle_key], group[vel_key]
    n = int(time_ds.shape[0])
    dt, uniform = _sampling(time_ds)
    lines.append(f"[{name}] {n} samples, dt = {_fmt(dt)} s, T = {_fmt(n * dt)} s")
    result: dict[str, Any] = {}
    if not uniform:
        lines.append("  time axis is not uniform: MSD and spectrum skipped")
        return result
    stats = drift_velocity(vel, n_batches=min(10, n)) if n >= 2 else None
    if stats is not None:
        lines.append(
            f"  <{vel_key}> = {_fmt(stats.mean[0])} ± {_fmt(stats.mean_error[0])} {unit}/s, "
            f"var({vel_key}) = {_fmt(stats.variance[0])} ({unit}/s)²"
        )
    t_plot = _decimated(time_ds)
    plots.plot_trajectories(
        t_plot, {angle_key: _decimated(angle)}, ylabel=f"{angle_key} [{unit}]",
        path=out / f"{name}_trajectory.png", title=f"{name}: {angle_key}(t)",
    )
    if n < 16:
        lines.append("  too short for MSD and spectrum (< 16 samples)")
        return result
    max_lag = max(2, int(MAX_LAG_FRACTION * n))
    curve = time_averaged_msd(angle, dt, log_lags(max_lag, 10))
    slope = local_slope(curve.t, curve.msd)
    regimes = classify_regimes(slope)
    d_msd = diffusion_coefficient(curve.t, curve.msd)
    spec = welch_psd(vel, dt)
    s0, f_hi = zero_frequency_limit(spec)
    lines.append(f"  MSD regimes: {describe_regimes(regimes)}")
    lines.append(
        f"  D (MSD slope over the last decade, t <= {_fmt(curve.t[-1])} s) = {_fmt(d_msd)} {unit}²/s; "
        f"π S(f->0) (f <= {_fmt(f_hi)} Hz) = {_fmt(np.pi * float(s0))} {unit}²/s"
    )
    plots.plot_msd({name: (curve.t, curve.msd)}, unit=unit, path=out / f"{name}_msd.png",
                   title=f"{name}: MSD of {angle_key}")
    plots.plot_local_slope({name: (slope.t, slope.alpha)}, path=out / f"{name}_local_slope.png",
                           title=f"{name}: local slope")
    plots.plot_psd({name: (spec.f, spec.s)}, unit=unit, path=out / f"{name}_psd.png",
                   title=f"{name}: spectrum of {vel_key} (Welch, {spec.segments} segments)")
    result.update(curve=curve, spec=spec, dt=dt, n=n)
    return result


def _covariance_line(obs: Any, out: Path, lines: list[str]) -> None:
    vane, coll = obs["vane"], obs["collective_rotation"]
    tv, tc = vane["time"], coll["time"]
    same = tv.shape == tc.shape and tv.shape[0] > 1 and np.isclose(float(tv[0]), float(tc[0])) and np.isclose(
        float(tv[tv.shape[0] - 1]), float(tc[tc.shape[0] - 1])
    )
    if not same:
        lines.append("[vane vs collective_rotation] different time axes: C(θ, Θ_c) skipped")
        return
    c = covariance_c(vane["theta"], coll["theta_c"])
    c_w = covariance_c(vane["omega"], coll["omega_c"])
    lines.append(f"[vane vs collective_rotation] C(θ, Θ_c) = {c:.4f} (eq. 3.3); C(ω, Ω_c) = {c_w:.4f}")
    plots.plot_angle_scatter(_decimated(vane["theta"]), _decimated(coll["theta_c"]), covariance=c,
                             path=out / "theta_vs_theta_c.png", title="vane angle vs collective angle")


def _simple_series(name: str, group: Any, fields: Sequence[str], ylabel: str, out: Path, lines: list[str]) -> None:
    present = [f for f in fields if f in group]
    if not present or "time" not in group:
        return
    parts = []
    for f in present:
        ds = group[f]
        if len(ds.shape) == 1 and ds.shape[0] >= 2:
            st = drift_velocity(ds, n_batches=min(10, int(ds.shape[0])))
            parts.append(f"<{f}> = {_fmt(st.mean[0])} (std {_fmt(np.sqrt(st.variance[0]))})")
    if parts:
        lines.append(f"[{name}] " + ", ".join(parts))
    data = {f: _decimated(group[f]) for f in present if len(group[f].shape) == 1}
    if data:
        plots.plot_trajectories(_decimated(group["time"]), data, ylabel=ylabel,
                                path=out / f"{name}.png", title=name)


def _center_of_mass(obs: Any, out: Path, lines: list[str]) -> None:
    com = obs["center_of_mass"]
    if "velocity" in com and com["velocity"].shape[0] >= 2:
        st = drift_velocity(com["velocity"], n_batches=min(10, int(com["velocity"].shape[0])))
        lines.append(
            "[center_of_mass] drift <V> = ("
            + ", ".join(f"{_fmt(m)} ± {_fmt(e)}" for m, e in zip(st.mean, st.mean_error))
            + ") m/s; σ²(V) = (" + ", ".join(_fmt(v) for v in st.variance) + ") m²/s² (fig. 5.2b)"
        )
    if "position" in com:
        pos = _decimated(com["position"])
        t = _decimated(com["time"])
        plots.plot_trajectories(t, {"X": pos[:, 0], "Y": pos[:, 1], "Z": pos[:, 2]},
                                ylabel="centre of mass [m]", path=out / "center_of_mass.png",
                                title="centre-of-mass position")
        plots.plot_xy_trajectories(pos, path=out / "center_of_mass_xy.png", title="centre of mass, xy plane")


def _friction(obs: Any, out: Path, lines: list[str]) -> None:
    wf, com = obs["wall_force"], obs["center_of_mass"]
    if "tangential" not in wf or "velocity" not in com:
        return
    if wf["time"].shape != com["time"].shape:
        lines.append("[wall_force] time axis differs from center_of_mass: γ± skipped")
        return
    v = _Columns(com["velocity"], 1)
    f = _Columns(wf["tangential"], 1)

    class _Flat:
        def __init__(self, src: _Columns) -> None:
            self._src, self.shape = src, (src.shape[0],)

        def __getitem__(self, key: Any) -> np.ndarray:
            return self._src[key][..., 0]

    vx, fx = _Flat(v), _Flat(f)
    try:
        sl = friction_slopes(vx, fx)
    except ValueError as err:
        lines.append(f"[wall_force] γ± undefined: {err}")
        return
    lines.append(
        f"[wall_force] friction slopes against V_x^CM (bottom-layer velocity is not recorded): "
        f"γ+ = {_fmt(sl.gamma_plus)}, γ- = {_fmt(sl.gamma_minus)} N s/m (fig. 5.5)"
    )
    b = binned_scatter(vx, fx, bins=30)
    plots.plot_binned_scatter(b, slopes=sl, xlabel="centre-of-mass velocity V_x [m s⁻¹]",
                              ylabel="wall tangential force F_x [N]", path=out / "force_vs_velocity.png",
                              title="tangential wall force vs velocity")


def _frames(h5: Any, obs: Any, out: Path, lines: list[str], origin: tuple[float, float]) -> None:
    fr = h5["frames"]
    if "position" not in fr or "time" not in fr:
        return
    pos = fr["position"]
    n_f, n_sub = int(pos.shape[0]), int(pos.shape[1])
    dt, uniform = _sampling(fr["time"])
    lines.append(f"[frames] {n_f} frames of {n_sub} grains, every {_fmt(dt)} s")
    if n_f < 3 or not uniform:
        lines.append("  too few or non-uniform frames: single-grain analysis skipped")
        return
    theta = angular_positions(pos, origin)
    theta_c = (theta - theta[0]).mean(axis=1)  # = collective_angle_from_frames(pos, origin)
    shown = min(n_sub, 30)
    t_frames = np.asarray(fr["time"], dtype=np.float64)
    plots.plot_trajectories(t_frames, {"θ_i (grains)": theta[:, :shown] - theta[0, :shown], "Θ_c (frames)": theta_c},
                            ylabel="angle about the axis [rad]", path=out / "frames_angles.png",
                            title="single-grain angles (eq. 3.1b)")
    plots.plot_xy_trajectories(_decimated(_Columns(pos, 2))[:, : min(n_sub, 6)], path=out / "frames_xy.png",
                               title="grain trajectories, xy plane")
    if "collective_rotation" in obs and "theta_c" in obs["collective_rotation"]:
        cr = obs["collective_rotation"]
        dtc, uni = _sampling(cr["time"])
        if uni:
            idx = np.rint((t_frames - float(cr["time"][0])) / dtc).astype(np.int64)
            ok = (idx >= 0) & (idx < cr["time"].shape[0])
            if np.count_nonzero(ok) >= 2:
                rec = np.array([float(cr["theta_c"][int(i)]) for i in idx[ok]])
                rec = rec - rec[0]
                diff = float(np.max(np.abs(theta_c[ok] - rec)))
                lines.append(
                    f"  Θ_c from frames vs recorded theta_c: max |Δ| = {_fmt(diff)} rad "
                    f"(exact only when the frames hold every grain)"
                )
    if n_f < 16:
        return
    max_lag = max(2, int(MAX_LAG_FRACTION * n_f))
    lags = log_lags(max_lag, 10)
    single = time_averaged_msd(theta[..., None], dt, lags, per_particle=True)
    coll = time_averaged_msd(theta_c, dt, lags)
    series = {f"grain {j}": (single.t, single.msd[:, j]) for j in range(min(n_sub, 10))}
    series["Θ_c (frames)"] = (coll.t, coll.msd)
    plots.plot_msd(series, unit="rad", path=out / "frames_angular_msd.png",
                   title="single-grain and collective angular MSD (fig. 3.6)")
    if n_f >= 100:
        try:
            frac = diffusing_fraction(theta, dt)
            lines.append(
                f"  diffusing grains: {frac.fraction:.3f} of {n_sub} (late-time MSD exponent in "
                f"{frac.band[0]}–{frac.band[1]} over {_fmt(frac.t_range[0])}–{_fmt(frac.t_range[1])} s)"
            )
        except ValueError as err:
            lines.append(f"  diffusing fraction undefined: {err}")
    xy = time_averaged_msd(_Columns(pos, 2), dt, lags)
    plots.plot_msd({"grains, xy plane": (xy.t, xy.msd)}, unit="m", path=out / "frames_xy_msd.png",
                   title="single-grain MSD in the xy plane (sec. 6.3)")
    try:
        cage = cage_size_and_time(xy.t, xy.msd)
        verdict = "" if cage.caged else " (no flat plateau: not a cage)"
        lines.append(
            f"  cage (xy MSD, sec. 6.3): S_c = {_fmt(cage.size)} m, τ_c = {_fmt(cage.time)} s, "
            f"plateau at t = {_fmt(cage.plateau_time)} s with slope {cage.plateau_slope:.2f}{verdict}"
        )
    except ValueError as err:
        lines.append(f"  cage not determined: {err}")


def analyze_file(path: str | os.PathLike[str], plots_dir: str | os.PathLike[str]) -> str:
    """Analyse a run file: write the standard PNG figures into ``plots_dir`` (created if
    needed) and return a short text summary (also written to ``plots_dir/summary.txt``).

    Summary: per angle series (vane θ/ω, collective Θ_c/Ω_c) the velocity mean and
    variance, MSD regimes from the local slope, the diffusion coefficient from the MSD
    and from π S(f->0); C(θ, Θ_c) of eq. 3.3 when both are recorded; centre-of-mass
    drift and variance; means of the scalar observables; γ± of the wall force; from
    frames the diffusing fraction, the cage size/time and a check of Θ_c.
    """
    from ..runfile import reading

    out = Path(plots_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines: list[str] = []
    # opens a killed writer's file too, and names a truncated or damaged one (runfile.py)
    with reading(path) as h5:
        attrs = h5.attrs
        version = attrs.get("version", "?")
        seed = attrs.get("seed", "?")
        lines.append(f"granrust run {os.fspath(path)} (version {_as_text(version)}, seed {_as_text(seed)})")
        origin = tuple(float(v) for v in np.asarray(attrs["axis_origin"]).ravel()[:2]) if "axis_origin" in attrs else (0.0, 0.0)
        obs = h5["observables"] if "observables" in h5 else {}
        if "vane" in obs:
            _series_analysis("vane", obs["vane"], "theta", "omega", out, "rad", lines)
        if "collective_rotation" in obs:
            _series_analysis("collective_rotation", obs["collective_rotation"], "theta_c", "omega_c", out, "rad", lines)
        if "vane" in obs and "collective_rotation" in obs:
            _covariance_line(obs, out, lines)
        if "angular_momentum" in obs:
            _angular_momentum(obs["angular_momentum"], out, lines)
        if "center_of_mass" in obs:
            _center_of_mass(obs, out, lines)
        if "kinetic_energy" in obs:
            _simple_series("kinetic_energy", obs["kinetic_energy"], ("translational", "rotational"),
                           "kinetic energy [J]", out, lines)
        if "coordination" in obs:
            _simple_series("coordination", obs["coordination"], ("z",), "coordination number Z [1]", out, lines)
        if "energy_balance" in obs:
            _simple_series("energy_balance", obs["energy_balance"],
                           ("drive_work", "dissipated", "kinetic", "potential", "elastic", "residual"),
                           "energy [J]", out, lines)
        if "lid" in obs:
            _simple_series("lid", obs["lid"], ("z", "vz"), "lid z [m], v_z [m s⁻¹]", out, lines)
        if "wall_force" in obs and "center_of_mass" in obs:
            _friction(obs, out, lines)
        if "frames" in h5:
            _frames(h5, obs, out, lines, origin)
    if len(lines) == 1:
        lines.append("no observables or frames recorded")
    text = "\n".join(lines) + "\n"
    (out / "summary.txt").write_text(text, encoding="utf-8")
    return text


def _angular_momentum(group: Any, out: Path, lines: list[str]) -> None:
    dt, uniform = _sampling(group["time"])
    present = [f for f in ("m_ax", "m_rot") if f in group]
    parts = []
    series = {}
    for f in present:
        ds = group[f]
        if ds.shape[0] >= 2:
            st = drift_velocity(ds, n_batches=min(10, int(ds.shape[0])))
            parts.append(f"<{f}> = {_fmt(st.mean[0])}, var = {_fmt(st.variance[0])} (kg m²/s)²")
        if uniform and ds.shape[0] >= 16:
            spec = welch_psd(ds, dt)
            series[f] = (spec.f, spec.s)
    if parts:
        lines.append("[angular_momentum] " + "; ".join(parts))
    if series:
        plots.plot_psd(series, reference_slope=-2.0, ylabel="S(f) [(kg m² s⁻¹)² s]",
                       path=out / "angular_momentum_psd.png", title="angular momentum spectra (fig. 3.7)")


def _as_text(value: Any) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return str(value)


def configure_parser(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``analyze`` arguments (``RUN.h5``, ``--plots DIR``) to a (sub)parser."""
    parser.add_argument("run", metavar="RUN.h5", help="run file written by `granrust run`")
    parser.add_argument("--plots", metavar="DIR", default=None,
                        help="directory for the PNG figures and summary.txt (default: RUN_plots next to the run)")
    return parser


def run_from_args(args: argparse.Namespace) -> int:
    """Execute a parsed ``analyze`` command: print the summary, return the exit code."""
    run = Path(args.run)
    if not run.is_file():
        raise SystemExit(f"granrust analyze: no such run file: {run}")
    plots_dir = Path(args.plots) if args.plots else run.with_name(run.stem + "_plots")
    print(analyze_file(run, plots_dir), end="")
    return 0


def main_analyze(argv: Sequence[str] | None = None) -> int:
    """``granrust analyze RUN.h5 --plots DIR`` as a stand-alone entry point."""
    parser = configure_parser(argparse.ArgumentParser(prog="granrust analyze", description=__doc__.splitlines()[0]))
    return run_from_args(parser.parse_args(argv))

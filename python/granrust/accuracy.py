"""Error against cost for a scene: ``granrust accuracy``.

The scene is built once (its pour or lattice fill included); the same window of it is
then run from that state, or from a run file's last checkpoint (the grains, contact
histories, bodies and drive where the run had them, :meth:`granrust.System.start_from`),
on a ladder of time steps (fractions of the Rayleigh time, eq.
2.6; never above the stability bound), with granrust's rules and optionally with LAMMPS'.
For each rung the report gives

- the wall time and particle-steps per second;
- the energy-balance residual over the window, relative to the energy that went through
  the system (the run's own error estimate, second order in dt);
- window means of the scene's observables (mean translational kinetic energy, bed height,
  coordination, the variance of the collective rotation Omega_c of eq. 3.1, and the vane's
  spin variance when there is a vane), their relative difference from the finest rung of
  the same rules with the observed order, and each mean's block standard error (the runs
  are chaotic: a difference below it is noise, not step error);
- the restitution coefficient and contact time of a head-on impact of each of the scene's
  contact types (grain pairs of each species pair, grain against each wall) at the largest
  speed seen in the window, against a reference the package computes itself (scipy's
  ``solve_ivp`` at rtol 1e-12 on the same force law).

:func:`cheapest` picks the fastest rung whose errors all meet a tolerance.
"""
from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from granrust import scenefile
from granrust.errors import RunFileError, SceneError
from granrust.restitution import impact_reference  # the ODE reference of the impacts, used here and by callers
from granrust.system import ContactParams, PlaneWall, System

#: The default ladder, in units of the Rayleigh time.
FRACTIONS = (0.4, 0.2, 0.1, 0.05, 0.025)
#: Blocks of the window whose means give the statistical error of each observable.
BLOCKS = 4


@dataclass(frozen=True)
class Rung:
    """One time step of the ladder with one convention."""

    convention: str
    fraction: float
    dt: float
    steps: int
    wall_seconds: float
    particle_steps_per_s: float
    residual: float
    means: dict[str, float]
    noise: dict[str, float]
    max_speed: float


@dataclass(frozen=True)
class Impact:
    """A head-on impact of one contact type at one time step: errors against the ODE."""

    contact: str
    convention: str
    fraction: float
    speed: float
    restitution: float
    restitution_error: float
    contact_time_error: float


@dataclass
class AccuracyReport:
    scene: str
    n_grains: int
    rayleigh_time: float
    stable_fraction: float
    window: float
    start_time: float = 0.0
    rungs: list[Rung] = field(default_factory=list)
    impacts: list[Impact] = field(default_factory=list)

    def conventions(self) -> list[str]:
        return list(dict.fromkeys(r.convention for r in self.rungs))

    def ladder(self, convention: str) -> list[Rung]:
        """The rungs of one convention, coarsest first."""
        return sorted((r for r in self.rungs if r.convention == convention), key=lambda r: -r.fraction)

    def errors(self, rung: Rung) -> dict[str, float]:
        """Relative differences of the rung's means from the finest rung of its rules, the
        energy residual, and its impacts' restitution and contact-time errors."""
        finest = self.ladder(rung.convention)[-1]
        out = {}
        if rung is not finest:
            for name, value in rung.means.items():
                ref = finest.means[name]
                out[name] = abs(value - ref) / abs(ref) if ref else abs(value)
        out["energy_residual"] = rung.residual
        for imp in self.impacts:
            if imp.convention == rung.convention and imp.fraction == rung.fraction:
                out[f"e ({imp.contact})"] = abs(imp.restitution_error)
                out[f"t_c ({imp.contact})"] = abs(imp.contact_time_error)
        return out

    def significant_errors(self, rung: Rung) -> dict[str, float]:
        """:meth:`errors` with each observable's difference counted only beyond three times
        the combined block error of the two means (below it, it is noise, not step error;
        the blocks of a chaotic run are correlated, so their error is an underestimate)."""
        finest = self.ladder(rung.convention)[-1]
        out = self.errors(rung)
        for name in rung.means:
            if name in out and finest.means[name]:
                noise = math.hypot(rung.noise[name], finest.noise[name]) / abs(finest.means[name])
                out[name] = max(out[name] - 3.0 * noise, 0.0)
        return out

    def orders(self, convention: str, name: str) -> list[float]:
        """Observed orders of the differences from the finest rung between successive rungs."""
        ladder = self.ladder(convention)[:-1]
        errs = [self.errors(r).get(name, math.nan) for r in ladder]
        return [math.log(a / b) / math.log(r.fraction / s.fraction) if a > 0 and b > 0 else math.nan
                for a, b, r, s in zip(errs, errs[1:], ladder, ladder[1:])]

    def table(self) -> str:
        lines = [f"accuracy of {self.scene}: {self.n_grains} grains, t_ray = {self.rayleigh_time:.4e} s, "
                 f"stability bound {self.stable_fraction:.3f} t_ray, window {self.window:g} s"
                 + (f" from t = {self.start_time:g} s" if self.start_time else "")]
        for conv in self.conventions():
            ladder = self.ladder(conv)
            names = list(self.errors(ladder[0]))
            lines.append(f"\nconvention {conv!r} (differences from the finest rung, {ladder[-1].fraction:g} t_ray):")
            width = max(len(n) for n in names) + 1
            lines.append(f"{'dt/t_ray':>9s} {'wall s':>8s} {'p-steps/s':>10s} " + " ".join(f"{n:>{width}s}" for n in names))
            for r in ladder:
                e = self.errors(r)
                cells = " ".join(f"{e[n]:{width}.2e}" if n in e else f"{'-':>{width}s}" for n in names)
                lines.append(f"{r.fraction:9.4g} {r.wall_seconds:8.2f} {r.particle_steps_per_s:10.3e} {cells}")
            noise = " ".join(f"{name}: {ladder[-1].noise[name] / abs(ladder[-1].means[name]) if ladder[-1].means[name] else 0:.1e}"
                             for name in ladder[-1].means)
            lines.append(f"  statistical error of the finest rung's means (relative): {noise}")
            for name in ladder[0].means:
                orders = ", ".join(f"{o:.2f}" for o in self.orders(conv, name))
                lines.append(f"  observed order of {name}: {orders}")
        return "\n".join(lines)

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self), indent=1)

    def write_csv(self, path: str | Path) -> None:
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["convention", "dt_fraction", "dt", "steps", "wall_seconds", "particle_steps_per_s", "quantity",
                        "value", "error"])
            for r in self.rungs:
                errors = self.errors(r)
                for name, value in r.means.items():
                    w.writerow([r.convention, r.fraction, r.dt, r.steps, r.wall_seconds, r.particle_steps_per_s, name,
                                value, errors.get(name, "")])
                for name in errors:
                    if name not in r.means:
                        w.writerow([r.convention, r.fraction, r.dt, r.steps, r.wall_seconds, r.particle_steps_per_s,
                                    name, "", errors[name]])

    def plot(self, path: str | Path) -> None:
        """Log-log error against wall time, one panel per convention."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        convs = self.conventions()
        fig, axes = plt.subplots(1, len(convs), figsize=(6 * len(convs), 4.5), squeeze=False, sharey=True)
        for ax, conv in zip(axes[0], convs):
            ladder = self.ladder(conv)
            for name in self.errors(ladder[0]):
                pts = [(r.wall_seconds, self.errors(r)[name]) for r in ladder if self.errors(r).get(name, 0) > 0]
                if pts:
                    t, e = zip(*pts)
                    ax.loglog(t, e, "o-", label=name)
            ax.set_xlabel("wall time of the window (s)")
            ax.set_title(f"{self.scene}: {conv} rules")
            ax.grid(True, which="both", alpha=0.3)
        axes[0][0].set_ylabel("error (relative)")
        axes[0][-1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)


def cheapest(report: AccuracyReport, tol: float, convention: str = "granrust") -> Rung | None:
    """The fastest rung of ``convention`` all of whose errors (finest rung excluded, it is
    the reference; observables beyond their noise, :meth:`AccuracyReport.significant_errors`)
    are at most ``tol``; None if none is."""
    candidates = [r for r in report.ladder(convention)[:-1] if max(report.significant_errors(r).values()) <= tol]
    return min(candidates, key=lambda r: r.wall_seconds, default=None)


def accuracy(scene: Any, *, fractions: Sequence[float] = FRACTIONS, warmup: float = 0.05, window: float = 0.1,
             conventions: Sequence[str] = ("granrust",), overrides: dict | None = None,
             threads: int | None = None, sample_every: float = 1e-3) -> AccuracyReport:
    """Run the ladder on a scene (a scene file, TOML text or a :class:`scenefile.Scene`),
    from its built state, or on the scene of a run file (``.h5``) from its last checkpoint."""
    start = _run_file_start(scene) if _is_run_file(scene) else None
    if start is not None:
        if overrides:
            raise SceneError(f"{scene}: a run file's scene is rerun as it ran; overrides {sorted(overrides)} "
                             "would change the system its checkpoint belongs to")
        loaded, state, t0 = start
    else:
        loaded = scene if isinstance(scene, scenefile.Scene) else scenefile.load(scene, overrides=overrides)
        state, t0 = None, 0.0
    built = scenefile.build(loaded, threads=threads)
    base: System = built.system
    t_ray = loaded.resolved["simulation"]["rayleigh_time"]
    name = Path(scene).name if start is not None else Path(loaded.source).name if loaded.source else "scene"
    report = AccuracyReport(name, base.n, t_ray, base.stable_dt / t_ray, window, start_time=t0)
    for conv in conventions:
        for fraction in sorted(fractions, reverse=True):
            system = _rung_system(base, fraction * t_ray, conv)
            if system is None:
                continue
            if state is not None:
                system.start_from(state, t0)
            report.rungs.append(_run_rung(system, conv, fraction, warmup, window, sample_every))
    if not report.rungs:
        raise SceneError(f"no rung of {sorted(fractions)} t_ray is below the stability bound "
                         f"{report.stable_fraction:.3f} t_ray")
    speed = max(r.max_speed for r in report.rungs)
    for kind, params, reff, meff in _contact_types(base):
        for r in report.rungs:
            e, tc = impact(params, reff, meff, speed, r.dt, r.convention)
            e_ref, tc_ref = impact_reference(params, reff, meff, speed)
            report.impacts.append(Impact(kind, r.convention, r.fraction, speed, e, e - e_ref, tc / tc_ref - 1))
    return report


def _is_run_file(source: Any) -> bool:
    return isinstance(source, (str, Path)) and str(source).endswith(".h5")


def _run_file_start(path: str | Path) -> tuple[scenefile.Scene, dict, float]:
    """The scene of a run file, its last checkpoint's kernel state and the time of it."""
    from granrust import runfile

    ckpt = runfile.read_checkpoint(runfile.checkpoint_path(path))
    if ckpt is None:
        raise RunFileError(f"run file {path}: no checkpoint to start the ladder from "
                           f"({runfile.checkpoint_path(path)} does not exist)")
    scene = scenefile.Scene.from_resolved(ckpt.scene, json.loads(ckpt.resolved), source=str(path))
    return scene, ckpt.state, ckpt.step * scene.dt


def _rung_system(base: System, dt: float, convention: str) -> System | None:
    """The built scene, from its initial state, with step ``dt`` and ``convention`` and
    the energy balance and the collective rotation tracked (the kernel's trackers leave
    the trajectory as it is); None above the stability bound."""
    try:
        return dataclasses.replace(base, dt=dt, convention=convention, edge_correction=None, track_energy=True,
                                   track_collective=True)
    except SceneError as exc:
        if "stability bound" in str(exc):
            return None
        raise


def _run_rung(s: System, convention: str, fraction: float, warmup: float, window: float, sample_every: float) -> Rung:
    dt = s.resolved_dt
    sample = max(int(round(sample_every / dt)), 1)
    n_samples = max(int(round(window / (sample * dt))), BLOCKS)
    start = time.perf_counter()
    s.run(int(round(warmup / dt)))
    eb0 = s.observe("energy_balance")
    z0 = s.position[:, 2].min()
    series: dict[str, list[float]] = {"kinetic_energy": [], "bed_height": [], "coordination": []}
    omega_c, vane, max_speed = [], [], 0.0
    for _ in range(n_samples):
        s.run(sample)
        v = s.velocity
        series["kinetic_energy"].append(float(s.kinetic_energy()[0]))
        series["bed_height"].append(float(s.position[:, 2].mean() - z0))
        series["coordination"].append(2.0 * s.contact_count() / s.n)
        omega_c.append(float(s.observe("collective_rotation")["omega_c"]))
        if s.bodies:
            vane.append(float(s.observe("vane")["omega"]))
        max_speed = max(max_speed, float(np.linalg.norm(v, axis=1).max()))
    seconds = time.perf_counter() - start
    eb = s.observe("energy_balance")
    through = abs(eb["drive_work"] - eb0["drive_work"]) + abs(eb["dissipated"] - eb0["dissipated"])
    residual = abs(eb["residual"] - eb0["residual"]) / through if through > 0 else 0.0
    steps = int(round(warmup / dt)) + n_samples * sample
    means, noise = {}, {}
    for name, values in series.items():
        means[name], noise[name] = _mean_and_error(np.array(values))
    for name, values in (("omega_c_variance", omega_c), ("vane_spin_variance", vane)):
        if values:
            blocks = [np.var(b) for b in np.array_split(np.array(values), BLOCKS)]
            means[name], noise[name] = float(np.var(values)), float(np.std(blocks, ddof=1) / math.sqrt(BLOCKS))
    return Rung(convention, fraction, dt, steps, seconds, s.n * steps / seconds, residual, means, noise, max_speed)


def _mean_and_error(values: np.ndarray) -> tuple[float, float]:
    blocks = [b.mean() for b in np.array_split(values, BLOCKS)]
    return float(values.mean()), float(np.std(blocks, ddof=1) / math.sqrt(BLOCKS))


def _contact_types(s: System) -> list[tuple[str, ContactParams, float, float]]:
    """(name, parameters, Reff, meff) of each contact type of the scene: grain pairs of its
    first species (the smallest grain), and a grain against each wall."""
    r, m = float(s.radius.min()), float(s.mass[np.argmin(s.radius)])
    contacts = s.contacts if isinstance(s.contacts, ContactParams) else next(iter(dict(s.contacts).values()))
    types = [("grains", contacts, r / 2, m / 2)]
    seen = set()
    for k, wall in enumerate(s.walls):
        if wall.params.row() not in seen:
            seen.add(wall.params.row())
            types.append((f"wall {k}", wall.params, r, m))
    return types


def impact(params: ContactParams, reff: float, meff: float, speed: float, dt: float, convention: str) -> tuple[float, float]:
    """Restitution coefficient and contact time of a head-on impact at ``speed`` run by the
    kernel: a grain of radius ``reff`` and mass ``meff`` hitting a plane wall with the
    contact's parameters (the relative motion of a pair with that reduced mass and radius)."""
    radius = reff
    density = meff / (4.0 / 3.0 * math.pi * radius**3)
    gap = 0.5 * speed * dt
    s = System(np.array([[0.0, 0.0, radius + gap]]), radius, densities=density, velocities=np.array([[0.0, 0.0, -speed]]),
               contacts=dataclasses.replace(params, mu=0.0, kt=0.0, gamma_t=0.0), gravity=(0.0, 0.0, 0.0),
               walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=dataclasses.replace(params, mu=0.0, kt=0.0, gamma_t=0.0))],
               domain=((-1.0, -1.0, -radius), (1.0, 1.0, 1.0)), dt=dt, convention=convention, threads=1)
    entered = left = None
    z_prev, t_prev = radius + gap, 0.0
    for _ in range(10**6):
        s.run(1)
        z, t = float(s.position[0, 2]), s.time
        if entered is None and z < radius:
            entered = t_prev + (z_prev - radius) / (z_prev - z) * (t - t_prev)
        if entered is not None and z >= radius:
            left = t_prev + (radius - z_prev) / (z - z_prev) * (t - t_prev)
            break
        z_prev, t_prev = z, t
    if left is None:
        raise SceneError(f"the impact at {speed:g} m/s did not end")
    # The force of the step after the release (the edge correction's) acts over that step's
    # last half kick and the next step's first.
    s.run(2)
    return float(s.velocity[0, 2]) / speed, left - entered

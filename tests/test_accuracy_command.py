"""`granrust accuracy`: the ladder of time steps on a scene, its error measures and outputs."""
from __future__ import annotations

import functools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.special import beta

from granrust import accuracy
from granrust.scenes import TABLE_A1

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FRACTIONS = (0.2, 0.1, 0.05)


@functools.lru_cache(maxsize=None)
def box_report() -> accuracy.AccuracyReport:
    """The vibrated box example, cut to 120 grains and a 20 ms window, both rules."""
    return accuracy.accuracy(EXAMPLES / "box.toml", fractions=FRACTIONS, warmup=0.01, window=0.02,
                             conventions=("granrust", "lammps"), overrides={"grains.count": 120})


def test_reference_impact_is_the_analytic_hertz_impact():
    """Undamped: e = 1 and t_c = 2 (delta_max / v) int_0^1 (1 - x^(5/2))^(-1/2) dx with
    delta_max = (5 m v^2 / (4 kn sqrt(R)))^(2/5) (energy conservation of the Hertz law)."""
    p = TABLE_A1.wall
    undamped = type(p)(kn=p.kn)
    m, r, v = 2.68e-4, 2e-3, 0.7
    e, t_c = accuracy.impact_reference(undamped, r, m, v)
    delta_max = (5 * m * v**2 / (4 * p.kn * math.sqrt(r))) ** 0.4
    exact = 2 * delta_max / v * beta(0.4, 0.5) / 2.5
    assert abs(e - 1) < 1e-10
    assert abs(t_c / exact - 1) < 1e-9
    damped_e, _ = accuracy.impact_reference(p, r, m, v)
    assert 0.3 < damped_e < 0.95


def test_kernel_impacts_converge_to_the_reference_at_second_order():
    p = TABLE_A1.wall
    m, r, v = 2.68e-4, 2e-3, 1.0
    e_ref, tc_ref = accuracy.impact_reference(p, r, m, v)
    t_ray = 6.7467e-5
    errors = []
    for fraction in (0.2, 0.1, 0.05):
        e, t_c = accuracy.impact(p, r, m, v, fraction * t_ray, "granrust")
        errors.append((abs(e - e_ref), abs(t_c / tc_ref - 1)))
    print("\nwall impact at 1 m/s: |e - e_ref|, |t_c/t_ref - 1| at 0.2, 0.1, 0.05 t_ray: "
          + "; ".join(f"{a:.1e}, {b:.1e}" for a, b in errors))
    errors = np.array(errors)
    assert np.all(errors[:-1] / errors[1:] > 3.0)    # second order: 4x per halving


def test_ladder_reports_every_rung_with_second_order_residual():
    report = box_report()
    assert report.conventions() == ["granrust", "lammps"]
    for conv in report.conventions():
        ladder = report.ladder(conv)
        assert [r.fraction for r in ladder] == list(FRACTIONS)
        assert all(r.particle_steps_per_s > 0 and r.steps > 0 for r in ladder)
        residuals = [r.residual for r in ladder]
        print(f"\n{conv}: residual {', '.join(f'{x:.1e}' for x in residuals)}")
        assert residuals[0] / residuals[-1] > 8.0
        coarse = report.errors(ladder[0])
        assert {"kinetic_energy", "bed_height", "coordination", "energy_residual", "e (grains)", "t_c (wall 0)"} <= set(coarse)
        assert "kinetic_energy" not in report.errors(ladder[-1])  # the finest rung is the reference
    assert report.impacts and all(i.speed > 0 for i in report.impacts)


def test_cheapest_meets_the_tolerance():
    report = box_report()
    loose = accuracy.cheapest(report, 1.0)
    assert loose is not None and loose.fraction == FRACTIONS[0]
    assert accuracy.cheapest(report, 1e-12) is None
    best = accuracy.cheapest(report, 1e-2)
    if best is not None:
        assert max(report.significant_errors(best).values()) <= 1e-2


def test_command_writes_table_csv_json_and_plot(tmp_path):
    out = tmp_path / "acc"
    proc = subprocess.run([sys.executable, "-m", "granrust.cli", "accuracy", str(EXAMPLES / "box.toml"), "--out", str(out),
                           "--grains", "60", "--fractions", "0.2,0.1", "--warmup", "0.005", "--window", "0.01",
                           "--tol", "0.5"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "cheapest granrust rung meeting 0.5" in proc.stdout
    assert (out / "accuracy.png").stat().st_size > 1000
    data = json.loads((out / "accuracy.json").read_text())
    assert len(data["rungs"]) == 2
    assert (out / "accuracy.csv").read_text().startswith("convention,dt_fraction")
    assert "energy_residual" in (out / "accuracy.txt").read_text()


def test_the_ladder_starts_from_a_run_files_checkpoint(tmp_path):
    """From RUN.h5 the rungs start where the run's checkpoint stands: its time, its grains and
    contacts (a 0.02-s run of 120 grains of the box, checkpointed at its end), not the built
    scene's start."""
    from granrust import driver, runfile, scenefile

    scene = scenefile.load(EXAMPLES / "box.toml", overrides={"grains.count": 120, "simulation.duration": 0.02})
    run = tmp_path / "box.h5"
    assert driver.execute(scene, run, quiet=True).status == "complete"
    ckpt = runfile.read_checkpoint(runfile.checkpoint_path(run))
    t0 = ckpt.step * scene.dt
    report = accuracy.accuracy(run, fractions=(0.2, 0.1), warmup=0.002, window=0.004)
    assert report.start_time == t0 > 0 and report.scene == "box.h5" and f"from t = {t0:g} s" in report.table()
    # each rung's system stands at the checkpoint's state and time before it runs
    base = scenefile.build(scene).system
    for fraction in (0.2, 0.1):
        s = accuracy._rung_system(base, fraction * scene.resolved["rayleigh_time"], "granrust")
        s.start_from(ckpt.state, t0)
        assert s.time == t0
        assert np.array_equal(s.position, runfile_positions(ckpt.state, s.n))
    built = accuracy.accuracy(EXAMPLES / "box.toml", fractions=(0.2, 0.1), warmup=0.002, window=0.004,
                              overrides={"grains.count": 120})
    assert report.ladder("granrust")[0].means != built.ladder("granrust")[0].means
    with pytest.raises(Exception, match="no checkpoint"):
        accuracy.accuracy(tmp_path / "missing.h5")


def runfile_positions(state, n: int) -> np.ndarray:
    """The grains' positions of a kernel snapshot (internal order, with tags), in tag order."""
    out = np.empty((n, 3))
    out[state.tag] = state.position
    return out

"""The thesis-reproduction scripts (scripts/reproduce/) run end to end on their tiny budgets.

Each test runs one script's ``tiny`` budget (seconds: a few short runs of the shipped
campaign, serially, one kernel thread) into a temporary directory, checks that the figure,
the table and the report are written, and asserts only the claims a run that short shows
robustly (the runs are deterministic: the same seeds give the same numbers bit for bit).
The small budgets' results, and what they show against the thesis, are in
docs/reproduction.md.
"""
from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts" / "reproduce"


def _script(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"reproduce_{name}", SCRIPTS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _run(name: str, tmp_path: Path) -> tuple[dict, Path]:
    out = tmp_path / "out"
    res = _script(name).main(["--budget", "tiny", "--runs", str(tmp_path / "runs"), "--out", str(out), "--quiet"])
    for ext in ("png", "csv", "md"):
        assert (out / f"{name}_tiny.{ext}").stat().st_size > 0, ext
    return res, out


def test_fig5_3_mirrored_layers_drift_in_opposite_directions(tmp_path):
    """Fig. 5.3: at Gamma = 0.7 the BL and BR layers (mirror images under x -> -x) drift in
    opposite directions, each resolved by more than two batch-means errors in 0.5 s."""
    res, _ = _run("fig5_3", tmp_path)
    mirror = res["claims"]["mirror"]["BL/BR"]
    assert mirror["signs"] == [(0.7, -1, 1)] or mirror["signs"] == [(0.7, 1, -1)]
    assert mirror["opposite"] == 1
    assert (res["table"]["status"] == "complete").all()


def test_fig6_2_kinetic_energy_has_an_interior_maximum_in_f(tmp_path):
    """Fig. 6.2a: at A = 0.026 mm the grains' K is larger at 250 Hz than at 50 Hz (below the
    detachment threshold f_1 = 98 Hz) and at 1000 Hz, beyond the batch-means errors."""
    res, _ = _run("fig6_2", tmp_path)
    (f, K, err), = res["curves"]["fig6_2"].values()
    assert list(f) == [50.0, 250.0, 1000.0]
    assert K[1] - err[1] > max(K[0] + err[0], K[2] + err[2])
    assert res["peaks"]["fig6_2"][2.9e7]["interior"]
    assert res["cost"]["full_grains"] == 2600 and res["cost"]["full_core_hours"] > 0


def test_table3_1_fits_the_two_ou_model_to_omega_c(tmp_path):
    """Table 3.1: the pipeline (Welch spectrum of Omega_c, fit_two_ou up to 100 Hz) gives a
    finite positive fast component, shorter than 0.3 s run, printed beside the thesis' row; a
    run that short cannot identify the slow one, and the row says so when the fit finds it flat."""
    res, out = _run("table3_1", tmp_path)
    (r,) = res["results"]["table3_1"].values()
    fit = r["two_ou"]
    assert all(math.isfinite(fit[p]) and fit[p] > 0 for p in ("tau1", "q1"))
    assert fit["tau1"] < r["T"] and fit["tau1"] < fit["tau2"]
    if not math.isfinite(fit["tau2_err"]):
        assert "tau2" in fit["unidentified"]
    sources = [row["source"] for row in res["rows"]]
    assert sources[-1] == "thesis (3600 s)"
    assert "39.8 Coll. Var. Sim." in (out / "table3_1_tiny.md").read_text()


def test_fig5_2_the_drive_sets_the_velocity_variance(tmp_path):
    """Fig. 5.2b: sigma^2(V_x^CM) of the random layers is set by the drive: at Gamma = 15
    it is far above its value at Gamma = 0.7 (the layer barely leaves the plate there), in
    each of the two packings (replicas) and beyond their spread."""
    res, _ = _run("fig5_2", tmp_path)
    table = res["table"]
    assert (table["status"] == "complete").all() and len(table) == 4
    weak, strong = (table[table["drive.gamma"] == g]["sigma2"].to_numpy(float) for g in (0.7, 15.0))
    assert weak.size == strong.size == 2
    assert strong.min() > 10 * weak.max()
    assert res["cost"]["full_core_hours"] > 0


def test_fig3_2a_pipeline_gives_c_and_the_vane_variance(tmp_path):
    """Fig. 3.2a / 2.5: the pipeline (vane and collective angles, eq. 3.3's C, the vane's
    angular velocity) gives a correlation coefficient in [-1, 1] and a positive, finite
    variance of omega at both N; a 0.3 s run shows nothing about the crossover (the small
    budget's C scatters by order 1 between realisations, docs/reproduction.md)."""
    res, _ = _run("fig3_2a", tmp_path)
    table = res["table"]
    assert (table["status"] == "complete").all()
    assert sorted(table["grains.count"]) == [300, 600]
    assert all(-1.0 <= c <= 1.0 for c in res["c"].values())
    assert all(math.isfinite(v) and v > 0 for v in table["omega_var"])
    assert res["cost"]["full_grains"] == 2600


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-v"]))

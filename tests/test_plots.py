"""Figures: each plot writes a valid PNG with data drawn, labelled axes with units, log
axes where the thesis uses them, model curves over data."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from granrust import plots  # noqa: E402
from granrust.analysis import FrictionSlopes, binned_scatter, periodogram  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def _check_png(path: Path) -> None:
    from matplotlib.image import imread

    assert path.read_bytes()[:8] == PNG
    img = imread(path)
    assert img.ndim == 3 and np.ptp(img[..., :3]) > 0.5


def _lines(fig) -> list:
    return fig.axes[0].get_lines()


def test_msd_plot_log_log_with_reference_slopes_and_model(tmp_path: Path) -> None:
    t = np.geomspace(1e-3, 10, 40)
    msd = 2 * t + 2 * (np.exp(-t) - 1)
    fig = plots.plot_msd({"vane": (t, msd)}, model={"eq. 3.12": lambda x: 2 * x + 2 * (np.exp(-x) - 1)},
                         path=tmp_path / "msd.png")
    _check_png(tmp_path / "msd.png")
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "[s]" in ax.get_xlabel() and "rad²" in ax.get_ylabel()
    labels = [line.get_label() for line in _lines(fig)]
    assert {"vane", "∝ t", "∝ $t^{2}$", "eq. 3.12"} <= set(labels)
    # the t² reference passes through the first data point, the t one through the last
    ref2 = next(line for line in _lines(fig) if line.get_label() == "∝ $t^{2}$")
    x2, y2 = ref2.get_data()
    assert np.interp(np.log(t[0]), np.log(x2), np.log(y2)) == pytest.approx(np.log(msd[0]), abs=1e-6)
    model = next(line for line in _lines(fig) if line.get_label() == "eq. 3.12")
    xm, ym = model.get_data()
    np.testing.assert_allclose(ym, 2 * xm + 2 * (np.exp(-xm) - 1))


def test_psd_plot_with_f_minus_2_and_fitted_model(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    spec = periodogram(rng.normal(size=4096), 1e-3)
    f = np.geomspace(1, 500, 50)
    fig = plots.plot_psd({"ω": (spec.f, spec.s)}, model={"fit": (f, 1e-4 / (1 + f**2))}, path=tmp_path / "psd.png")
    _check_png(tmp_path / "psd.png")
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "[Hz]" in ax.get_xlabel() and "s⁻¹" in ax.get_ylabel()
    labels = [line.get_label() for line in _lines(fig)]
    assert "∝ $f^{-2}$" in labels and "fit" in labels
    data = next(line for line in _lines(fig) if line.get_label() == "ω")
    assert 20 < len(data.get_xdata()) < 200  # log-binned, not 2049 raw bins


def test_scatter_trajectory_xy_slope_and_force_plots(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    tc = np.cumsum(rng.normal(size=3000)) * 0.01
    plots.plot_angle_scatter(tc + 0.01 * rng.normal(size=3000), tc, covariance=0.99, path=tmp_path / "sc.png")
    t = np.arange(3000) * 1e-3
    fig = plots.plot_trajectories(t, {"θ": tc, "grains": np.stack([tc, 2 * tc], 1)}, ylabel="angle [rad]",
                                  path=tmp_path / "tr.png")
    assert len(_lines(fig)) == 3
    plots.plot_xy_trajectories(rng.normal(size=(500, 3, 3)).cumsum(0), path=tmp_path / "xy.png")
    plots.plot_local_slope({"vane": (np.geomspace(1e-3, 1, 20), np.linspace(2, 0.5, 20))}, path=tmp_path / "ls.png")
    v = rng.normal(size=5000)
    b = binned_scatter(v, np.where(v > 0, -v, -2 * v))
    plots.plot_binned_scatter(b, slopes=FrictionSlopes(1.0, 2.0, 1, 1), path=tmp_path / "fv.png")
    for name in ("sc", "tr", "xy", "ls", "fv"):
        _check_png(tmp_path / f"{name}.png")


def test_plot_input_errors_name_the_argument() -> None:
    with pytest.raises(ValueError, match="series"):
        plots.plot_msd({"a": (np.ones(3), np.ones(4))})
    with pytest.raises(ValueError, match="series"):
        plots.plot_msd({"a": (np.zeros(3), np.zeros(3))})
    with pytest.raises(ValueError, match="theta_c"):
        plots.plot_angle_scatter(np.ones(3), np.ones(4))
    with pytest.raises(ValueError, match="series"):
        plots.plot_trajectories(np.arange(3.0), {"a": np.ones(4)}, ylabel="x")

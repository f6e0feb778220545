"""Analysis of granrust runs: numpy arrays (or memmaps / h5py datasets) in, arrays out.

- :mod:`.msd` — time- and ensemble-averaged MSD by FFT, block-wise for long series.
- :mod:`.vacf` — VACF by FFT and the MSD–VACF relation, eq. 2.2.
- :mod:`.spectra` — periodogram eq. 2.1/3.6 (``MSD/t -> 2π S(0)``, ``∫_0^∞ S df =
  <v^2>/(4π)``), Welch, cross-spectra.
- :mod:`.regimes` — local slope d log MSD/d log t, regimes, diffusion coefficient.
- :mod:`.correlation` — the covariance estimator C(x, y), eq. 3.3.
- :mod:`.filters` — running average eq. 3.13, cumulative integral eq. 3.2.
- :mod:`.angles` — grain angles and angular velocities about the axis, eq. 3.1, Θ_c from frames.
- :mod:`.cage` — cage size S_c and trapping time τ_c (sec. 6.3), fraction of diffusing grains.
- :mod:`.drift` — centre-of-mass drift (fig. 5.2b), friction slopes γ± (fig. 5.5).
- :mod:`.binning` — log binning, binned scatter.
- :mod:`.report` — ``granrust analyze``: figures and summary of a run file.
"""
from __future__ import annotations

from .angles import (
    angular_positions,
    angular_velocities,
    collective_angle_from_frames,
    collective_angle_from_velocities,
    collective_angular_velocity,
)
from .binning import Binned, binned_scatter, log_bin
from .cage import Cage, DiffusingFraction, ballistic_coefficient, cage_size_and_time, diffusing_fraction
from .correlation import covariance_c
from .drift import DriftStats, FrictionSlopes, drift_from_positions, drift_velocity, ensemble_drift, friction_slopes
from .filters import cumulative_integral, running_average
from .msd import MSDCurve, ensemble_msd, log_lags, time_averaged_msd
from .regimes import Regime, SlopeCurve, classify_regimes, describe_regimes, diffusion_coefficient, local_slope
from .spectra import Spectrum, cross_spectrum, periodogram, spectrum_integral, welch_psd, zero_frequency_limit
from .vacf import VACFCurve, msd_from_vacf, vacf, vacf_from_msd

__all__ = [
    "Binned",
    "Cage",
    "DiffusingFraction",
    "DriftStats",
    "FrictionSlopes",
    "MSDCurve",
    "Regime",
    "SlopeCurve",
    "Spectrum",
    "VACFCurve",
    "angular_positions",
    "angular_velocities",
    "ballistic_coefficient",
    "binned_scatter",
    "cage_size_and_time",
    "classify_regimes",
    "collective_angle_from_frames",
    "collective_angle_from_velocities",
    "collective_angular_velocity",
    "covariance_c",
    "cross_spectrum",
    "cumulative_integral",
    "describe_regimes",
    "diffusing_fraction",
    "diffusion_coefficient",
    "drift_from_positions",
    "drift_velocity",
    "ensemble_drift",
    "ensemble_msd",
    "friction_slopes",
    "local_slope",
    "log_bin",
    "log_lags",
    "msd_from_vacf",
    "periodogram",
    "running_average",
    "spectrum_integral",
    "time_averaged_msd",
    "vacf",
    "vacf_from_msd",
    "welch_psd",
    "zero_frequency_limit",
]

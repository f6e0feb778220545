"""Fit round trips (table 3.1 procedure): spectra from known parameters with the noise of a
finite-length periodogram must give the parameters back."""
import numpy as np
import pytest

from granrust.models import FitError, TracerModel, TwoOU, fit_tracer, fit_two_ou, log_bin_spectrum

T_OBS = 2000.0  # observation time [s]: frequencies k/T up to 500 Hz, 10⁶ periodogram ordinates
FREQ = np.arange(1, int(500 * T_OBS) + 1) / T_OBS
TRACER = TracerModel(tau=1e-3, q=0.4, tau1=0.05, q1=0.02, tau2=5.0, q2=2e-2, alpha=5.0)


def noisy(S: np.ndarray, seed: int) -> np.ndarray:
    """Periodogram ordinates of a Gaussian process: S(f_k)·E_k with E_k ~ Exp(1) independent."""
    return S * np.random.default_rng(seed).exponential(size=S.size)


def assert_recovered(rep, truth, names, max_rel_err):
    """Each parameter within 4 reported standard errors (+1 % for the bias of evaluating the
    model at the bin centre), and the reported error small enough for the check to mean
    something."""
    for n in names:
        val, err, ref = rep.params[n], rep.stderr[n], getattr(truth, n)
        assert np.isfinite(err) and err / ref < max_rel_err, (n, err / ref)
        assert abs(val - ref) < 4 * err + 0.01 * ref, (n, val, ref, err)


def test_log_bin_spectrum():
    f = np.arange(1, 1001, dtype=float)
    fc, S, n = log_bin_spectrum(f, np.ones_like(f), bins_per_decade=10)
    assert n.sum() == 1000 and np.allclose(S, 1.0)
    assert np.all(np.diff(fc) > 0)
    with pytest.raises(FitError):
        log_bin_spectrum(f, np.ones(3))


@pytest.mark.parametrize("seed", [0, 1])
def test_two_ou_round_trip(seed):
    truth = TwoOU(tau1=0.01, q1=1.0, tau2=10.0, q2=0.1)
    rep = fit_two_ou(FREQ, noisy(truth.psd(FREQ), seed))
    assert rep.success and 0.4 < rep.chi2_red < 1.8  # ~3σ band of χ²_red for ~45 dof
    assert_recovered(rep, truth, ("tau1", "q1", "tau2", "q2"), max_rel_err=0.2)
    assert np.allclose(rep.curve(rep.f), rep.S_fit)


@pytest.mark.parametrize("seed", [0, 1])
def test_tracer_round_trip_fixed_q(seed):
    rep = fit_tracer(FREQ, noisy(TRACER.psd(FREQ), seed), variance=TRACER.q)
    assert rep.fixed == ("q",) and rep.unidentified == ()
    assert 0.4 < rep.chi2_red < 1.8
    assert_recovered(rep, TRACER, ("tau", "tau1", "q1", "tau2", "q2", "alpha"), max_rel_err=0.25)


@pytest.mark.parametrize("seed", [0, 1])
def test_tracer_round_trip_fixed_alpha(seed):
    rep = fit_tracer(FREQ, noisy(TRACER.psd(FREQ), seed), fix={"alpha": TRACER.alpha})
    assert_recovered(rep, TRACER, ("tau", "q", "tau1", "q1"), max_rel_err=0.05)
    assert_recovered(rep, TRACER, ("tau2", "q2"), max_rel_err=0.15)


def test_tracer_free_fit_reports_flat_direction():
    """Eq. B.8 has six coefficients for seven parameters: the free fit must say so."""
    rep = fit_tracer(FREQ, noisy(TRACER.psd(FREQ), 3))
    assert rep.unidentified
    assert all(np.isinf(rep.stderr[n]) for n in rep.unidentified)
    assert 0.4 < rep.chi2_red < 1.8  # ~3σ band of χ²_red for ~45 degrees of freedom


def test_tracer_fit_with_msd():
    t = np.logspace(-3, 2, 30)
    rep = fit_tracer(FREQ, noisy(TRACER.psd(FREQ), 4), variance=TRACER.q, msd=(t, TRACER.msd(t)),
                     msd_weight=10.0)
    assert rep.msd_fit is not None
    assert np.allclose(rep.msd_fit, TRACER.msd(t), rtol=0.03)
    assert_recovered(rep, TRACER, ("tau", "tau1", "q1", "tau2", "q2", "alpha"), max_rel_err=0.25)


def test_two_ou_from_simulated_periodogram():
    """Independent of the analytic spectrum: exact OU sampling, raw FFT periodogram (eq. 2.1
    normalisation, |dt Σ x e^{2πift}|²/(2πT)), fit below a tenth of Nyquist (aliasing < 1 %)."""
    truth = TwoOU(tau1=0.02, q1=1.0, tau2=20.0, q2=0.05)
    dt, n = 2e-3, 1 << 20
    x = truth.process().sample(n - 1, dt, seed=99).x.sum(axis=1)
    T = n * dt
    S = np.abs(dt * np.fft.rfft(x)) ** 2 / (2 * np.pi * T)
    f = np.fft.rfftfreq(n, dt)
    rep = fit_two_ou(f[1:], S[1:], f_max=25.0)
    assert_recovered(rep, truth, ("tau1", "q1"), max_rel_err=0.05)
    assert_recovered(rep, truth, ("tau2", "q2"), max_rel_err=0.3)


def test_fit_rejects_bad_input():
    with pytest.raises(FitError):
        fit_tracer(FREQ[:5], TRACER.psd(FREQ[:5]))
    with pytest.raises(FitError, match="variance"):
        fit_tracer(FREQ, TRACER.psd(FREQ), variance=-1.0)
    with pytest.raises(FitError, match="fix"):
        fit_two_ou(FREQ, TRACER.psd(FREQ), fix={"nope": 1.0})

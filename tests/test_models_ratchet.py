"""Stick-slip ratchet eq. (5.3) and rocked ratchet eq. (5.2) (sec. 5.3.2 phenomenology)."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granrust.models import ModelError, StickSlipRatchet, rocked_ratchet

A_SCAN = [15, 20, 25, 30, 40, 60]


def reference_x0(r: StickSlipRatchet, t_max: float) -> float:
    """Independent reference for D = 0: DOP853 at rtol 1e-11 with event location on the same
    thresholds, restarted at every switch."""
    hs_up, hs_lo, ls = r.thresholds
    om = 2 * math.pi * r.f
    t, d, x0, s = 0.0, 0.0, 0.0, 0
    sig = 1
    while t < t_max:
        K = r.k * (1 + sig * r.epsilon)
        c = K / r.gamma + s * K / r.gamma0

        def rhs(tt, y, K=K, c=c, s=s):
            return [-c * y[0] + r.A * math.cos(om * tt), s * K / r.gamma0 * y[0]]

        thr = [0.0, (hs_up if sig > 0 else hs_lo) if s == 0 else (ls if sig > 0 else -ls)]
        events = []
        for val in thr:
            ev = (lambda tt, y, val=val: y[0] - val)
            ev.terminal = True
            # only crossings towards the threshold; a threshold just hit is left in direction sig
            ev.direction = -1.0 if (d > val or (d == val and sig > 0)) else 1.0
            events.append(ev)
        sol = solve_ivp(rhs, (t, t_max), [d, x0], method="DOP853", rtol=1e-11, atol=1e-13, events=events)
        t, (d, x0) = sol.t[-1], sol.y[:, -1]
        if sol.status == 1:
            which = [k for k, e in enumerate(sol.t_events) if e.size][0]
            d = thr[which]
            if which == 0:
                sig = -sig
            else:
                s = 1 - s
    return x0


def test_switching_inside_step_matches_reference():
    r = StickSlipRatchet(A=20.0, epsilon=0.3)
    run = r.simulate(10.0, 0.01)
    assert run.n_switches > 50
    assert run.x0[-1] == pytest.approx(reference_x0(r, 10.0), rel=1e-6, abs=1e-8)


def test_drift_converges_when_step_is_halved():
    r = StickSlipRatchet(A=20.0, epsilon=0.3)
    d = [r.simulate(100.0, dt).drift for dt in (0.02, 0.01, 0.005)]
    assert abs(d[0]) > 0.01
    assert abs(d[1] - d[2]) < 1e-6 * abs(d[2]) + 1e-9
    assert abs(d[0] - d[1]) < 1e-6 * abs(d[2]) + 1e-9


def test_symmetry_and_sign_changes():
    drifts = {}
    for A in A_SCAN:
        drifts[A] = [StickSlipRatchet(A=A, epsilon=e).simulate(100.0, 0.005).drift for e in (0.3, -0.3, 0.0)]
    scale = max(abs(v[0]) for v in drifts.values())
    for A, (dp, dm, d0) in drifts.items():
        assert abs(d0) < 1e-2 * scale  # ε = 0: no drift
        assert abs(dp + dm) < 0.05 * abs(dp)  # ε → −ε reverses the drift where slip occurs
    signs = np.sign([drifts[A][0] for A in A_SCAN])
    assert np.count_nonzero(np.diff(signs)) >= 2  # several sign changes at fixed ε


def test_no_drift_when_stuck_or_never_stuck():
    stuck = StickSlipRatchet(A=20.0, epsilon=0.3, F_star=1000.0).simulate(50.0, 0.01)
    assert stuck.drift == 0.0 and np.all(stuck.s == 0)
    slip = StickSlipRatchet(A=20.0, epsilon=0.3, F_star=0.0).simulate(100.0, 0.005)
    moving = StickSlipRatchet(A=20.0, epsilon=0.3).simulate(100.0, 0.005)
    assert abs(slip.drift) < 1e-3 * abs(moving.drift)


def test_small_noise_keeps_the_deterministic_drift():
    det = StickSlipRatchet(A=40.0, epsilon=0.3).simulate(100.0, 0.005).drift
    noisy = StickSlipRatchet(A=40.0, epsilon=0.3, D=1e-3).simulate(100.0, 0.005, seed=4).drift
    assert np.sign(noisy) == np.sign(det) and abs(noisy - det) < 0.2 * abs(det)


def test_rocked_ratchet_no_drift_without_rocking():
    # A = 0: equilibrium in a periodic potential, no current; 5σ of the ensemble spread
    n = 200
    v = rocked_ratchet(0.0, 0.5, t_max=200.0, dt=0.01, n_particles=n, seed=1)
    # diffusion in a periodic potential is slower than free: bound by the free-particle spread
    assert abs(v) < 5 * math.sqrt(2 * 0.5 * 160.0) / 160.0 / math.sqrt(n)
    with pytest.raises(ModelError):
        rocked_ratchet(1.0, -1.0)


def test_bad_parameters():
    with pytest.raises(ModelError, match="epsilon"):
        StickSlipRatchet(A=1.0, epsilon=1.2)
    with pytest.raises(ModelError, match="M"):
        StickSlipRatchet(A=1.0, epsilon=0.5, M=1.2)

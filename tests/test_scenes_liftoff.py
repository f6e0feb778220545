"""A grain resting on the vibrating plate leaves it when the plate's downward acceleration
exceeds g (issue 3).

Rigid-contact reference: on z_p = A sin(2 pi f t) a grain at rest on the plate leaves it
when the plate's acceleration -A w^2 sin(w t) reaches -g, i.e. never for Gamma < 1 and at
the phase w t* = asin(1 / Gamma) of the first cycle for Gamma > 1.

The thesis' grain-wall contact (k_n = 617e5 Pa) is soft: a grain on the plate is an
oscillator of about 620 Hz under its own weight, so at 100 Hz its response to the plate
is amplified by about 1 / (1 - (f/f0)^2) and it leaves at Gamma_c = 0.961, 3.9 % early
(0.788, 21 % early, at 200 Hz); at Gamma = 2 it leaves 0.017 (100 Hz) and 0.061 (200 Hz)
of a period later than the rigid phase. Measured: DEM Gamma_c = 0.962 (100 Hz) and 0.789
(200 Hz) against the ODE's 0.961 and 0.788; the phases agree with the ODE to within
0.0016 of a period (about one time step). Two tests therefore:

- thesis parameters: the DEM threshold and lift-off phase agree with an independent
  high-accuracy ODE solution (scipy) of the same Hertz law with the moving plate;
- a wall 1000 times stiffer (f0 = 6.2 kHz): the DEM grain follows the rigid-contact
  prediction within 1 % in Gamma and 1 % of a period in phase at 100 Hz (measured:
  Gamma_c = 0.998; phase 0.0024 and 0.0038 of a period late at Gamma = 2 and 1.5; at
  200 Hz Gamma_c = 0.995 and 0.0067 / 0.0071 of a period).

The grain starts at its static overlap with the plate's velocity at t = 0 (the plate's
acceleration is zero there), so that only the contact's compliance separates it from the
rigid solution.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granrust.scenes import TABLE_A2, periodic_box
from granrust.system import STANDARD_GRAVITY as G
from granrust.system import ContactParams, SineMotion

R = 2e-3
RHO = 8000.0
M = RHO * 4.0 / 3.0 * math.pi * R**3
WALL = TABLE_A2.wall
STIFF = ContactParams(kn=WALL.kn * 1000, kt=WALL.kt, gamma_n=WALL.gamma_n, gamma_t=WALL.gamma_t, mu=WALL.mu)


def static_overlap(kn: float) -> float:
    return (M * G / (kn * math.sqrt(R))) ** (2.0 / 3.0)


def ode_liftoff(gamma: float, f: float, kn: float, gamma_n: float, periods: float) -> float | None:
    """Time of the first lift-off from the ODE m z'' = F_hertz(delta, delta') - m g."""
    w = 2 * math.pi * f
    a = gamma * G / w**2

    def rhs(t, y):
        zp, vp = a * math.sin(w * t), a * w * math.cos(w * t)
        d = R - (y[0] - zp)
        if d <= 0:
            return [y[1], -G]
        return [y[1], math.sqrt(R * d) * (kn * d - M * gamma_n * (y[1] - vp)) / M - G]

    def leave(t, y):
        return R - (y[0] - a * math.sin(w * t))
    leave.terminal = True
    leave.direction = -1
    sol = solve_ivp(rhs, (0, periods / f), [R - static_overlap(kn), a * w], events=leave, method="DOP853",
                    rtol=1e-10, atol=1e-15, max_step=1e-5)
    return float(sol.t_events[0][0]) if len(sol.t_events[0]) else None


def dem_liftoff(gamma: float, f: float, wall: ContactParams, dt: float, periods: float, chunk: int = 1) -> float | None:
    """Time of the first step at which the DEM grain's gap with the plate opens."""
    motion = SineMotion.from_gamma(gamma, f)
    params = TABLE_A2.with_(wall=wall)
    scene = periodic_box(1, drive=motion, params=params, dt=dt, size=(0.02, 0.02),
                         positions=[[0.0, 0.0, R - static_overlap(wall.kn)]],
                         velocities=[[0.0, 0.0, motion.amplitude * 2 * math.pi * f]])
    s = scene.system
    steps = int(round(periods / f / dt))
    for _ in range(0, steps, chunk):
        s.run(chunk)
        gap = s.position[0, 2] - R - motion.at(s.time)[0]
        if gap > 0:
            return s.time
    return None


def threshold(leaves, lo: float, hi: float, tol: float) -> float:
    """Bisection for the smallest Gamma at which ``leaves(Gamma)``."""
    assert not leaves(lo) and leaves(hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if leaves(mid) else (mid, hi)
    return 0.5 * (lo + hi)


def test_thesis_contact_lifts_off_as_the_ode_of_the_same_force_law_predicts():
    f, dt, periods = 100.0, TABLE_A2.dt, 5
    ref = threshold(lambda g_: ode_liftoff(g_, f, WALL.kn, WALL.gamma_n, periods) is not None, 0.90, 1.0, 2e-4)
    got = threshold(lambda g_: dem_liftoff(g_, f, WALL, dt, periods, chunk=2) is not None, 0.90, 1.0, 2e-3)
    assert got == pytest.approx(ref, abs=3e-3)
    assert ref < 0.97  # the soft contact leaves early: the rigid prediction does not apply
    t_ode = ode_liftoff(2.0, f, WALL.kn, WALL.gamma_n, 1)
    t_dem = dem_liftoff(2.0, f, WALL, dt, 1)
    assert t_dem * f == pytest.approx(t_ode * f, abs=2e-3)  # phase in cycles


def test_stiff_contact_follows_the_rigid_plate_prediction_at_100_hz():
    f, dt = 100.0, 1e-6
    assert dem_liftoff(0.99, f, STIFF, dt, 4, chunk=5) is None
    assert dem_liftoff(1.01, f, STIFF, dt, 4, chunk=5) is not None
    for gamma in (1.5, 2.0):
        phase = dem_liftoff(gamma, f, STIFF, dt, 1) * f
        assert phase == pytest.approx(math.asin(1 / gamma) / (2 * math.pi), abs=0.01)


def test_compliance_matters_more_at_200_hz():
    # The ODE reference alone: the early lift-off grows with f / f0 (reported in the docs).
    g100 = threshold(lambda g_: ode_liftoff(g_, 100.0, WALL.kn, WALL.gamma_n, 5) is not None, 0.5, 1.0, 1e-3)
    g200 = threshold(lambda g_: ode_liftoff(g_, 200.0, WALL.kn, WALL.gamma_n, 5) is not None, 0.5, 1.0, 1e-3)
    assert g200 < g100 < 1.0
    # and the DEM sees the same at 200 Hz
    assert dem_liftoff(g200 - 0.01, 200.0, WALL, TABLE_A2.dt, 5, chunk=2) is None
    assert dem_liftoff(g200 + 0.01, 200.0, WALL, TABLE_A2.dt, 5, chunk=2) is not None

"""Frictional contact with a plane (issue 2), against rigid-body mechanics with Coulomb friction.

A steel sphere (R = 2 mm) on a plane with the appendix-A wall parameters (mu = 0.5),
placed at its static Hertz overlap so that the normal force equals the weight from step 0.
* launched sliding (omega = 0) at v0: decelerates at mu g and rolls from t = 2 v0/(7 mu g)
  at v = 5/7 v0;
* on a plane tilted by theta (gravity tilted instead): rolls at 5/7 g sin(theta) when
  tan(theta) < 7 mu/2; slides at g (sin(theta) - mu cos(theta)) with the spin growing at
  5 mu g cos(theta)/(2R) when tan(theta) > 7 mu/2.
The slip velocity is that of the contact point, v_x - omega_y R. Each tolerance is a small
factor (2-4) above the error measured at the default step (stated with the assertion): a
moment of inertia of 0.41 m R^2 instead of 2/5 m R^2 moves the rolling speed and
acceleration by -0.7 %, the time to rolling by +1.8 % and the sliding spin rate by -2.4 %,
all many tolerances away.
An oblique impact, finally, against the same impact at a 80 times smaller time step.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from granrust.system import STEEL_STEEL, STEEL_WALL, PlaneWall, System
from helpers_core import G, KN_SW, MASS, R

MU = STEEL_WALL.mu


def sphere_on_plane(gravity: tuple[float, float, float], velocity=(0.0, 0.0, 0.0)) -> System:
    g_normal = -gravity[2]
    delta = (MASS * g_normal / (KN_SW * math.sqrt(R))) ** (2.0 / 3.0)  # static Hertz overlap
    wall = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), params=STEEL_WALL)
    return System(np.array([[0.0, 0.0, R - delta]]), R, contacts=STEEL_STEEL,
                  velocities=np.array([velocity]), walls=[wall], gravity=gravity,
                  domain=((-0.05, -0.01, -0.01), (0.25, 0.01, 0.02)))


def record(system: System, steps: int, every: int = 1):
    t, x, v, w = [system.time], [system.position[0].copy()], [system.velocity[0].copy()], [system.omega[0].copy()]
    for _ in range(steps // every):
        system.run(every)
        t.append(system.time)
        x.append(system.position[0].copy())
        v.append(system.velocity[0].copy())
        w.append(system.omega[0].copy())
    return np.array(t), np.array(x), np.array(v), np.array(w)


def test_sliding_sphere_turns_to_rolling_at_five_sevenths():
    v0 = 0.5
    s = sphere_on_plane((0.0, 0.0, -G), velocity=(v0, 0.0, 0.0))
    t_roll_ref = 2 * v0 / (7 * MU * G)
    t, x, v, w = record(s, int(1.6 * t_roll_ref / s.resolved_dt))
    slip = v[:, 0] - w[:, 1] * R
    assert slip[0] == pytest.approx(v0)
    # Deceleration during sliding, from a linear fit of v_x over 10-80 % of the slide.
    sel = (t > 0.1 * t_roll_ref) & (t < 0.8 * t_roll_ref)
    decel = -np.polyfit(t[sel], v[sel, 0], 1)[0]
    # End of sliding: first zero crossing of the slip velocity, interpolated.
    k = int(np.argmax(slip <= 0))
    assert k > 0
    t_roll = t[k - 1] + (t[k] - t[k - 1]) * slip[k - 1] / (slip[k - 1] - slip[k])
    v_roll = np.interp(t_roll, t, v[:, 0])
    print(f"\ndeceleration {decel:.5f} vs mu g {MU * G:.5f} (rel {decel / (MU * G) - 1:+.2e}); "
          f"t_roll {t_roll:.6f} vs {t_roll_ref:.6f} (rel {t_roll / t_roll_ref - 1:+.2e}); "
          f"v_roll/v0 {v_roll / v0:.5f} vs 5/7 (rel {v_roll / (5 / 7 * v0) - 1:+.2e})")
    # Measured: deceleration +3.1e-7, t_roll +3.0e-4 (the slip crosses zero between two
    # steps), v_roll -6.9e-5.
    assert decel == pytest.approx(MU * G, rel=1e-6)
    assert t_roll == pytest.approx(t_roll_ref, rel=1e-3)
    assert v_roll == pytest.approx(5 / 7 * v0, rel=2e-4)
    # Then pure rolling (1.2-1.6 t_roll): no more deceleration, no slip. The stuck tangential
    # spring rings (v_x oscillates by 1e-3 v0 rms, the slip by up to 5e-3 v0), so the speed
    # is averaged over the phase (measured -1.4e-4).
    rolling = t > 1.2 * t_roll_ref
    v_rolling = v[rolling, 0].mean()
    print(f"rolling phase: mean v {v_rolling / v0:.5f} v0 (rel {v_rolling / (5 / 7 * v0) - 1:+.2e}), "
          f"max |slip| {np.abs(slip[rolling]).max() / v0:.1e} v0")
    assert v_rolling == pytest.approx(5 / 7 * v0, rel=5e-4)
    assert np.abs(slip[rolling]).max() < 0.01 * v0


def tilted(theta: float) -> tuple[float, float, float]:
    return (G * math.sin(theta), 0.0, -G * math.cos(theta))


def fit_acceleration(t, x):
    """a from a quadratic fit of x(t): insensitive to the fast, weakly damped oscillation
    of the stuck tangential spring (its amplitude in x is ~1e-4 of the travel)."""
    return 2 * np.polyfit(t - t[0], x - x[0], 2)[0]


@pytest.mark.parametrize("theta_deg", [20.0, 45.0])
def test_rolling_down_a_tilted_plane(theta_deg):
    theta = math.radians(theta_deg)
    assert math.tan(theta) < 3.5 * MU
    s = sphere_on_plane(tilted(theta))
    t, x, v, w = record(s, 2000, every=5)
    a = fit_acceleration(t, x[:, 0])
    a_ref = 5 / 7 * G * math.sin(theta)
    alpha = np.polyfit(t, w[:, 1], 1)[0]
    slip = v[:, 0] - w[:, 1] * R
    print(f"\ntheta={theta_deg}: a {a:.5f} vs 5/7 g sin {a_ref:.5f} (rel {a / a_ref - 1:+.2e}); "
          f"alpha R {alpha * R:.5f} (rel {alpha * R / a_ref - 1:+.2e}); max |slip| {np.abs(slip).max():.2e} m/s "
          f"of v_end {v[-1, 0]:.3e}")
    # Measured (20, 45 degrees): a -1.3e-4, -1.2e-4; alpha R +1.3e-4, +4.0e-4; max |slip|
    # 0.8 %, 0.8 % of the final speed (the ringing of the stuck spring).
    assert a == pytest.approx(a_ref, rel=3e-4)
    assert alpha * R == pytest.approx(a_ref, rel=1e-3)
    assert np.abs(slip).max() < 0.015 * v[-1, 0]


@pytest.mark.parametrize("theta_deg", [65.0, 75.0])
def test_sliding_down_a_steep_plane(theta_deg):
    theta = math.radians(theta_deg)
    assert math.tan(theta) > 3.5 * MU
    s = sphere_on_plane(tilted(theta))
    t, x, v, w = record(s, 1500, every=5)
    a = fit_acceleration(t, x[:, 0])
    a_ref = G * (math.sin(theta) - MU * math.cos(theta))
    alpha = np.polyfit(t, w[:, 1], 1)[0]
    alpha_ref = 5 * MU * G * math.cos(theta) / (2 * R)
    print(f"\ntheta={theta_deg}: a {a:.5f} vs g(sin - mu cos) {a_ref:.5f} (rel {a / a_ref - 1:+.2e}); "
          f"spin rate {alpha:.3f} vs {alpha_ref:.3f} rad/s^2 (rel {alpha / alpha_ref - 1:+.2e})")
    # Measured (65, 75 degrees): a +3.1e-6, +8.9e-7 (independent of the inertia); spin
    # rate -4.2e-4, -3.0e-4.
    assert a == pytest.approx(a_ref, rel=1e-5)
    assert alpha == pytest.approx(alpha_ref, rel=1e-3)
    assert (v[-1, 0] - w[-1, 1] * R) > 0.1 * v[-1, 0]  # still sliding


def oblique_impact(dt_fraction: float, phase: float, edge_correction: bool = True,
                   angle_deg: float = 45.0, speed: float = 1.0) -> np.ndarray:
    """A free steel sphere (no gravity) hitting the appendix-A wall at ``angle_deg`` from the
    normal; returns (v_t, omega R, v_n) after the contact, over the incoming v_t, v_t, v_n.

    ``phase`` in [0, 1) shifts the start by that fraction of one step's travel, so that the
    contact begins at that point between two grid points.
    """
    a = math.radians(angle_deg)
    vt, vn = speed * math.sin(a), speed * math.cos(a)
    wall = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), params=STEEL_WALL)

    def build(gap: float) -> System:
        return System(np.array([[0.0, 0.0, R + gap]]), R, contacts=STEEL_STEEL,
                      velocities=np.array([[vt, 0.0, -vn]]), walls=[wall], gravity=(0.0, 0.0, 0.0),
                      dt_fraction=dt_fraction, domain=((-0.05, -0.05, -0.01), (0.05, 0.05, 0.05)),
                      edge_correction=edge_correction)
    gap = 0.05 * R + phase * vn * build(0.05 * R).resolved_dt
    s = build(gap)
    s.run_for(gap / vn + 1e-3)  # the contact lasts about 0.3 ms (Hertz), then free flight
    return np.array([s.velocity[0, 0] / vt, s.omega[0, 1] * R / vt, s.velocity[0, 2] / vn])


def test_oblique_impact_converges_whatever_the_onset_phase():
    """The tangential spring of a contact that begins inside a step grows only over the part
    of the step it existed (edge correction, with the normal one). Reference: the same
    impact at t_ray/4000. The contact slides from the onset (kt v_t / (kn v_n) > mu); the
    tangential force's own sqrt onset is not corrected, so the remaining error is of
    order dt^(3/2). Measured at t_ray/50 over 8 phases: max error of v_t 3.8e-5, of omega R
    9.3e-5 (without the correction 7.8e-4 and 1.9e-3, first order)."""
    reference = oblique_impact(1 / 4000, 0.0)
    phases = np.arange(8) / 8
    worst = {}
    for edge in (True, False):
        for fraction in (25, 50, 100):
            errors = np.array([oblique_impact(1 / fraction, ph, edge) for ph in phases]) - reference
            worst[edge, fraction] = np.abs(errors).max(axis=0)
            print(f"\nedge {edge!s:5} t_ray/{fraction:<3}: max |error| v_t {worst[edge, fraction][0]:.2e}, "
                  f"omega R {worst[edge, fraction][1]:.2e}, v_n {worst[edge, fraction][2]:.2e}")
    assert np.all(worst[True, 50] < [1e-4, 2.5e-4, 5e-6])
    assert np.all(worst[True, 25] / worst[True, 100] > 4 ** 1.4)   # at least order 1.4
    # Without the correction the tangential impulse is first order and 20 times worse.
    assert np.all(worst[False, 50][:2] > 10 * worst[True, 50][:2])

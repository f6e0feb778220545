"""Normal impacts (issue 2): two steel spheres head-on, and a sphere on a plane wall.

References, all independent of granrust:
* undamped: the Hertz contact time t_c = 2.868 (m*^2/(R* E*^2 v))^(1/5), E* = 3 kn/4
  (its prefactor is checked against the exact integral too);
* damped: the same force law integrated by scipy's DOP853 at rtol 1e-10
  (``helpers_core.ode_impact``).

Estimators: contact time from the linearly interpolated zero crossings of the overlap on
entry and exit (velocity Verlet moves a grain on a straight line within a step, so this is
the scheme's own path); restitution e = separation speed after the contact (free flight,
gravity off) / approach speed. Approach speeds are relative speeds v.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from helpers_core import (GN_SS, GN_SW, KN_SS, KN_SW, MASS, R, hertz_constant_exact,
                          hertz_contact_time, ode_impact, pair_impact, wall_impact)

SPEEDS = (0.1, 1.0, 5.0)
FRACTIONS = (0.2, 0.1, 0.05, 0.02)      # dt = t_ray/5, /10, /20, /50

PAIR = dict(meff=MASS / 2, reff=R / 2)
WALL = dict(meff=MASS, reff=R)          # a wall: infinite radius and mass


@functools.lru_cache(maxsize=None)
def pair(v, gamma_n, fraction):
    return pair_impact(v, gamma_n, fraction)


@functools.lru_cache(maxsize=None)
def wall(v, gamma_n, fraction):
    return wall_impact(v, gamma_n, fraction)


@functools.lru_cache(maxsize=None)
def reference(kind, v, gamma_n):
    geo = PAIR if kind == "pair" else WALL
    kn = KN_SS if kind == "pair" else KN_SW
    return ode_impact(geo["meff"], geo["reff"], kn, gamma_n, v)


def test_hertz_prefactor_and_ode_agree():
    """The two references agree with each other (guards the references themselves)."""
    c = hertz_constant_exact()
    print(f"\nexact Hertz prefactor {c:.6f} (issue: 2.868)")
    assert abs(c / 2.868 - 1) < 2e-4
    for v in SPEEDS:
        e, tc = reference("pair", v, 0.0)
        t_hertz = hertz_contact_time(PAIR["meff"], PAIR["reff"], KN_SS, v)
        assert abs(e - 1) < 1e-8
        assert abs(tc / t_hertz - 1) < 2e-4


@pytest.mark.parametrize("kind", ["pair", "wall"])
@pytest.mark.parametrize("v", SPEEDS)
def test_undamped_contact_time_matches_hertz(kind, v):
    """gamma_n = 0 at dt = t_ray/5: contact time within 1 % of Hertz."""
    geo, kn = (PAIR, KN_SS) if kind == "pair" else (WALL, KN_SW)
    t_hertz = hertz_contact_time(geo["meff"], geo["reff"], kn, v)
    run = pair if kind == "pair" else wall
    e, tc = run(v, 0.0, 0.2)
    err = tc / t_hertz - 1
    print(f"\n{kind} v={v}: t_c={tc:.6e} s, Hertz {t_hertz:.6e} s, rel. error {err:+.2e}, e-1={e - 1:+.2e}")
    assert abs(err) < 0.01


@pytest.mark.parametrize("v", SPEEDS)
def test_pair_damped_restitution_and_contact_time(v):
    """gamma_n = 3.1e4 (s m)^-1: |e - e_ref| < 1e-3 and t_c within 1 % at t_ray/5;
    |e - e_ref| < 2e-5 and t_c within 0.2 % at t_ray/50 (ODE reference)."""
    e_ref, t_ref = reference("pair", v, GN_SS)
    print(f"\npair v={v}: 1-e_ref = {1 - e_ref:.3e}, t_ref = {t_ref:.6e} s")
    assert 1e-4 < 1 - e_ref < 1e-3  # "only a few 1e-4": the test is sensitive to damping
    for fraction, tol_e, tol_t in ((0.2, 1e-3, 0.01), (0.02, 2e-5, 0.002)):
        e, tc = pair(v, GN_SS, fraction)
        print(f"  dt=t_ray*{fraction}: e-e_ref = {e - e_ref:+.2e}, t_c rel. error {tc / t_ref - 1:+.2e}")
        assert abs(e - e_ref) < tol_e
        assert abs(tc / t_ref - 1) < tol_t


@pytest.mark.parametrize("v", SPEEDS)
def test_wall_damped_restitution_and_contact_time(v):
    """Wall kn = 617e5 Pa, gamma_n = 1.2e7 (s m)^-1 (e ~ 0.45-0.7): e within 0.5 % at
    t_ray/5 and 0.02 % at t_ray/50; t_c within 1 % and 0.2 % (ODE reference)."""
    e_ref, t_ref = reference("wall", v, GN_SW)
    print(f"\nwall v={v}: e_ref = {e_ref:.6f}, t_ref = {t_ref:.6e} s")
    assert 0.4 < e_ref < 0.8
    failures = []
    for fraction, tol_e, tol_t in ((0.2, 5e-3, 0.01), (0.02, 2e-4, 0.002)):
        e, tc = wall(v, GN_SW, fraction)
        rel_e, rel_t = e / e_ref - 1, tc / t_ref - 1
        print(f"  dt=t_ray*{fraction}: e rel. error {rel_e:+.2e} (tol {tol_e:.0e}), "
              f"t_c rel. error {rel_t:+.2e} (tol {tol_t:.0e})")
        if abs(rel_e) >= tol_e:
            failures.append(f"e at t_ray*{fraction}: {rel_e:+.2e}")
        if abs(rel_t) >= tol_t:
            failures.append(f"t_c at t_ray*{fraction}: {rel_t:+.2e}")
    assert not failures, "; ".join(failures)


@pytest.mark.parametrize("kind", ["pair", "wall"])
def test_damped_impact_convergence(kind):
    """Errors at t_ray/5, /10, /20, /50 with the observed order. With the edge correction
    (contacts that begin or end inside a step) the impact is second order: the observed
    order from t_ray/5 to t_ray/50 must be at least 1.8 for e and t_c."""
    gamma_n = GN_SS if kind == "pair" else GN_SW
    run = pair if kind == "pair" else wall
    print(f"\n{kind}: errors vs ODE reference (e: absolute; t_c: relative)")
    for v in SPEEDS:
        e_ref, t_ref = reference(kind, v, gamma_n)
        errs = [(abs(e - e_ref), abs(tc / t_ref - 1)) for e, tc in (run(v, gamma_n, f) for f in FRACTIONS)]
        row = "  ".join(f"/{round(1 / f)}: {de:.2e} {dt_:.2e}" for f, (de, dt_) in zip(FRACTIONS, errs))
        order_e = math.log(errs[0][0] / errs[-1][0]) / math.log(FRACTIONS[0] / FRACTIONS[-1])
        order_t = math.log(errs[0][1] / errs[-1][1]) / math.log(FRACTIONS[0] / FRACTIONS[-1])
        print(f"  v={v}: {row}  | order e {order_e:.2f}, order t_c {order_t:.2f}")
        assert order_t > 1.8
        assert order_e > 1.8 or errs[-1][0] < 1e-8


def test_edge_correction_makes_restitution_independent_of_the_onset_phase():
    """Where the contact begins on the step grid (set by the initial gap) changes the plain
    velocity-Verlet restitution by an error of order dt^(3/2) of either sign; with the
    edge correction the error is the smooth second-order one, the same for every phase.
    Wall impact at 5 m/s, t_ray/50, twelve gaps 0.05-0.056 R (ODE reference)."""
    v = 5.0
    e_ref, _ = reference("wall", v, GN_SW)
    gaps = 0.05 * R * (1 + 0.01 * np.arange(12))
    spread = {}
    for edge in (True, False):
        errors = np.array([wall_impact(v, GN_SW, 0.02, gap=g, edge_correction=edge)[0] / e_ref - 1 for g in gaps])
        spread[edge] = (np.abs(errors).max(), errors.std())
        print(f"\nedge correction {edge}: max |e/e_ref - 1| {spread[edge][0]:.2e}, spread over phases {spread[edge][1]:.2e}")
    assert spread[True][0] < 1e-5
    assert spread[True][1] < 1e-6
    assert spread[False][1] > 30 * spread[True][1]   # the phase dependence is real without it

"""Normal impacts (issue 2): two steel spheres head-on, and a sphere on a plane wall.

References, all independent of granrust:
* undamped: the Hertz contact time t_c = 2.868 (m*^2/(R* E*^2 v))^(1/5), E* = 3 kn/4
  (with the exact prefactor from its integral, which the rounded 2.868 is checked against);
* damped: the same force law integrated by scipy's DOP853 at rtol 1e-12
  (``helpers_core.ode_impact``).

Tolerances are a small factor (about 2-3) above the errors measured at each step, which
the assertions state.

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
def pair(v, gamma_n, fraction, kn=KN_SS):
    return pair_impact(v, gamma_n, fraction, kn=kn)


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
        t_hertz = hertz_contact_time(PAIR["meff"], PAIR["reff"], KN_SS, v, prefactor=c)
        print(f"  undamped ODE at v={v}: e-1 {e - 1:+.1e}, t_c rel. to exact Hertz {tc / t_hertz - 1:+.1e}")
        assert abs(e - 1) < 1e-11
        assert abs(tc / t_hertz - 1) < 1e-11


def undamped_contact_time_errors(kind: str, v: float, kn_scale: float = 1.0) -> tuple[float, float, float]:
    """Relative errors of the undamped contact time against the exact Hertz time: at
    t_ray/5, at t_ray/50, and of the two extrapolated to dt -> 0 as a second-order error
    (t_c(dt) = t_c + C dt^2). ``kn_scale`` multiplies the kernel's kn (not the reference's)."""
    geo, kn = (PAIR, KN_SS) if kind == "pair" else (WALL, KN_SW)
    t_hertz = hertz_contact_time(geo["meff"], geo["reff"], kn, v, prefactor=hertz_constant_exact())
    if kind == "pair":
        coarse, fine = (pair(v, 0.0, f, kn=kn_scale * kn)[1] for f in (0.2, 0.02))
    else:
        assert kn_scale == 1.0
        coarse, fine = (wall(v, 0.0, f)[1] for f in (0.2, 0.02))
    extrapolated = fine + (fine - coarse) / ((0.2 / 0.02) ** 2 - 1)
    return coarse / t_hertz - 1, fine / t_hertz - 1, extrapolated / t_hertz - 1


#: Tolerances of the undamped contact time. Measured: at t_ray/50 at most 4.8e-5 (pair at
#: 5 m/s), extrapolated at most 2e-7. A 1 % error in kn moves t_c by -0.4 % (t_c ~ kn^-2/5).
TC_FINE_TOL = 1e-4
TC_EXTRAPOLATED_TOL = 1e-6


@pytest.mark.parametrize("kind", ["pair", "wall"])
@pytest.mark.parametrize("v", SPEEDS)
def test_undamped_contact_time_matches_hertz(kind, v):
    """gamma_n = 0: the contact time at t_ray/50 within 1e-4 of the exact Hertz time, and
    the t_ray/5 and t_ray/50 times extrapolated as a second-order error within 1e-6 (so the
    error at t_ray/5, up to 5e-3, is the scheme's own and nothing else)."""
    coarse, fine, extrapolated = undamped_contact_time_errors(kind, v)
    print(f"\n{kind} v={v}: t_c rel. error at t_ray/5 {coarse:+.2e}, at t_ray/50 {fine:+.2e}, "
          f"extrapolated {extrapolated:+.2e}")
    assert abs(fine) < TC_FINE_TOL
    assert abs(extrapolated) < TC_EXTRAPOLATED_TOL


def test_undamped_contact_time_detects_a_one_percent_error_in_kn():
    """Negative control: a kernel whose kn is 1 % too large fails both checks above by far."""
    _, fine, extrapolated = undamped_contact_time_errors("pair", 1.0, kn_scale=1.01)
    print(f"\nkn x 1.01: t_c rel. error at t_ray/50 {fine:+.2e}, extrapolated {extrapolated:+.2e}")
    assert abs(fine) > 10 * TC_FINE_TOL
    assert abs(extrapolated) > 1000 * TC_EXTRAPOLATED_TOL


@pytest.mark.parametrize("v", SPEEDS)
def test_pair_damped_restitution_and_contact_time(v):
    """gamma_n = 3.1e4 (s m)^-1: |e - e_ref| < 3e-5 and t_c within 1 % at t_ray/5;
    |e - e_ref| < 5e-8 and t_c within 1e-4 at t_ray/50 (ODE reference). Measured over the
    three speeds: at t_ray/5 e up to 1.3e-5, t_c up to 4.8e-3; at t_ray/50 2.1e-8, 4.8e-5.
    1 - e_ref is 3e-4 to 7e-4, ten times the coarse tolerance: an undamped kernel fails."""
    e_ref, t_ref = reference("pair", v, GN_SS)
    print(f"\npair v={v}: 1-e_ref = {1 - e_ref:.3e}, t_ref = {t_ref:.6e} s")
    assert 1e-4 < 1 - e_ref < 1e-3  # "only a few 1e-4": the test is sensitive to damping
    for fraction, tol_e, tol_t in ((0.2, 3e-5, 0.01), (0.02, 5e-8, 1e-4)):
        e, tc = pair(v, GN_SS, fraction)
        print(f"  dt=t_ray*{fraction}: e-e_ref = {e - e_ref:+.2e}, t_c rel. error {tc / t_ref - 1:+.2e}")
        assert abs(e - e_ref) < tol_e
        assert abs(tc / t_ref - 1) < tol_t


@pytest.mark.parametrize("v", SPEEDS)
def test_wall_damped_restitution_and_contact_time(v):
    """Wall kn = 617e5 Pa, gamma_n = 1.2e7 (s m)^-1 (e ~ 0.45-0.7): e within 1.5e-3 at
    t_ray/5 and 1.5e-5 at t_ray/50; t_c within 4e-3 and 5e-5 (ODE reference). Measured over
    the three speeds: e up to 6.7e-4 and 6.0e-6, t_c up to 2.0e-3 and 2.0e-5."""
    e_ref, t_ref = reference("wall", v, GN_SW)
    print(f"\nwall v={v}: e_ref = {e_ref:.6f}, t_ref = {t_ref:.6e} s")
    assert 0.4 < e_ref < 0.8
    failures = []
    for fraction, tol_e, tol_t in ((0.2, 1.5e-3, 4e-3), (0.02, 1.5e-5, 5e-5)):
        e, tc = wall(v, GN_SW, fraction)
        rel_e, rel_t = e / e_ref - 1, tc / t_ref - 1
        print(f"  dt=t_ray*{fraction}: e rel. error {rel_e:+.2e} (tol {tol_e:.0e}), "
              f"t_c rel. error {rel_t:+.2e} (tol {tol_t:.0e})")
        if abs(rel_e) >= tol_e:
            failures.append(f"e at t_ray*{fraction}: {rel_e:+.2e}")
        if abs(rel_t) >= tol_t:
            failures.append(f"t_c at t_ray*{fraction}: {rel_t:+.2e}")
    assert not failures, "; ".join(failures)


#: Accuracy of the ODE reference's restitution (rtol 1e-12 against 1e-13, helpers_core).
E_REFERENCE_ACCURACY = 3e-12


@pytest.mark.parametrize("kind", ["pair", "wall"])
def test_damped_impact_convergence(kind):
    """Errors at t_ray/5, /10, /20, /50 with the observed order. With the edge correction
    (contacts that begin or end inside a step) the impact is second order: the observed
    order from t_ray/5 to t_ray/50 must be at least 1.8 for e and t_c, at every speed.
    The smallest error (e of a pair at 0.1 m/s and t_ray/50, 2e-9) is 600 times the
    reference's accuracy, so the order is that of the scheme, not of the reference's
    round-off; asserted, so that a finer step cannot slip below the floor unnoticed.
    Measured orders: pair e 2.15-2.78, t_c 2.00; wall e 1.99-2.05, t_c 1.98-2.04."""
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
        assert errs[-1][0] > 100 * E_REFERENCE_ACCURACY
        assert order_t > 1.8
        assert order_e > 1.8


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
    lammps = np.array([wall_impact(v, GN_SW, 0.02, gap=g, edge_correction=None, convention="lammps")[0] / e_ref - 1
                       for g in gaps])
    print(f"convention lammps: max |e/e_ref - 1| {np.abs(lammps).max():.2e}, spread over phases {lammps.std():.2e}")
    # Measured: max 6.0e-6, spread 9.7e-8 with the correction; max 2.5e-4, spread 1.7e-4
    # without; LAMMPS' rules (explicit damping, no correction) max 1.3e-3.
    assert spread[True][0] < 1e-5
    assert spread[True][1] < 3e-7
    assert spread[False][1] > 300 * spread[True][1]   # the phase dependence is real without it
    assert np.abs(lammps).max() > 100 * spread[True][0]

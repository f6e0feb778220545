"""The stability bound (``System.stable_dt``) against the measured onset of instability.

The bound claims to be velocity Verlet's limit for the stiffest contact linearised at an
overlap of 10 % of the smaller radius (species.rs). It is checked here from both sides
against the step at which a loaded contact really blows up, found by bisection:

* the contact: a steel grain resting on a stiff plane wall (10 x the steel-steel kn, so
  that the wall contact, not the grain-grain one, sets the bound) under a gravity that
  presses it to a static overlap delta_s, nudged by a velocity of 1e-6 delta_s omega;
* unstable: the oscillation about the rest position has grown past 1e-3 delta_s after 2000
  steps (or the run diverged). Near the onset the scheme's period-2 mode is the only one
  left; it grows exponentially above the onset and stays bounded (undamped) or decays
  (damped) below it.

The kernel refuses a step above its bound, and the onset at the stated overlap is the
bound itself, so the onset is measured at deeper overlaps (delta_s = 0.2 R and 0.4 R,
where it lies below the bound) and carried to 0.1 R by the Hertz law of the linearised
contact, omega ~ delta^(1/4), with the damping scaled as delta^(-1/4) so that the damping
ratio is the same at every depth: the linearised contact is then the same oscillator in
units of its period, and the onset scales exactly. The two depths must agree, which
checks the scaling on the measurements themselves.

Measured (onset at 0.1 R over the bound): undamped 1 - 3e-6 (the bound is exactly Verlet's
2/omega); damping ratio 0.1 with LAMMPS' explicit half-step damping 1 + 1.2e-4 (the bound's
formula 2 (sqrt(1 + z^2) - z)/omega is derived for it); with granrust's damping on the
end-of-step velocity 1 + 1.2e-4 too (a lone contact is then stable up to the undamped
limit 2/omega, which is its bound). The test asserts the bound is safe (below the onset, up
to the bisection's 1e-4) and at most 1e-3 below it, and fails if the bound exceeds what the
scheme tolerates. The dense-pack limit of the end-of-step damping (many contacts solved one
by one) is checked in tests/test_accuracy_stability.py.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from granrust import ContactParams, PlaneWall, SimulationDiverged, System
from helpers_core import KN_SS, MASS, R, RHO

KN_WALL = 10 * KN_SS
STATED_DEPTH = 0.1          # species.rs STABILITY_OVERLAP_FRACTION
DEPTHS = (0.2, 0.4)         # deeper loads, whose onset lies below the bound
STEPS = 2000
NUDGE = 1e-6                # initial speed in units of delta_s omega
UNSTABLE = 1e-3             # oscillation amplitude, in delta_s, taken as blown up
BISECTION_TOL = 1e-5


def omega(depth: float) -> float:
    """Angular frequency of the wall contact linearised at the overlap ``depth`` R."""
    return math.sqrt(1.5 * KN_WALL * math.sqrt(R * depth * R) / MASS)


def gamma_n_for(zeta: float, depth: float) -> float:
    """gamma_n giving the damping ratio ``zeta`` = gamma_n sqrt(R delta) / (2 omega) at ``depth``."""
    return 2.0 * zeta * omega(depth) / math.sqrt(R * depth * R)


def loaded_contact(dt: float, depth: float, zeta: float, convention: str) -> System:
    """The grain pressed onto the wall to the static overlap ``depth`` R, with the damping
    ratio ``zeta`` at that overlap (gamma_n ~ depth^-1/4 for a given ``zeta``)."""
    delta = depth * R
    g = KN_WALL * math.sqrt(R) * delta**1.5 / MASS          # weight = static Hertz force
    wall = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), tangential=False,
                     params=ContactParams(kn=KN_WALL, gamma_n=gamma_n_for(zeta, depth)))
    return System(np.array([[0.0, 0.0, R - delta]]), R, contacts=ContactParams(kn=KN_SS),
                  velocities=np.array([[0.0, 0.0, NUDGE * delta * omega(depth)]]), walls=[wall],
                  gravity=(0.0, 0.0, -g), dt=dt, densities=RHO, domain=((-0.01,) * 3, (0.01,) * 3),
                  max_initial_overlap=1.0, convention=convention, threads=1)


def bound(zeta: float, convention: str) -> float:
    """The kernel's bound for the wall contact with damping ratio ``zeta`` at the stated overlap."""
    return loaded_contact(1e-9, STATED_DEPTH, zeta, convention).stable_dt


def amplitude(dt: float, depth: float, zeta: float, convention: str) -> float:
    """Peak-to-peak height of the grain over the last quarter of the run, in delta_s."""
    s = loaded_contact(dt, depth, zeta, convention)
    z = np.empty(STEPS // 4)
    try:
        s.run(STEPS - len(z))
        for k in range(len(z)):
            s.run(1)
            z[k] = s.position[0, 2]
    except SimulationDiverged:
        return math.inf
    return float(np.ptp(z)) / (depth * R)


def onset(depth: float, zeta: float, convention: str) -> float:
    """Largest stable step at ``depth``, by bisection (to BISECTION_TOL)."""
    lo = 0.5 / omega(depth)
    hi = min(0.999 * loaded_contact(1e-9, depth, zeta, convention).stable_dt, 4.0 / omega(depth))
    assert amplitude(lo, depth, zeta, convention) < UNSTABLE <= amplitude(hi, depth, zeta, convention)
    while hi / lo - 1 > BISECTION_TOL:
        mid = math.sqrt(lo * hi)
        if amplitude(mid, depth, zeta, convention) < UNSTABLE:
            lo = mid
        else:
            hi = mid
    return lo


@functools.lru_cache(maxsize=None)
def onsets_at_stated_overlap(zeta: float, convention: str) -> tuple[float, ...]:
    """The onset measured at each of DEPTHS, carried to the stated overlap (omega ~ delta^1/4)."""
    return tuple(onset(d, zeta, convention) * (d / STATED_DEPTH) ** 0.25 for d in DEPTHS)


CASES = [  # (damping ratio at 0.1 R, convention, largest onset / bound allowed)
    (0.0, "granrust", 1 + 1e-3),
    (0.1, "lammps", 1 + 1e-3),
    (0.1, "granrust", 1 + 1e-3),
]


@pytest.mark.parametrize("zeta, convention, slack", CASES)
def test_stability_bound_is_the_measured_onset_from_both_sides(zeta, convention, slack):
    limit = bound(zeta, convention)
    measured = onsets_at_stated_overlap(zeta, convention)
    ratios = [m / limit for m in measured]
    print(f"\nzeta={zeta} {convention}: bound {limit:.6e} s (omega dt/2 = {limit * omega(STATED_DEPTH) / 2:.6f}); "
          f"onset / bound from depths {DEPTHS}: " + ", ".join(f"{r:.6f}" for r in ratios))
    assert measured[0] == pytest.approx(measured[1], rel=1e-4)      # the scaling holds
    assert min(ratios) > 1 - 1e-4                                   # safe
    assert max(ratios) < slack                                      # and not needlessly small


@pytest.mark.parametrize("zeta, convention", [case[:2] for case in CASES])
def test_a_step_just_above_the_onset_blows_up_and_just_below_does_not(zeta, convention):
    depth = DEPTHS[0]
    at_depth = onsets_at_stated_overlap(zeta, convention)[0] * (STATED_DEPTH / depth) ** 0.25
    below = amplitude(at_depth * (1 - 1e-3), depth, zeta, convention)
    above = amplitude(at_depth * (1 + 1e-3), depth, zeta, convention)
    print(f"\nzeta={zeta} {convention}: oscillation after {STEPS} steps at 0.999 / 1.001 x onset: "
          f"{below:.1e} / {above:.1e} delta_s (nudge {NUDGE:.0e})")
    assert below < 0.1 * UNSTABLE
    assert above > 10 * UNSTABLE

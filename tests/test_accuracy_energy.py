"""The energy-balance residual, a run's in-run error estimate, converges at second order.

The residual ``E(t) - E(0) - W_drive + D`` (kinetic + gravitational + Hertz elastic energy
against the drive's work and the energy dissipated by damping, friction and the tangential
springs) measures the integration error only if the tally of ``D`` is exact to the order of
the scheme: the kernel counts each contact's dissipative power on the end-of-step
velocities and integrates it by the trapezoid, as velocity Verlet applies a force half a
step on either side of its time. Each test measures the largest residual over a run, as a
fraction of the energy that went through the system, on a ladder of steps, and asserts the
observed order (second order: 4x per halving; a first-order tally gives 2x). Each checks
that its scene is in the regime it claims.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from granrust.scenes import TABLE_A1, periodic_box
from granrust.system import PlaneWall, System

R = 2e-3
T_RAY = 6.7467e-5
FRACTIONS = (0.2, 0.1, 0.05, 0.025)
SAMPLES = 40


def worst_residual(s: System, duration: float) -> tuple[float, list[float]]:
    """Largest |residual| over ``SAMPLES`` samples of a run of ``duration``, over the energy
    that went through the system by its end, and the coordination (grain-pair contacts per
    grain, 2 x touching pairs / N) at each sample."""
    chunk = max(int(round(duration / s.resolved_dt)) // SAMPLES, 1)
    worst, contacts = 0.0, []
    for _ in range(SAMPLES):
        s.run(chunk)
        eb = s.observe("energy_balance")
        worst = max(worst, abs(eb["residual"]))
        contacts.append(2 * s.contact_count() / s.n)
    through = abs(eb["drive_work"]) + abs(eb["dissipated"])
    assert through > 0
    return worst / through, contacts


def observed_orders(errors: list[float]) -> np.ndarray:
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:]))


def report(name: str, errors: list[float]) -> None:
    print(f"\n{name}: residual / throughput at dt = {FRACTIONS} t_ray: "
          + ", ".join(f"{e:.2e}" for e in errors) + "; orders " + ", ".join(f"{o:.2f}" for o in observed_orders(errors)))


def oblique_wall_impact(fraction: float) -> System:
    """A steel grain hitting the table A.1 wall at 1 m/s, 45 degrees from the normal."""
    v = 1.0 / math.sqrt(2.0)
    return System(np.array([[0.0, 0.0, R + 2e-5]]), R, contacts=TABLE_A1.grain, velocities=np.array([[v, 0.0, -v]]),
                  gravity=(0.0, 0.0, 0.0), walls=[PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=TABLE_A1.wall)],
                  domain=((-0.05, -0.05, -0.002), (0.05, 0.05, 0.05)), dt=fraction * T_RAY, track_energy=True)


def test_residual_of_an_oblique_wall_impact_is_second_order():
    """Sampled through the contact (about 0.3 ms) and after it; sliding, then rolling."""
    errors = []
    for fraction in FRACTIONS:
        s = oblique_wall_impact(fraction)
        error, _ = worst_residual(s, 5e-4)
        assert s.velocity[0, 2] > 0 and np.abs(s.omega).max() > 0, "the grain must rebound spinning"
        errors.append(error)
    report("45-degree wall impact", errors)
    assert errors[0] < 2e-2
    assert np.all(observed_orders(errors) > 1.7)


def frictional_gas(fraction: float) -> System:
    """216 spinning steel grains (table A.1) colliding in a periodic box, no gravity."""
    rng = np.random.default_rng(3)
    n_side = 6
    length = n_side * 2.6 * R
    sites = (np.arange(n_side) + 0.5) * length / n_side
    pos = np.array(np.meshgrid(sites, sites, sites, indexing="ij")).reshape(3, -1).T
    return System(pos, R, contacts=TABLE_A1.grain, velocities=rng.normal(0, 0.5, pos.shape),
                  omegas=rng.normal(0, 200.0, pos.shape), gravity=(0.0, 0.0, 0.0), periodic=(True, True, True),
                  domain=((0, 0, 0), (length, length, length)), dt=fraction * T_RAY, track_energy=True)


def test_residual_of_a_frictional_gas_is_second_order():
    errors = []
    for fraction in FRACTIONS:
        s = frictional_gas(fraction)
        error, contacts = worst_residual(s, 0.02)
        errors.append(error)
    report("frictional gas", errors)
    eb = s.observe("energy_balance")
    assert eb["dissipated"] > 0.1 * eb["kinetic"], "the gas must lose a good part of its energy in collisions"
    assert np.mean(contacts) > 0.05
    assert errors[0] < 0.1
    assert np.all(observed_orders(errors) > 1.8)


@functools.lru_cache(maxsize=None)
def settled_bed() -> tuple[np.ndarray, float]:
    """200 grains poured into a 2 x 2 cm periodic box (table A.1) and settled, and the
    packing's coordination."""
    s = periodic_box(200, drive="static", size=(0.02, 0.02), seed=3, params=TABLE_A1).system
    return s.position, 2 * s.contact_count() / s.n


def test_residual_of_a_vibrated_frictional_bed_is_second_order():
    """The settled bed (coordination 4.7) on the plate vibrating at Gamma = 3, 200 Hz (the
    thesis' frequency), over 8 periods: it stays in contact with itself and the plate
    (coordination 2.3 on average, never below 0.8; the old tally measured order 1 here)
    while its frictional contacts slide and roll."""
    positions, packed = settled_bed()
    assert packed > 4.0, f"the poured packing must be dense: coordination {packed:.2f}"
    errors = []
    for fraction in FRACTIONS:
        s = periodic_box(200, 3.0, 200.0, drive="cos", size=(0.02, 0.02), seed=3, params=TABLE_A1,
                         positions=positions, dt=fraction * T_RAY, track=["energy_balance"]).system
        error, contacts = worst_residual(s, 0.04)
        errors.append(error)
        assert np.mean(contacts) > 2.0 and min(contacts) > 0.5, f"coordination: {np.mean(contacts):.2f}"
    report("vibrated bed", errors)
    eb = s.observe("energy_balance")
    assert eb["drive_work"] > 0 and eb["dissipated"] > 0.5 * eb["drive_work"]
    assert errors[0] < 1e-2
    assert np.all(observed_orders(errors) > 1.8)

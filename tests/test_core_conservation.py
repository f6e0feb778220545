"""Conservation laws (issue 2): momentum of a colliding frictional cloud, energy of a dense
elastic periodic box. References: the conservation laws themselves."""
from __future__ import annotations

import functools

import numpy as np

from granrust import ContactParams, System
from granrust.system import STEEL_STEEL
from helpers_core import KN_SS, R, RHO, fcc_lattice


# ---------------------------------------------------------------------------------------
# Momentum of a cloud of frictional spheres
# ---------------------------------------------------------------------------------------
N_CLOUD = 256
CLOUD_STEPS = 10_000
CHUNK = 50
#: Steel-steel of table A.1 with gamma_n raised 100x (e ~ 0.9), so that the colliding cloud
#: forms a cluster with many sustained frictional contacts.
CLOUD_CONTACT = ContactParams(kn=153e6, kt=190e6, gamma_n=3.1e6, gamma_t=9.3e3, mu=0.5)


def cloud(edge_correction: bool = True) -> System:
    """256 frictional steel grains (CLOUD_CONTACT: damping, friction mu = 0.5),
    radii 1.6-2.4 mm, random non-overlapping positions in a ball (volume fraction ~0.2),
    converging velocities plus noise, a bulk drift and random spins; no walls, no gravity.
    The cloud is off the origin so that the orbital part about the origin is non-trivial.
    ``edge_correction=False`` leaves out the impulse correction of contacts that begin or end
    within a step, for the force reconstruction below (it models the plain contact law)."""
    rng = np.random.default_rng(7)
    radii = R * rng.uniform(0.8, 1.2, N_CLOUD)
    # Jittered cubic lattice (spacing 2.7 R, jitter +-0.1 R: no overlaps), the N_CLOUD
    # sites closest to the centre: a roughly spherical cloud at volume fraction ~0.2.
    k = np.arange(-5, 6)
    sites = np.stack(np.meshgrid(k, k, k, indexing="ij"), -1).reshape(-1, 3) * 2.7 * R
    sites = sites[np.argsort(np.linalg.norm(sites, axis=1), kind="stable")][:N_CLOUD]
    pos = sites + rng.uniform(-0.1, 0.1, sites.shape) * R
    ball = np.linalg.norm(pos, axis=1).max()
    centre = np.array([0.01, -0.02, 0.005])
    vel = -2.0 * pos / ball + rng.normal(0, 0.1, pos.shape) + np.array([0.05, -0.02, 0.03])
    omega = rng.normal(0, 100.0, pos.shape)
    return System(pos + centre, radii, contacts=CLOUD_CONTACT, velocities=vel, omegas=omega, densities=RHO,
                  gravity=(0.0, 0.0, 0.0), domain=((-0.3, -0.3, -0.3), (0.3, 0.3, 0.3)),
                  edge_correction=edge_correction)


def tangential_forces(s: System):
    """Per-contact forces recovered from the per-grain forces and torques.

    The normal and tangential forces (3 unknowns per contact; the normal one depends on
    the contact's history through its damping) are the least-squares solution of the 6N
    force and torque balances, with the contact-point arms R - delta/2.
    Returns (pairs, normals, deltas, f_t, relative residual, rank-deficit)."""
    x, f, tq = s.position, s.force, s.torque
    r = s.radius
    d = x[:, None, :] - x[None, :, :]
    dist = np.linalg.norm(d, axis=2)
    i_idx, j_idx = np.nonzero(np.triu(dist < r[:, None] + r[None, :], k=1))
    n = d[i_idx, j_idx] / dist[i_idx, j_idx][:, None]
    delta = r[i_idx] + r[j_idx] - dist[i_idx, j_idx]
    # Tangent basis per contact.
    a = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(n, t1)
    c = len(i_idx)
    nn = s.n
    A = np.zeros((6 * nn, 3 * c))
    for k, (i, j) in enumerate(zip(i_idx, j_idx)):
        arm_i, arm_j = r[i] - delta[k] / 2, r[j] - delta[k] / 2
        A[3 * i:3 * i + 3, 3 * k] = n[k]
        A[3 * j:3 * j + 3, 3 * k] = -n[k]
        for b, t in enumerate((t1[k], t2[k])):
            col = 3 * k + 1 + b
            A[3 * i:3 * i + 3, col] = t
            A[3 * j:3 * j + 3, col] = -t
            nxt = np.cross(n[k], t)
            A[3 * nn + 3 * i:3 * nn + 3 * i + 3, col] = -arm_i * nxt
            A[3 * nn + 3 * j:3 * nn + 3 * j + 3, col] = -arm_j * nxt
    rhs_f = f
    rhs = np.concatenate([rhs_f.ravel(), tq.ravel()])
    coef, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    rank = np.linalg.matrix_rank(A)
    resid = np.linalg.norm(A @ coef - rhs) / np.linalg.norm(rhs)
    ft = coef[1::3, None] * t1 + coef[2::3, None] * t2
    return (i_idx, j_idx), n, delta, ft, resid, 3 * c - rank


@functools.lru_cache(maxsize=None)
def cloud_run(edge_correction: bool = True):
    s = cloud(edge_correction)
    mass, rad = s.mass, s.radius
    inertia = 0.4 * mass * rad**2

    def scales():
        v, w, x = s.velocity, s.omega, s.unwrapped_position
        p_scale = np.sum(mass * np.linalg.norm(v, axis=1))
        l_scale = np.sum(mass * np.linalg.norm(np.cross(x, v), axis=1)) + np.sum(inertia * np.linalg.norm(w, axis=1))
        return p_scale, l_scale

    p0, l_orb0, l_spin0 = (np.array(a) for a in s.momentum())
    p_scale, l_scale = scales()
    history, contacts, imbalance = [], [], []
    for _ in range(CLOUD_STEPS // CHUNK):
        s.run(CHUNK)
        p, lo, ls = (np.array(a) for a in s.momentum())
        history.append((np.linalg.norm(p - p0) / p_scale, np.linalg.norm(lo + ls - l_orb0 - l_spin0) / l_scale))
        contacts.append(s.contact_count())
        if contacts[-1] >= 50 and len(imbalance) < 4:
            _, n, delta, ft, resid, deficit = tangential_forces(s)
            # Torque the R_i rule adds to the system: sum over contacts of -delta n x f_t.
            extra = -np.sum(delta[:, None] * np.cross(n, ft), axis=0)
            imbalance.append((np.linalg.norm(extra), resid, deficit, np.abs(ft).max()))
    return s, np.array(history), contacts, imbalance, (p_scale, l_scale), np.linalg.norm(l_orb0 + l_spin0)


def test_cloud_conserves_linear_and_angular_momentum():
    s, hist, contacts, _, (p_scale, l_scale), l0 = cloud_run()
    print(f"\ncloud N={s.n}: contacts per sample max {max(contacts)}, mean {np.mean(contacts):.1f}; "
          f"|L0|/L_scale {l0 / l_scale:.2f}; max rel. error of P {hist[:, 0].max():.2e}, "
          f"of L (orbital + spin) {hist[:, 1].max():.2e} over {CLOUD_STEPS} steps")
    assert s.step == CLOUD_STEPS
    assert max(contacts) > 100, "the cloud must be dense enough for many simultaneous contacts"
    assert np.any(np.abs(s.omega) > 0)
    assert hist[:, 0].max() < 1e-12
    assert hist[:, 1].max() < 1e-12


def test_tangential_force_at_radius_would_break_angular_momentum():
    """From the recorded contacts: the R_i rule adds a torque -sum delta n x f_t; its angular
    impulse over a single step already exceeds the 1e-12 tolerance of the test above."""
    s, _, _, imbalance, (_, l_scale), _ = cloud_run(edge_correction=False)
    assert imbalance, "no dense sample to analyse"
    for torque, resid, deficit, ftmax in imbalance:
        per_step = torque * s.resolved_dt / l_scale
        print(f"\nreconstruction residual {resid:.1e} (rank deficit {deficit}); max |f_t| {ftmax:.2e} N; "
              f"R_i-rule torque {torque:.2e} N m -> angular impulse per step / L_scale {per_step:.2e}")
        assert resid < 1e-8 and deficit == 0   # the contact-point arms explain the torques
        assert per_step > 1e-11                # ten times the tolerance, in one step


# ---------------------------------------------------------------------------------------
# Energy of a dense, elastic, frictionless periodic box
# ---------------------------------------------------------------------------------------
ENERGY_STEPS = 100_000
SAMPLES = 200
#: m/s per component: the speed of grains in the bulk of the thesis' dense vibrated packings
#: (the plate itself moves at A 2 pi f = Gamma g / (2 pi f) = 0.31 m/s at Gamma = 40, 200 Hz).
#: The per-collision energy error grows with the impact speed. Measured max drift over 1e5
#: steps at t_ray/5: 2.1e-4 (0.05 m/s), 4.6e-4 (0.1 m/s), 8.8e-4 (0.3 m/s); without the
#: edge correction of contacts that begin or end inside a step, 7.6e-4 already at 0.05 m/s
#: and 1.6e-3 at 0.1 m/s.
SIGMA_V = 0.1


def dense_box(fraction: float) -> System:
    """144 grains (FCC sites of 3x3x4 cells), radii 1.9-2.1 mm, volume fraction 0.6,
    periodic on all axes, Gaussian velocities (SIGMA_V per component, zero mean), kn of
    steel, no damping, no friction, no gravity."""
    rng = np.random.default_rng(11)
    nc = (3, 3, 4)
    radii = R * rng.uniform(0.95, 1.05, 4 * np.prod(nc))
    a = (np.sum(4 / 3 * np.pi * radii**3) / 0.6 / np.prod(nc)) ** (1 / 3)
    vel = rng.normal(0, SIGMA_V, (len(radii), 3))
    vel -= vel.mean(axis=0)
    return System(fcc_lattice(nc, a), radii, contacts=ContactParams(kn=KN_SS), velocities=vel, densities=RHO,
                  gravity=(0.0, 0.0, 0.0), domain=((0, 0, 0), tuple(np.array(nc) * a)), periodic=(True,) * 3,
                  dt_fraction=fraction)


def energy_series(fraction: float, steps: int):
    s = dense_box(fraction)
    e, contacts = [], []
    for k in range(SAMPLES + 1):
        if k:
            s.run(steps // SAMPLES)
        kt, kr = s.kinetic_energy()
        en, et = s.elastic_energy()
        e.append(kt + kr + en + et)
        contacts.append(s.contact_count())
    e = np.array(e)
    return (e - e[0]) / e[0], contacts


def test_energy_drift_of_dense_elastic_box():
    """dt = t_ray/5 over 1e5 steps: max |E(t) - E(0)|/E(0) < 1e-3. Then dt/2 over the same
    time (2e5 steps): the error shrinks about fourfold. Because the error is a random walk
    of per-collision errors, the fourfold test uses the rms energy increment between
    samples (200 windows), which is a stable statistic; the max drift ratio is printed."""
    d1, c1 = energy_series(0.2, ENERGY_STEPS)
    d2, c2 = energy_series(0.1, 2 * ENERGY_STEPS)
    inc1, inc2 = np.sqrt(np.mean(np.diff(d1) ** 2)), np.sqrt(np.mean(np.diff(d2) ** 2))
    print(f"\nbox N=144 phi=0.6: contacts per sample mean {np.mean(c1):.1f}; "
          f"dt=t_ray/5: max drift {np.abs(d1).max():.2e}, final {d1[-1]:+.2e}; "
          f"dt=t_ray/10: max drift {np.abs(d2).max():.2e}, final {d2[-1]:+.2e}; "
          f"ratio of max {np.abs(d1).max() / np.abs(d2).max():.2f}, of rms increments {inc1 / inc2:.2f}")
    assert min(c1[1:]) > 0 and np.mean(c1) > 10, "contacts must be sustained"
    assert 3.0 < inc1 / inc2 < 6.0
    assert np.abs(d1).max() < 1e-3

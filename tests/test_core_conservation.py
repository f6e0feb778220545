"""Conservation laws (issue 2): momentum of a colliding frictional cloud in free space and
of a dense frictional packing spun in a frictionless cylinder (sustained contacts), energy
of a dense elastic periodic box. References: the conservation laws themselves. Each scene
asserts the regime it stands for, in contacts per grain (touching pairs / N, half the
coordination number) over the run.
"""
from __future__ import annotations

import functools

import numpy as np

from granrust import ContactParams, System
from granrust.system import STEEL_STEEL, CylinderWall
from helpers_core import KN_SS, KN_SW, R, RHO, contacts_per_grain, fcc_lattice


# ---------------------------------------------------------------------------------------
# Momentum of a colliding cloud of frictional spheres (free space: every component)
# ---------------------------------------------------------------------------------------
N_CLOUD = 256
CLOUD_STEPS = 10_000
CHUNK = 50
#: Steel-steel of table A.1 with gamma_n raised 100x (e ~ 0.9). The converging cloud meets in
#: a burst of up to 175 simultaneous frictional contacts (0.7 per grain), then rebounds and
#: disperses: its contacts are brief collisions (sustained ones: the centrifuge below).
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
def cloud_run(edge_correction: bool = True, reconstruct: bool = False):
    """The cloud's momentum errors every CHUNK steps; with ``reconstruct``, the tangential
    forces of its first four samples with 50 contacts or more (a least-squares solve each)."""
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
        if reconstruct and contacts[-1] >= 50 and len(imbalance) < 4:
            _, n, delta, ft, resid, deficit = tangential_forces(s)
            # Torque the R_i rule adds to the system: sum over contacts of -delta n x f_t.
            extra = -np.sum(delta[:, None] * np.cross(n, ft), axis=0)
            imbalance.append((np.linalg.norm(extra), resid, deficit, np.abs(ft).max()))
    return s, np.array(history), contacts, imbalance, (p_scale, l_scale), np.linalg.norm(l_orb0 + l_spin0)


#: Relative momentum error allowed: round-off (measured: cloud P 1e-16, L 2.3e-14; centrifuge
#: P_z 2e-15, L_z 2e-15).
MOMENTUM_TOL = 1e-13


def test_cloud_conserves_linear_and_angular_momentum():
    s, hist, contacts, _, (p_scale, l_scale), l0 = cloud_run()
    print(f"\ncloud N={s.n}: contacts per sample max {max(contacts)}, mean {np.mean(contacts):.1f}; "
          f"|L0|/L_scale {l0 / l_scale:.2f}; max rel. error of P {hist[:, 0].max():.2e}, "
          f"of L (orbital + spin) {hist[:, 1].max():.2e} over {CLOUD_STEPS} steps")
    assert s.step == CLOUD_STEPS
    assert max(contacts) > 100, "the cloud must collide with many simultaneous contacts"
    assert np.any(np.abs(s.omega) > 0)
    assert hist[:, 0].max() < MOMENTUM_TOL
    assert hist[:, 1].max() < MOMENTUM_TOL


def test_tangential_force_at_radius_would_break_angular_momentum():
    """From the recorded contacts: the R_i rule adds a torque -sum delta n x f_t; its angular
    impulse over a single step already exceeds the 1e-12 tolerance of the test above."""
    s, _, _, imbalance, (_, l_scale), _ = cloud_run(edge_correction=False, reconstruct=True)
    assert imbalance, "no dense sample to analyse"
    for torque, resid, deficit, ftmax in imbalance:
        per_step = torque * s.resolved_dt / l_scale
        print(f"\nreconstruction residual {resid:.1e} (rank deficit {deficit}); max |f_t| {ftmax:.2e} N; "
              f"R_i-rule torque {torque:.2e} N m -> angular impulse per step / L_scale {per_step:.2e}")
        assert resid < 1e-8 and deficit == 0   # the contact-point arms explain the torques
        assert per_step > 1e-11                # ten times the tolerance, in one step


# ---------------------------------------------------------------------------------------
# Momentum of a dense frictional packing with sustained contacts: a centrifuge
# ---------------------------------------------------------------------------------------
#: Rotation of the centrifuge, rad/s: 420 g at the wall, which keeps the packing pressed
#: together (overlaps up to 1.5 % of R between grains) with noise in velocity and spin.
SPIN = 400.0
CENTRIFUGE_CELLS = 2.3      # cylinder radius in FCC cells
SPIN_UP_STEPS = 2_000
CENTRIFUGE_STEPS = 10_000


def centrifuge(convention: str = "granrust") -> System:
    """208 frictional steel grains (table A.1) on the FCC sites (nearest neighbours
    touching) inside a frictionless vertical cylinder of radius 13 R, periodic along its
    axis, no gravity, turning at SPIN about the axis with noise (0.1 m/s, 100 rad/s) and an
    axial drift: the rotation presses them onto the wall into a dense packing whose
    contacts last. The wall pushes along the radius and the axis is periodic, so nothing
    exerts an axial force or torque: P_z and L_z (orbital + spin) are conserved exactly."""
    rng = np.random.default_rng(5)
    a = 2 * np.sqrt(2) * R
    rows = int(np.ceil(2 * CENTRIFUGE_CELLS)) + 1
    sites = fcc_lattice((rows, rows, 4), a) - np.array([rows * a / 2, rows * a / 2, 0.0])
    radius = CENTRIFUGE_CELLS * a
    pos = sites[np.hypot(sites[:, 0], sites[:, 1]) <= radius - R]
    vel = rng.normal(0, 0.1, pos.shape) + np.array([0.0, 0.0, 0.05])
    vel[:, :2] += SPIN * np.column_stack([-pos[:, 1], pos[:, 0]])
    wall = CylinderWall(radius=radius, params=ContactParams(kn=KN_SW), tangential=False)
    return System(pos, R, contacts=STEEL_STEEL, velocities=vel, omegas=rng.normal(0, 100.0, pos.shape),
                  densities=RHO, walls=[wall], gravity=(0.0, 0.0, 0.0), periodic=(False, False, True),
                  domain=((-radius - 2 * R, -radius - 2 * R, 0.0), (radius + 2 * R, radius + 2 * R, 4 * a)),
                  convention=convention)


def axial_momenta(s: System) -> tuple[float, float]:
    p, l_orbital, l_spin = s.momentum()
    return float(p[2]), float(l_orbital[2] + l_spin[2])


@functools.lru_cache(maxsize=None)
def centrifuge_run(convention: str = "granrust"):
    """Relative errors of P_z and L_z and the contacts per grain, every CHUNK steps after
    the spin-up (the packing forms against the wall in the first SPIN_UP_STEPS)."""
    s = centrifuge(convention)
    s.run(SPIN_UP_STEPS)
    m, v, x, w = s.mass, s.velocity, s.unwrapped_position, s.omega
    p_scale = np.sum(m * np.abs(v[:, 2]))
    l_scale = np.sum(m * np.abs(x[:, 0] * v[:, 1] - x[:, 1] * v[:, 0]) + 0.4 * m * R**2 * np.abs(w[:, 2]))
    p0, l0 = axial_momenta(s)
    errors, contacts = [], []
    for _ in range(CENTRIFUGE_STEPS // CHUNK):
        s.run(CHUNK)
        p, l = axial_momenta(s)
        errors.append((abs(p - p0) / p_scale, abs(l - l0) / l_scale))
        contacts.append(contacts_per_grain(s))
    return s, np.array(errors), np.array(contacts), (p0 / p_scale, l0 / l_scale)


def test_centrifuge_with_sustained_frictional_contacts_conserves_axial_momenta():
    s, errors, contacts, (p0, l0) = centrifuge_run()
    print(f"\ncentrifuge N={s.n}: contacts per grain min {contacts.min():.2f}, mean {contacts.mean():.2f}; "
          f"P_z0 / scale {p0:.2f}, L_z0 / scale {l0:.2f}; max rel. error of P_z {errors[:, 0].max():.1e}, "
          f"of L_z {errors[:, 1].max():.1e} over {CENTRIFUGE_STEPS} steps")
    # Measured: 2.0-2.3 touching pairs per grain in every sample (coordination about 4.5).
    assert contacts.min() > 1.8, "the packing must hold many contacts all along the run"
    assert np.abs(s.torque).max() > 0
    assert np.all(errors < MOMENTUM_TOL)


def test_centrifuge_breaks_angular_momentum_with_the_lammps_lever_arm():
    """Negative control: with LAMMPS' legacy rule (tangential force at R instead of
    R - delta/2) the same run loses L_z conservation by far (measured 1.5e-3), while P_z holds."""
    _, errors, contacts, _ = centrifuge_run("lammps")
    print(f"\ncentrifuge, convention lammps: max rel. error of P_z {errors[:, 0].max():.1e}, of L_z {errors[:, 1].max():.1e}")
    assert contacts.min() > 2.0
    assert errors[:, 0].max() < MOMENTUM_TOL
    assert errors[:, 1].max() > 1e6 * MOMENTUM_TOL


# ---------------------------------------------------------------------------------------
# Energy of a dense, elastic, frictionless periodic box
# ---------------------------------------------------------------------------------------
ENERGY_STEPS = 25_000
#: Many samples: the energy error of sustained contacts is a bounded fluctuation, whose rms
#: the ratio below compares (within about 3 % at 1000 samples, 10 % at 200).
SAMPLES = 1000
#: m/s per component: the speed of grains in the bulk of the thesis' dense vibrated packings
#: (the plate itself moves at A 2 pi f = Gamma g / (2 pi f) = 0.31 m/s at Gamma = 40, 200 Hz).
SIGMA_V = 0.1
#: Nearest-neighbour distance of the lattice, in R: below most radius sums (1.98-2.02 R),
#: so that seven in eight lattice neighbours overlap (by up to 3 % of R).
NEAREST = 1.99


def dense_box(fraction: float) -> System:
    """144 grains on FCC sites (3x3x4 cells) at a nearest-neighbour distance of 1.99 R,
    radii 1.98-2.02 mm: a compressed packing, about 5 contacts per grain (coordination
    10); periodic on all axes, Gaussian velocities (SIGMA_V per component, zero mean), kn of
    steel, no damping, no friction, no gravity."""
    rng = np.random.default_rng(11)
    nc = (3, 3, 4)
    radii = R * rng.uniform(0.99, 1.01, 4 * np.prod(nc))
    a = NEAREST * R * np.sqrt(2)
    vel = rng.normal(0, SIGMA_V, (len(radii), 3))
    vel -= vel.mean(axis=0)
    return System(fcc_lattice(nc, a), radii, contacts=ContactParams(kn=KN_SS), velocities=vel, densities=RHO,
                  gravity=(0.0, 0.0, 0.0), domain=((0, 0, 0), tuple(np.array(nc) * a)), periodic=(True,) * 3,
                  dt_fraction=fraction, max_initial_overlap=0.05)


def energy_series(fraction: float, steps: int):
    s = dense_box(fraction)
    e, contacts = [], []
    for k in range(SAMPLES + 1):
        if k:
            s.run(steps // SAMPLES)
        kt, kr = s.kinetic_energy()
        en, et = s.elastic_energy()
        e.append(kt + kr + en + et)
        contacts.append(contacts_per_grain(s))
    e = np.array(e)
    return (e - e[0]) / e[0], np.array(contacts)


def test_energy_drift_of_dense_elastic_box():
    """dt = t_ray/5 over 25000 steps (0.34 s): max |E(t) - E(0)|/E(0) < 2.5e-3 (measured
    1.1e-3). Then dt/2 over the same time: the error shrinks fourfold (second order). With
    contacts that last, the error is mostly the bounded fluctuation of velocity Verlet on
    the stiff contacts (plus the random walk of the contacts that open and close): the
    fourfold test compares the rms energy increment between samples, a stable statistic
    (measured 3.9; a first-order error would give 2)."""
    d1, c1 = energy_series(0.2, ENERGY_STEPS)
    d2, c2 = energy_series(0.1, 2 * ENERGY_STEPS)
    inc1, inc2 = np.sqrt(np.mean(np.diff(d1) ** 2)), np.sqrt(np.mean(np.diff(d2) ** 2))
    print(f"\nbox N=144: contacts per grain min {min(c1.min(), c2.min()):.2f}, mean {c1.mean():.2f}; "
          f"dt=t_ray/5: max drift {np.abs(d1).max():.2e}, final {d1[-1]:+.2e}; "
          f"dt=t_ray/10: max drift {np.abs(d2).max():.2e}, final {d2[-1]:+.2e}; "
          f"ratio of max {np.abs(d1).max() / np.abs(d2).max():.2f}, of rms increments {inc1 / inc2:.2f}")
    # Measured: 4.8-5.1 contacts per grain in every sample of both runs.
    assert min(c1.min(), c2.min()) > 4.5, "the box must stay dense all along the run"
    assert 3.3 < inc1 / inc2 < 4.8
    assert np.abs(d1).max() < 2.5e-3

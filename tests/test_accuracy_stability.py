"""Stability catalogue: stiff and extreme cases either run with a bounded, correct energy
residual (no NaN, no silent energy growth) or are refused before the first step with a
message that names the numbers.

Each bed case runs a small frictional bed on a vibrating plate in a periodic box at the
default step (0.2 t_ray) and checks the residual of the energy balance against the
energy that went through the system, and that the bed did move.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from granrust import accuracy
from granrust.errors import SceneError
from granrust.scenes import TABLE_A1, TABLE_A3, ConeCylinder
from granrust.system import ContactParams, PlaneWall, SineMotion, System

R = 2e-3
MASS = 8000.0 * 4.0 / 3.0 * math.pi * R**3


def bed(grain: ContactParams, wall: ContactParams, gamma: float = 3.0, freq: float = 200.0, **kwargs) -> System:
    """256 grains in four staggered layers, thrown at 0.3 m/s and spinning, on a plate
    vibrating at ``gamma``, ``freq``: they collide, slide and roll."""
    rng = np.random.default_rng(11)
    n_side, layers = 8, 4
    length = n_side * 2.1 * R
    sites = (np.arange(n_side) + 0.5) * length / n_side
    pos = np.array([((x + (k % 2) * 1.05 * R) % length, (y + (k % 2) * 1.05 * R) % length, R * 1.01 + k * 1.8 * R)
                    for k in range(layers) for x in sites for y in sites], dtype=float)
    pos[:, :2] += rng.uniform(-5e-5, 5e-5, (len(pos), 2))
    plate = PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=wall, driven=True)
    return System(pos, R, contacts=grain, walls=[plate], drive=SineMotion.from_gamma(gamma, freq), periodic=(True, True, False), velocities=rng.normal(0, 0.3, pos.shape),
                  omegas=rng.normal(0, 100.0, pos.shape), domain=((0, 0, -0.01), (length, length, 0.5)), track_energy=True,
                  **kwargs)


def run_bed(s: System, duration: float) -> tuple[float, float]:
    """Largest |residual| / throughput over the run, and the largest grain speed."""
    worst, fastest = 0.0, 0.0
    steps = int(round(duration / s.resolved_dt))
    for _ in range(20):
        s.run(steps // 20)
        eb = s.observe("energy_balance")
        worst = max(worst, abs(eb["residual"]))
        fastest = max(fastest, float(np.abs(s.velocity).max()))
        assert np.all(np.isfinite(s.position))
    through = abs(eb["drive_work"]) + abs(eb["dissipated"])
    assert through > 0
    return worst / through, fastest


def assert_bounded_and_second_order(name: str, make, duration: float = 0.02) -> None:
    """The bed runs at the default step with a bounded residual, and the residual is the
    integration error it claims to be: it falls at second order at half the step."""
    (coarse, fastest), (fine, _) = (run_bed(make(fraction), duration) for fraction in (0.2, 0.1))
    print(f"\n{name}: residual {coarse:.1e} at 0.2 t_ray, {fine:.1e} at 0.1 t_ray; fastest grain {fastest:.2f} m/s")
    assert fastest > 0.1, "the bed must move"
    assert coarse < 0.1
    assert coarse / fine > 3.5


def test_real_steel_runs_at_its_rayleigh_time():
    """Y = 210 GPa (not the thesis' softened 210 MPa): t_ray about 2.1 us."""
    steel = ContactParams.from_materials(210e9, 0.293, gamma_n=TABLE_A1.grain.gamma_n, gamma_t=TABLE_A1.grain.gamma_t, mu=0.5)
    wall = ContactParams.from_materials(210e9, 0.293, gamma_n=TABLE_A1.wall.gamma_n, gamma_t=TABLE_A1.wall.gamma_t, mu=0.5)
    assert 1.9e-6 < bed(steel, wall, material=(210e9, 0.293)).resolved_dt / 0.2 < 2.3e-6
    assert_bounded_and_second_order("real steel", lambda f: bed(steel, wall, material=(210e9, 0.293), dt_fraction=f), 0.005)


@pytest.mark.parametrize("gamma, freq", [(100.0, 200.0), (3.0, 50.0)])
def test_violent_and_gentle_drives(gamma, freq):
    assert_bounded_and_second_order(f"Gamma {gamma} at {freq} Hz",
                                    lambda f: bed(TABLE_A1.grain, TABLE_A1.wall, gamma, freq, dt_fraction=f))


@pytest.mark.parametrize("mu", [0.0, 1.0])
def test_frictionless_and_high_friction(mu):
    """With mu = 1 and spinning grains the default step's residual is about 5 %: a real
    step error of sliding contacts, which the residual reports (it falls 7x per halving)."""
    grain, wall = (dataclasses.replace(p, mu=mu) for p in (TABLE_A1.grain, TABLE_A1.wall))
    assert_bounded_and_second_order(f"mu = {mu}", lambda f: bed(grain, wall, dt_fraction=f))


def test_table_a3_damping_at_the_thesis_step():
    """gamma_n = 2.9e8 (the top of table A.3's range) with walls at dt = 1.35e-5 s runs
    (the end-of-step damping's dense-pack limit is 1.7e-5 s there); twice that damping is
    refused, naming the step and the bound."""
    strong = [dataclasses.replace(p, gamma_n=2.9e8) for p in (TABLE_A3.grain, TABLE_A3.wall)]
    assert_bounded_and_second_order("gamma_n = 2.9e8", lambda f: bed(*strong, dt=f / 0.2 * 1.35e-5))
    stronger = [dataclasses.replace(p, gamma_n=6e8) for p in (TABLE_A3.grain, TABLE_A3.wall)]
    with pytest.raises(SceneError, match=r"dt = 1.35.*e-5 s is above the stability bound 8\.3"):
        bed(*stronger, dt=1.35e-5)


def test_a_step_twice_the_bound_is_refused():
    stable = bed(TABLE_A1.grain, TABLE_A1.wall).stable_dt
    with pytest.raises(SceneError, match="above the stability bound"):
        bed(TABLE_A1.grain, TABLE_A1.wall, dt=2 * stable)


@pytest.mark.parametrize("contact, reff, meff", [("grains", R / 2, MASS / 2), ("wall", R, MASS)])
def test_ten_metres_per_second_impacts(contact, reff, meff):
    """At 10 m/s the overlap reaches about a fifth of the radius, twice the overlap the
    stability bound is linearised at; the default step still gives the restitution and
    contact time of the force law (scipy reference)."""
    params = TABLE_A1.grain if contact == "grains" else TABLE_A1.wall
    dt = 0.2 * 6.7467e-5
    e, t_c = accuracy.impact(params, reff, meff, 10.0, dt, "granrust")
    e_ref, tc_ref = accuracy.impact_reference(params, reff, meff, 10.0)
    peak = (5 * meff * 100.0 / (4 * params.kn * math.sqrt(reff))) ** 0.4   # undamped peak overlap
    print(f"\n10 m/s {contact}: peak overlap ~{peak / R:.2f} R; e {e:.5f} (ref {e_ref:.5f}), t_c error {t_c / tc_ref - 1:.1e}")
    assert peak > 0.15 * R
    assert abs(e - e_ref) < 2e-3
    assert abs(t_c / tc_ref - 1) < 1e-2


def test_radius_ratio_ten():
    """A 0.2 mm grain hits a 2 mm one head-on at 1 m/s: the step follows the small grain's
    Rayleigh time, momentum is conserved and the restitution is the force law's."""
    r_small = R / 10
    pos = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, R + r_small + 1e-6]])
    s = System(pos, np.array([R, r_small]), velocities=np.array([[0, 0, 0], [0, 0, -1.0]]), contacts=TABLE_A1.grain,
               gravity=(0, 0, 0), domain=((-0.01, -0.01, -0.01), (0.01, 0.01, 0.01)))
    p0 = (s.mass[:, None] * s.velocity).sum(axis=0)
    s.run(int(round(5e-5 / s.resolved_dt)) * 4)
    p1 = (s.mass[:, None] * s.velocity).sum(axis=0)
    m1, m2 = s.mass
    meff, reff = m1 * m2 / (m1 + m2), R * r_small / (R + r_small)
    e_ref, _ = accuracy.impact_reference(TABLE_A1.grain, reff, meff, 1.0)
    e = (s.velocity[1, 2] - s.velocity[0, 2]) / 1.0
    print(f"\nradius ratio 10: dt {s.resolved_dt:.2e} s, e {e:.5f} (ref {e_ref:.5f}), |dp|/p {np.abs(p1 - p0).max() / np.abs(p0).max():.1e}")
    assert s.resolved_dt < 0.2 * 6.7467e-5 / 5
    assert np.abs(p1 - p0).max() < 1e-12 * np.abs(p0).max()
    assert abs(e - e_ref) < 1e-3


CONE = ConeCylinder()


def grain_in_cone(offset: tuple[float, float]) -> System:
    """One grain in the funnel of the thesis' container (table A.1), ``offset`` (m) from
    its axis, released touching the near generator."""
    a = CONE.slope
    z = (R + math.hypot(*offset) * math.sin(a)) / math.cos(a)
    return System(np.array([[offset[0], offset[1], z]]), R, contacts=TABLE_A1.grain, walls=CONE.walls(TABLE_A1.wall),
                  domain=((-0.05, -0.05, -0.01), (0.05, 0.05, 0.06)))


@pytest.mark.parametrize("offset", [(0.0, 0.0), (1.5e-4, 0.0), (0.0, -2e-6)])
def test_a_grain_on_and_near_the_cone_apex_settles(offset):
    """Near the apex the sphere reaches both generators of its meridian plane (and the two
    a quarter turn from it); each is a contact with its own history, so the lateral force
    goes continuously through zero on the axis and the wall's damping settles the grain.
    With one contact at the closest
    point the lateral force flipped as the centre crossed the axis and a grain released
    0.15 mm off it kept a 3e-4 m/s jitter for ever."""
    s = grain_in_cone(offset)
    s.run(int(round(2.0 / s.resolved_dt)))
    speed = float(np.abs(s.velocity).max())
    spin = float(np.abs(s.omega).max())
    before = s.position.copy()
    s.run(int(round(0.05 / s.resolved_dt)))
    moved = float(np.abs(s.position - before).max())
    print(f"\noffset {offset}: |v| {speed:.1e} m/s, |w| {spin:.1e} rad/s after 2 s; moved {moved:.1e} m in 50 ms; "
          f"rest at rho = {math.hypot(*s.position[0, :2]):.2e} m")
    assert speed < 1e-11
    assert spin < 1e-8
    assert moved < 1e-12


def test_a_grain_closing_in_on_the_apex_off_the_coordinate_planes_comes_to_rest():
    """Released off the meridian planes of x and y, round-off turns the grain's meridian
    plane as it closes in. With the near and opposite contacts alone it was left orbiting
    the axis, an orbit the whirling shear springs fed (1e-6 m/s after 2 s, 5e-3 m/s after
    100 s); the side generators damp it, and the grain comes to rest to round-off."""
    s = grain_in_cone((-0.9e-4, 1.2e-4))
    speeds = []
    for _ in range(6):
        s.run(int(round(5.0 / s.resolved_dt)))
        speeds.append(float(np.abs(s.velocity).max()))
    print(f"\n|v| every 5 s: {', '.join(f'{v:.1e}' for v in speeds)} m/s; rho = {math.hypot(*s.position[0, :2]):.1e} m")
    assert speeds[-1] < 1e-11 and float(np.abs(s.omega).max()) < 1e-8
    assert all(later < earlier for earlier, later in zip(speeds, speeds[2:]))


@pytest.mark.parametrize("mu", [0.0, 0.5])
def test_a_grain_on_the_cone_axis_rests_on_its_hertz_contacts(mu):
    """On the axis the sphere touches the cone's four generators (of its meridian plane and
    of the plane a quarter turn from it) at the same overlap; a frictionless cone takes the
    two of the meridian plane only. At rest the wall's force carries the weight (vertical
    sum m g to 1e-9, no lateral force) and the normal load of each of the ``k`` contacts,
    ``N = F_normal,z / (k cos slope)``, is the Hertz load of its overlap ``R - z cos slope``
    to 1e-9."""
    wall = dataclasses.replace(TABLE_A1.wall, mu=mu) if mu == 0.0 else TABLE_A1.wall
    a = CONE.slope
    k = 4 if mu > 0 else 2
    load = MASS * 9.81 / (k * math.cos(a))
    hertz = (load / (wall.kn * math.sqrt(R))) ** (2 / 3)
    s = System(np.array([[0.0, 0.0, (R - 0.7 * hertz) / math.cos(a)]]), R, contacts=TABLE_A1.grain,
               walls=CONE.walls(wall, tangential=mu > 0), domain=((-0.05, -0.05, -0.01), (0.05, 0.05, 0.06)), track_walls=(0,))
    s.run(40000)
    assert float(np.abs(s.velocity).max()) < 1e-12
    f = s.observe("wall_force", wall=0)  # the force of the grain on the wall
    total = -(np.asarray(f["normal"]) + np.asarray(f["tangential"]))
    overlap = R - s.position[0, 2] * math.cos(a)
    each = -float(np.asarray(f["normal"])[2]) / (k * math.cos(a))
    errors = (total[2] / (MASS * 9.81) - 1, overlap / ((each / (wall.kn * math.sqrt(R))) ** (2 / 3)) - 1, overlap / hertz - 1)
    print(f"\nmu = {mu}: weight error {errors[0]:.1e}, Hertz error {errors[1]:.1e} (frictionless load: {errors[2]:.1e}); "
          f"lateral {np.abs(total[:2]).max():.1e} N")
    assert abs(errors[0]) < 1e-9 and abs(errors[1]) < 1e-9
    assert np.abs(total[:2]).max() < 1e-9 * MASS * 9.81
    if mu == 0.0:
        assert abs(errors[2]) < 1e-9


def jammed_pack(n: int, fraction: float, seed: int, iterations: int = 400) -> tuple[np.ndarray, float]:
    """A random periodic pack of ``n`` grains of radius R at volume ``fraction``, made
    reproducibly by the infinitely fast quench of jamming studies (O'Hern et al., PRE 68,
    011306): uniform random centres in the box, then the Hertz elastic energy of the
    overlaps, ``sum 2/5 delta^(5/2)``, minimised (L-BFGS, ``iterations`` steps) to a
    nearly force-balanced pack. Monodisperse spheres jam so near phi = 0.64. Returns the
    positions and the box edge."""
    rng = np.random.default_rng(seed)
    edge = (n * 4.0 / 3.0 * math.pi * R**3 / fraction) ** (1.0 / 3.0)

    def energy(flat: np.ndarray) -> tuple[float, np.ndarray]:
        p = np.mod(flat.reshape(n, 3), edge)
        pairs = cKDTree(p, boxsize=edge).query_pairs(2 * R, output_type="ndarray")
        d = p[pairs[:, 0]] - p[pairs[:, 1]]
        d -= edge * np.round(d / edge)
        dist = np.linalg.norm(d, axis=1)
        delta = (2 * R - dist) / R
        push = (delta**1.5 / dist)[:, None] * d / R  # -dE/dx of the first grain of each pair
        grad = np.zeros((n, 3))
        np.add.at(grad, pairs[:, 0], -push)
        np.add.at(grad, pairs[:, 1], push)
        return 0.4 * float(np.sum(delta**2.5)), grad.ravel()

    start = rng.uniform(0.0, edge, (n, 3)).ravel()
    result = minimize(energy, start, jac=True, method="L-BFGS-B", options=dict(maxiter=iterations, gtol=0.0, ftol=0.0))
    return np.mod(result.x.reshape(n, 3), edge), edge


def pack_contacts(pos: np.ndarray, edge: float) -> tuple[np.ndarray, float, int]:
    """Overlap / R of every touching pair (minimum image), the mean coordination of the
    grains that carry load, and how many rattlers (grains left with fewer than 4 contacts
    once the other rattlers are removed) there are."""
    pairs = cKDTree(pos, boxsize=edge).query_pairs(2 * R, output_type="ndarray")
    d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
    d -= edge * np.round(d / edge)
    carrying = np.ones(len(pos), dtype=bool)
    for _ in range(len(pos)):
        kept = carrying[pairs[:, 0]] & carrying[pairs[:, 1]]
        now = np.bincount(pairs[kept].ravel(), minlength=len(pos)) >= 4
        if np.array_equal(now, carrying):
            break
        carrying = now
    return (2 * R - np.linalg.norm(d, axis=1)) / R, 2 * kept.sum() / carrying.sum(), int((~carrying).sum())


def test_near_jammed_pack_at_phi_064():
    """256 grains quenched at phi = 0.64, random close packing: the pack is jammed, with
    about the isostatic coordination (6 for frictionless spheres, without the few
    rattlers) at overlaps below 2 % of the radius. Shaken
    (0.1 m/s) with table A.1's friction in the periodic box it runs with a bounded residual
    (about 20 % of the dissipated energy at 0.2 t_ray, 3 % at 0.1 t_ray: a dense pack needs
    a smaller step than binary impacts) that falls at second order, no NaN and no energy
    growth (the residual is the run's
    only energy source). Deep initial overlaps are refused (test_core_errors.py), mu = 0
    and mu = 1 run above."""
    n = 256
    pos, edge = jammed_pack(n, 0.64, seed=2)
    phi = n * 4.0 / 3.0 * math.pi * R**3 / edge**3
    overlaps, z, rattlers = pack_contacts(pos, edge)
    print(f"\npack: phi {phi:.4f}, z {z:.2f} without {rattlers} rattlers, mean overlap {overlaps.mean():.1e} R, "
          f"largest {overlaps.max():.1e} R")
    assert abs(phi - 0.64) < 0.005
    assert 5.8 < z < 7.0 and rattlers < 0.1 * n
    assert overlaps.mean() < 0.01 and overlaps.max() < 0.03

    def shaken(fraction: float) -> System:
        v = np.random.default_rng(9).normal(0.0, 0.1, (n, 3))
        return System(pos, R, contacts=TABLE_A1.grain, gravity=(0, 0, 0), periodic=(True,) * 3, velocities=v - v.mean(axis=0),
                      domain=((0, 0, 0), (edge,) * 3), max_initial_overlap=0.05, dt_fraction=fraction, track_energy=True)

    results = []
    for fraction in (0.2, 0.1):
        s = shaken(fraction)
        start = sum(s.kinetic_energy()) + sum(s.elastic_energy())
        worst, _ = run_bed(s, 0.01)
        end = sum(s.kinetic_energy()) + sum(s.elastic_energy())
        results.append(worst)
        print(f"dt = {fraction} t_ray: residual {worst:.1e} of the dissipated energy; energy {start:.3e} -> {end:.3e} J")
        assert end < start
    # Six stiff contacts per grain: the default step's residual is larger than in the
    # loose beds (about 20 %), and it is the integration error it claims to be.
    assert results[0] < 0.3
    assert results[0] / results[1] > 3.5


def test_cone_contacts_survive_a_checkpoint():
    """The cone keeps four contact histories per grain (near, opposite and side
    generators): a run restored from a snapshot taken while a grain touches them continues
    bitwise, and checkpoints with one or two histories per grain (written before the
    further contacts existed) are still accepted, the missing contacts starting afresh."""
    s = grain_in_cone((2e-6, 1e-6))
    s.run(3000)
    state = s.snapshot()
    arrays = state.to_arrays()
    assert len(arrays["wall_shear"][0]) == 4 and np.abs(arrays["wall_shear"][0]).max() > 0
    s.run(2000)
    again = grain_in_cone((2e-6, 1e-6))
    again.restore(state)
    again.run(2000)
    assert np.array_equal(s.position, again.position) and np.array_equal(s.omega, again.omega)
    for per in (1, 2):
        old = dict(arrays, **{k: [arrays[k][0][:per], *arrays[k][1:]] for k in ("wall_shear", "wall_normal_force", "wall_normal_damping")})
        again.restore(type(state).from_arrays(old))
        again.run(10)
        assert np.all(np.isfinite(again.position))

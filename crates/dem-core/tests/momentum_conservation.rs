//! Momentum is conserved to round-off (README, thesis sec. 2.2.1): pair forces are equal and
//! opposite and the tangential force acts at the contact point, R - delta/2 from each
//! centre, so that the pair's torques cancel its orbital torque.
//!
//! * a colliding frictional cloud in free space: every component of P and L;
//! * a dense frictional packing spun in a frictionless vertical cylinder, periodic along
//!   the axis (a centrifuge): the rotation keeps its contacts pressed together for the
//!   whole run; the wall pushes radially, so P_z and L_z are conserved. With LAMMPS' legacy
//!   lever arm R the same run breaks L_z by far (negative control).

mod common;

use common::{grains, Rng, R, STEEL_STEEL};
use dem_core::{Convention, ContactParams, Cylinder, Domain, LeverArm, Shape, System, Vec3, Wall};

/// Relative error allowed: round-off (measured 1e-15 to 3e-14).
const TOL: f64 = 1e-13;

/// (linear momentum, total angular momentum about the origin).
fn momenta(s: &System) -> (Vec3, Vec3) {
    let m = s.momentum();
    (m.linear, m.orbital + m.spin)
}

/// Sums of |m v| and |m x × v| + |I omega|: the scales the errors are relative to.
fn scales(s: &System) -> (f64, f64) {
    let p = s.particles();
    let (mut ps, mut ls) = (0.0, 0.0);
    for i in 0..p.len() {
        let x = s.domain().unwrap(&p.position[i], &p.image[i]);
        ps += p.mass[i] * p.velocity[i].norm();
        ls += p.mass[i] * x.cross(&p.velocity[i]).norm() + p.inertia(i) * p.omega[i].norm();
    }
    (ps, ls)
}

/// FCC sites of `n` cubic cells of side `a`, origin at 0 (as tests/helpers_core.py).
fn fcc(n: [usize; 3], a: f64) -> Vec<Vec3> {
    let basis = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]];
    let mut out = Vec::new();
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                for b in basis {
                    out.push(Vec3::new(i as f64 + b[0] + 0.25, j as f64 + b[1] + 0.25, k as f64 + b[2] + 0.25) * a);
                }
            }
        }
    }
    out
}

/// 256 frictional grains (radii 0.8-1.2 R, steel with gamma_n raised 100x) on a jittered
/// cubic lattice of spacing 2.7 R cut to a ball, converging at up to 2 m/s with noise, a
/// drift and random spins, off the origin.
fn cloud() -> System {
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let mut sites = Vec::new();
    for i in -5..=5 {
        for j in -5..=5 {
            for k in -5..=5 {
                sites.push(Vec3::new(i as f64, j as f64, k as f64) * (2.7 * R));
            }
        }
    }
    sites.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    sites.truncate(256);
    let ball = sites.iter().map(|s| s.norm()).fold(0.0, f64::max);
    let centre = Vec3::new(0.01, -0.02, 0.005);
    let drift = Vec3::new(0.05, -0.02, 0.03);
    let position: Vec<Vec3> = sites.iter().map(|s| s + rng.vector(0.1 * R) + centre).collect();
    let velocity = sites.iter().map(|s| -2.0 * s / ball + rng.vector(0.15) + drift).collect();
    let omega = sites.iter().map(|_| rng.vector(150.0)).collect();
    let radius = sites.iter().map(|_| R * (0.8 + 0.4 * rng.uniform())).collect();
    let domain = Domain { lo: Vec3::repeat(-0.3), hi: Vec3::repeat(0.3), periodic: [false; 3] };
    let params = ContactParams { gamma_n: 3.1e6, ..STEEL_STEEL };
    System::new(grains(position, velocity, omega, radius, domain, params)).unwrap()
}

#[test]
fn colliding_cloud_conserves_linear_and_angular_momentum() {
    let mut s = cloud();
    let (p0, l0) = momenta(&s);
    let (ps, ls) = scales(&s);
    let (mut worst_p, mut worst_l, mut most_contacts) = (0.0f64, 0.0f64, 0);
    for _ in 0..200 {
        s.run(50).unwrap();
        let (p, l) = momenta(&s);
        worst_p = worst_p.max((p - p0).norm() / ps);
        worst_l = worst_l.max((l - l0).norm() / ls);
        most_contacts = most_contacts.max(s.contact_count());
    }
    println!("cloud: {most_contacts} contacts at most; max rel. error of P {worst_p:.1e}, of L {worst_l:.1e}");
    assert!(most_contacts > 100, "the cloud must collide, {most_contacts} contacts at most");
    assert!(worst_p < TOL && worst_l < TOL, "P {worst_p:e}, L {worst_l:e}");
}

/// 208 frictional steel grains on the FCC sites (neighbours touching) inside a
/// frictionless cylinder of radius 2.3 cells, periodic along z over 4 cells, turning at
/// 400 rad/s with noise, an axial drift and random spins; spun up for 2000 steps.
fn centrifuge(convention: Convention) -> System {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let a = 2.0 * 2f64.sqrt() * R;
    let rows = 6;
    let radius = 2.3 * a;
    let offset = Vec3::new(rows as f64 * a / 2.0, rows as f64 * a / 2.0, 0.0);
    let position: Vec<Vec3> =
        fcc([rows, rows, 4], a).into_iter().map(|x| x - offset).filter(|x| x.x.hypot(x.y) <= radius - R).collect();
    let n = position.len();
    let velocity = position.iter().map(|x| Vec3::new(-x.y, x.x, 0.0) * 400.0 + rng.vector(0.15) + Vec3::z() * 0.05).collect();
    let omega = position.iter().map(|_| rng.vector(150.0)).collect();
    let lo = Vec3::new(-radius - 2.0 * R, -radius - 2.0 * R, 0.0);
    let hi = Vec3::new(radius + 2.0 * R, radius + 2.0 * R, 4.0 * a);
    let domain = Domain { lo, hi, periodic: [false, false, true] };
    let mut cfg = grains(position, velocity, omega, vec![R; n], domain, STEEL_STEEL);
    cfg.walls = vec![Wall {
        shape: Shape::Cylinder(Cylinder { axis: [0.0, 0.0], radius }),
        params: ContactParams::frictionless(617e5, 0.0),
        tangential: false,
        arm: LeverArm::ContactPoint,
        driven: false,
    }];
    cfg.convention = convention;
    cfg.edge_correction = convention == Convention::Granrust;
    let mut s = System::new(cfg).unwrap();
    s.run(2000).unwrap();
    s
}

/// Largest relative errors of P_z and L_z over 10000 steps, and the fewest contacts per grain.
fn centrifuge_errors(convention: Convention) -> (f64, f64, f64) {
    let mut s = centrifuge(convention);
    let (p0, l0) = momenta(&s);
    let (ps, ls) = scales(&s);
    let (mut worst_p, mut worst_l, mut fewest) = (0.0f64, 0.0f64, f64::INFINITY);
    for _ in 0..200 {
        s.run(50).unwrap();
        let (p, l) = momenta(&s);
        worst_p = worst_p.max((p.z - p0.z).abs() / ps);
        worst_l = worst_l.max((l.z - l0.z).abs() / ls);
        fewest = fewest.min(s.contact_count() as f64 / s.len() as f64);
    }
    (worst_p, worst_l, fewest)
}

#[test]
fn centrifuge_with_sustained_contacts_conserves_axial_momenta() {
    let (p, l, fewest) = centrifuge_errors(Convention::Granrust);
    println!("centrifuge: {fewest:.2} contacts per grain at the fewest; max rel. error of P_z {p:.1e}, of L_z {l:.1e}");
    assert!(fewest > 2.0, "contacts must last: {fewest} per grain at the fewest");
    assert!(p < TOL && l < TOL, "P_z {p:e}, L_z {l:e}");
}

#[test]
fn lammps_lever_arm_breaks_the_centrifuges_angular_momentum() {
    let (p, l, _) = centrifuge_errors(Convention::LammpsLegacy);
    println!("centrifuge, LAMMPS lever arm: max rel. error of P_z {p:.1e}, of L_z {l:.1e}");
    assert!(p < TOL, "P_z {p:e}");
    assert!(l > 1e6 * TOL, "L_z {l:e}: the lever arm R must show");
}

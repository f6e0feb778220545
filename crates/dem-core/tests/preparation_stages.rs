//! A running system changed between preparation stages (drive on, lid on and off, trackers,
//! domain, clock) keeps its grains and contact histories, and each change does what a system
//! built with it from the same state would do.

mod common;

use common::{grains, heap, sphere_mass, DT, R, STEEL_STEEL, STEEL_WALL};
use dem_core::{ContactParams, Domain, Drive, LeverArm, Plane, Shape, System, Tracking, Vec3, Wall};

const G: f64 = 9.81;

fn plane(point: Vec3, normal: Vec3, params: ContactParams, driven: bool) -> Wall {
    Wall { shape: Shape::Plane(Plane::new(point, normal)), params, tangential: false, arm: LeverArm::ContactPoint, driven }
}

fn sine(gamma: f64, f: f64) -> Drive {
    let w = 2.0 * std::f64::consts::PI * f;
    Drive::Sine { amplitude: gamma * G / (w * w), frequency: f, phase: 0.0, direction: Vec3::z() }
}

/// One frictionless grain resting on a floor (after `settle` steps from just above it).
fn grain_on_floor(settle: u64) -> (System, dem_core::SystemConfig) {
    let frictionless = ContactParams { kt: 0.0, gamma_t: 0.0, mu: 0.0, ..STEEL_WALL };
    let domain = Domain { lo: Vec3::new(-0.01, -0.01, -0.002), hi: Vec3::new(0.01, 0.01, 0.02), periodic: [false; 3] };
    let mut cfg = grains(vec![Vec3::new(0.0, 0.0, R)], vec![Vec3::zeros()], vec![Vec3::zeros()], vec![R], domain,
                         ContactParams { kt: 0.0, gamma_t: 0.0, mu: 0.0, ..STEEL_STEEL });
    cfg.walls = vec![plane(Vec3::zeros(), Vec3::z(), frictionless, false)];
    cfg.gravity = Vec3::new(0.0, 0.0, -G);
    let mut s = System::new(cfg.clone()).unwrap();
    s.run(settle).unwrap();
    (s, cfg)
}

#[test]
fn drive_switched_on_equals_a_system_built_with_it_from_the_same_state() {
    let (mut running, mut cfg) = grain_on_floor(20000);
    let t = running.time();
    let state = running.snapshot();
    running.set_drive(sine(2.0, 50.0), &[true]).unwrap();
    // the same state, built with the drive on from the start at time t
    cfg.position = state.position.clone();
    cfg.velocity = state.velocity.clone();
    cfg.drive = sine(2.0, 50.0);
    cfg.walls[0].driven = true;
    cfg.start_time = t;
    let mut built = System::new(cfg).unwrap();
    assert_eq!(running.drive_state(), built.drive_state());
    running.run(3000).unwrap();
    built.run(3000).unwrap();
    // equal up to the clock's round-off (the drive at t0 + k dt against (k0 + k) dt)
    let (a, b) = (running.snapshot(), built.snapshot());
    let (dz, dv) = ((a.position[0] - b.position[0]).norm() / R, (a.velocity[0] - b.velocity[0]).norm() / b.velocity[0].norm());
    assert!(dz < 1e-12 && dv < 1e-9, "position differs by {dz:e} R, velocity by {dv:e}");
    assert!(a.position[0].z > 1.0001 * R, "Gamma = 2 throws the grain off the plate");
}

#[test]
fn a_lid_added_to_a_resting_grain_compresses_it_to_hertz_and_comes_off_again() {
    let (mut s, _) = grain_on_floor(20000);
    let m = sphere_mass(R);
    let hertz = |force: f64| (force / (STEEL_WALL.kn * R.sqrt())).powf(2.0 / 3.0);
    let alone = R - s.particles().position[0].z;
    assert!((alone / hertz(m * G) - 1.0).abs() < 1e-9, "grain alone: {alone:e}");
    let lid_mass = 20.0 * m;
    let top = s.particles().position[0].z + R;
    s.add_lid(plane(Vec3::new(0.0, 0.0, top), -Vec3::z(), STEEL_WALL, false), lid_mass).unwrap();
    s.run(60000).unwrap();
    let z = s.particles().position[0].z;
    // floor carries grain and lid, the lid rests on the grain with its own weight
    let (floor, lid) = (R - z, R + z - s.lid_state().unwrap().0);
    assert!((floor / hertz((m + lid_mass) * G) - 1.0).abs() < 1e-6, "floor overlap {floor:e}");
    assert!((lid / hertz(lid_mass * G) - 1.0).abs() < 1e-6, "lid overlap {lid:e}");
    s.remove_lid().unwrap();
    s.run(60000).unwrap();
    assert!(s.lid_state().is_none());
    assert!(((R - s.particles().position[0].z) / hertz(m * G) - 1.0).abs() < 1e-6);
}

#[test]
fn contact_histories_survive_every_change_and_the_energy_balance_starts_afresh() {
    let mut s = System::new(heap(8, 8, 8, 1)).unwrap();
    s.set_drive(Drive::Static, &[false]).unwrap(); // a heap at rest on a still floor
    s.run(3000).unwrap();
    let before = s.snapshot();
    assert!(before.history.iter().any(|h| h.shear != Vec3::zeros()));
    let shears = |s: &dem_core::Snapshot| (s.history.iter().map(|h| h.shear).collect::<Vec<_>>(), s.tag.clone());
    s.set_domain(Domain { hi: Vec3::new(before_hi(&s).x, before_hi(&s).y, 0.4), ..domain(&s) }).unwrap();
    s.set_tracking(&Tracking { collective_axis: Some([0.0, 0.0]), energy: true, walls: vec![0] }).unwrap();
    s.set_drive(sine(8.0, 200.0), &[true]).unwrap();
    s.restart_clock(0.0);
    let after = s.snapshot();
    // the shear histories of the pairs still touching carry over (sorted by tag pair)
    let key = |s: &dem_core::Snapshot| {
        let (h, tag) = shears(s);
        let mut v: Vec<_> = s.pairs.iter().zip(h).map(|(p, h)| {
            let (a, b) = (tag[p[0] as usize], tag[p[1] as usize]);
            ((a.min(b), a.max(b)), h)
        }).filter(|(_, h)| *h != Vec3::zeros()).collect();
        v.sort_by_key(|(k, _)| *k);
        v
    };
    let (kb, ka) = (key(&before), key(&after));
    assert!(!kb.is_empty() && kb.len() == ka.len(), "{} sheared pairs before, {} after", kb.len(), ka.len());
    let worst = kb.iter().zip(&ka).map(|((_, a), (_, b))| (a - b).norm() / a.norm()).fold(0.0, f64::max);
    assert!(worst < 1e-12, "shears changed by {worst:e}");
    assert_eq!((s.time(), after.step), (0.0, 0));
    let balance = s.energy_balance().unwrap();
    assert_eq!((balance.drive_work, balance.dissipated), (0.0, 0.0));
    s.run(2000).unwrap();
    let e = s.energy_balance().unwrap();
    // it closes about as well as that of the heap tracked from its build, over as many steps
    let mut tracked = heap(8, 8, 8, 1);
    (tracked.tracking.energy, tracked.drive) = (true, sine(8.0, 200.0));
    let mut fresh = System::new(tracked).unwrap();
    fresh.run(2000).unwrap();
    let f = fresh.energy_balance().unwrap();
    let (ours, theirs) = (e.residual.abs() / e.dissipated, f.residual.abs() / f.dissipated);
    println!("relative residual after the switch {ours:.2e}, tracked from the build {theirs:.2e}");
    assert!(e.drive_work > 0.0 && ours < 3.0 * theirs + 1e-3, "{e:?} against {f:?}");
    assert!(s.wall_force(0).is_some());
    // a domain that leaves grains out is refused, naming one
    let tight = Domain { hi: Vec3::new(before_hi(&s).x, before_hi(&s).y, 0.003), ..domain(&s) };
    assert!(s.set_domain(tight).is_err());
    assert!(s.set_drive(Drive::Static, &[]).is_err());
}

fn domain(s: &System) -> Domain {
    *s.domain()
}

fn before_hi(s: &System) -> Vec3 {
    s.domain().hi
}

#[test]
fn stages_refuse_what_cannot_be() {
    let (mut s, _) = grain_on_floor(10);
    let lid = plane(Vec3::new(0.0, 0.0, 0.01), -Vec3::z(), STEEL_WALL, false);
    assert!(s.add_lid(plane(Vec3::new(0.0, 0.0, 0.01), Vec3::z(), STEEL_WALL, false), 0.1).is_err()); // faces up
    assert!(s.add_lid(lid.clone(), -1.0).is_err());
    s.add_lid(lid.clone(), 0.1).unwrap();
    assert!(s.add_lid(lid, 0.1).is_err()); // one lid
    assert!(s.set_drive(sine(1.0, 50.0), &[true, true]).is_err()); // the lid moves by itself
    let _ = DT;
}

//! The stability bound (`System::stable_dt`) is velocity Verlet's limit for the stiffest
//! contact linearised at 10 % of the smaller radius: checked from both sides against the
//! measured onset of instability of a loaded wall contact (the method and the measured
//! values are in tests/test_core_stability.py; this is the same contract on the kernel).
//!
//! A grain pressed onto a stiff plane by a gravity that gives the static overlap
//! `depth * R`, nudged, is unstable when its oscillation has grown past 1e-3 of the overlap
//! after 2000 steps. The kernel refuses a step above its bound, so the onset is measured at
//! depths 0.2 and 0.4 R (below the bound there) and carried to 0.1 R by omega ~ delta^1/4,
//! with gamma_n scaled so that the damping ratio is the same at every depth.

mod common;

use common::{grains, sphere_mass, R};
use dem_core::{Convention, ContactParams, Domain, LeverArm, Plane, Shape, System, Vec3, Wall};

const KN_WALL: f64 = 1.53e9;
const STEPS: u64 = 2000;

fn omega(depth: f64) -> f64 {
    (1.5 * KN_WALL * (R * depth * R).sqrt() / sphere_mass(R)).sqrt()
}

fn loaded_contact(dt: f64, depth: f64, zeta: f64, convention: Convention) -> System {
    let delta = depth * R;
    let mass = sphere_mass(R);
    let gamma_n = 2.0 * zeta * omega(depth) / (R * delta).sqrt();
    let domain = Domain { lo: Vec3::repeat(-0.01), hi: Vec3::repeat(0.01), periodic: [false; 3] };
    let nudge = Vec3::new(0.0, 0.0, 1e-6 * delta * omega(depth));
    let mut cfg = grains(vec![Vec3::new(0.0, 0.0, R - delta)], vec![nudge], vec![Vec3::zeros()], vec![R], domain,
                         ContactParams::frictionless(153e6, 0.0));
    cfg.walls = vec![Wall {
        shape: Shape::Plane(Plane::new(Vec3::zeros(), Vec3::z())),
        params: ContactParams::frictionless(KN_WALL, gamma_n),
        tangential: false,
        arm: LeverArm::ContactPoint,
        driven: false,
    }];
    cfg.gravity = Vec3::new(0.0, 0.0, -KN_WALL * R.sqrt() * delta.powf(1.5) / mass);
    cfg.dt = dt;
    cfg.max_initial_overlap = 1.0;
    cfg.convention = convention;
    cfg.edge_correction = convention == Convention::Granrust;
    System::new(cfg).unwrap()
}

fn stable(dt: f64, depth: f64, zeta: f64, convention: Convention) -> bool {
    let mut s = loaded_contact(dt, depth, zeta, convention);
    if s.run(STEPS - STEPS / 4).is_err() {
        return false;
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..STEPS / 4 {
        if s.run(1).is_err() {
            return false;
        }
        let z = s.particles().position[0].z;
        lo = lo.min(z);
        hi = hi.max(z);
    }
    hi - lo < 1e-3 * depth * R
}

/// The onset at `depth`, by bisection to 1e-5, carried to the stated overlap 0.1 R.
fn onset_at_stated_overlap(depth: f64, zeta: f64, convention: Convention) -> f64 {
    let mut lo = 0.5 / omega(depth);
    let mut hi = (0.999 * loaded_contact(1e-9, depth, zeta, convention).stable_dt()).min(4.0 / omega(depth));
    assert!(stable(lo, depth, zeta, convention) && !stable(hi, depth, zeta, convention));
    while hi / lo - 1.0 > 1e-5 {
        let mid = (lo * hi).sqrt();
        if stable(mid, depth, zeta, convention) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo * (depth / 0.1).powf(0.25)
}

fn check(zeta: f64, convention: Convention, slack: f64) {
    let bound = loaded_contact(1e-9, 0.1, zeta, convention).stable_dt();
    let onsets = [0.2, 0.4].map(|d| onset_at_stated_overlap(d, zeta, convention));
    println!("zeta {zeta} {convention:?}: onset / bound {:.6} {:.6}", onsets[0] / bound, onsets[1] / bound);
    assert!((onsets[0] / onsets[1] - 1.0).abs() < 1e-4, "the scaling must hold: {onsets:?}");
    for onset in onsets {
        assert!(onset > bound * (1.0 - 1e-4), "unsafe bound {bound:e} above the onset {onset:e}");
        assert!(onset < bound * slack, "bound {bound:e} needlessly below the onset {onset:e}");
    }
}

#[test]
fn undamped_bound_is_the_verlet_limit() {
    check(0.0, Convention::Granrust, 1.0 + 1e-3);
}

#[test]
fn damped_bound_is_the_onset_of_explicit_half_step_damping() {
    check(0.1, Convention::LammpsLegacy, 1.0 + 1e-3);
}

/// The default rules' damping acts on the end-of-step velocity, solved with the contact:
/// a lone contact is then stable up to Verlet's undamped limit, whatever its damping.
#[test]
fn damped_bound_is_the_verlet_limit_for_end_of_step_damping() {
    check(0.1, Convention::Granrust, 1.0 + 1e-3);
}

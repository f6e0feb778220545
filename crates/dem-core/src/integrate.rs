//! Velocity Verlet for translation and rotation of spheres, as LAMMPS `nve/sphere`:
//! half kick, drift, forces, half kick.

use rayon::prelude::*;

use crate::boundary::Domain;
use crate::state::{Particles, Vec3, NO_BODY};

const MIN_LEN: usize = 1024;

/// What the drift pass saw: the largest squared displacement since the last neighbour
/// build, the largest squared drift speed of this step, the first particle that is not
/// finite or left the domain, and (when it finished the last step's kick) the first
/// particle whose force or torque of the last step was not finite.
#[derive(Debug, Clone, Copy)]
pub struct DriftReport {
    pub max_displacement2: f64,
    pub max_speed2: f64,
    pub bad: Option<(usize, Fault)>,
    pub bad_force: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    NonFinite,
    Escaped { axis: usize },
}

/// The change of a free grain's velocity and spin over a half kick, from its contact force
/// and torque and gravity (the one formula of both kicks and of [`predict_end`], which must
/// agree with them bit for bit).
#[inline(always)]
fn half_kick(f: &Vec3, t: &Vec3, inv_m: f64, inv_i: f64, gravity: &Vec3, half: f64) -> (Vec3, Vec3) {
    ((*f * inv_m + gravity) * half, *t * (half * inv_i))
}

/// The end-of-step velocity and spin of each free grain predicted from the accelerations
/// the first half kick is about to apply, `v + dt/2 a` twice over (for the energy tally
/// only; a body member keeps the velocity its body gave it). Runs before [`kick_drift`],
/// which uses the forces up, and sizes the arrays, which untracked runs leave empty.
pub fn predict_end(parts: &mut Particles, gravity: &Vec3, dt: f64) {
    let half = 0.5 * dt;
    let n = parts.len();
    let Particles { velocity, omega, velocity_end, omega_end, inv_mass, inv_inertia, body, force, torque, .. } = parts;
    velocity_end.resize(n, Vec3::zeros());
    omega_end.resize(n, Vec3::zeros());
    velocity_end
        .par_iter_mut()
        .zip(omega_end.par_iter_mut())
        .zip(velocity.par_iter().zip(omega.par_iter()))
        .zip(force.par_iter().zip(torque.par_iter()))
        .zip(inv_mass.par_iter().zip(inv_inertia.par_iter()).zip(body.par_iter()))
        .with_min_len(MIN_LEN)
        .for_each(|((((v_end, w_end), (v, w)), (f, t)), ((inv_m, inv_i), b))| {
            if *b == NO_BODY {
                let (dv, dw) = half_kick(f, t, *inv_m, *inv_i, gravity, half);
                (*v_end, *w_end) = ((*v + dv) + dv, (*w + dw) + dw);
            } else {
                (*v_end, *w_end) = (*v, *w);
            }
        });
}

/// `force` holds contact forces only; gravity enters the kicks directly.
///
/// First half kick and drift of free grains (bodies move their own members). The forces
/// and torques are used up here and left at zero for the next evaluation to add into.
/// With `predict_free` (the default rules) the kick also predicts each grain's velocity at
/// the end of the step from the same accelerations without the normal damping forces,
/// `v + dt/2 (a - a_damping)` (a body member keeps the velocity its body gave it).
///
/// With `finish_kick` the last step's second half kick, left undone by its caller, is
/// applied first: it is the same change `dt/2 a` from the same forces, so `(v + dv) + dv`
/// gives the bits of [`kick`] followed by this pass, in one sweep over the grains instead
/// of two. Its finite-force check is reported in `bad_force`.
pub fn kick_drift(
    parts: &mut Particles,
    reference: &[Vec3],
    domain: &Domain,
    gravity: &Vec3,
    dt: f64,
    predict_free: bool,
    finish_kick: bool,
) -> DriftReport {
    let half = 0.5 * dt;
    let Particles { position, velocity, omega, velocity_free, damping, inv_mass, inv_inertia, body, force, torque, .. } = parts;
    let (inv_mass, inv_inertia, body) = (&*inv_mass, &*inv_inertia, &*body);
    let (lo, hi) = domain.keep_bounds();
    let (max_displacement2, max_speed2, all_good, first_bad_force) = position
        .par_iter_mut()
        .zip(velocity.par_iter_mut().zip(omega.par_iter_mut()))
        .zip(velocity_free.par_iter_mut().zip(damping.par_iter_mut()))
        .zip(force.par_iter_mut().zip(torque.par_iter_mut()))
        .zip(inv_mass.par_iter().zip(inv_inertia.par_iter()).zip(body.par_iter().zip(reference.par_iter())))
        .with_min_len(MIN_LEN)
        .enumerate()
        .map(|(i, ((((x, (v, w)), (v_free, d)), (f, t)), ((inv_m, inv_i), (b, x0))))| {
            // The forces are checked before they are used up (the lowest bad index wins).
            let bad_force = if finish_kick && !finite(f, t) { i } else { usize::MAX };
            if *b == NO_BODY {
                let (dv, dw) = half_kick(f, t, *inv_m, *inv_i, gravity, half);
                if finish_kick {
                    *v += dv;
                    *w += dw;
                }
                *v += dv;
                *w += dw;
                if predict_free {
                    *v_free = *v + dv - *d * (half * inv_m);
                }
                *x += *v * dt;
            } else if predict_free {
                *v_free = *v;
            }
            if predict_free {
                *d = Vec3::zeros();
            }
            *f = Vec3::zeros();
            *t = Vec3::zeros();
            ((*x - x0).norm_squared(), v.norm_squared(), between(x, &lo, &hi), bad_force)
        })
        .reduce(|| (0.0, 0.0, true, usize::MAX), |a, b| (a.0.max(b.0), a.1.max(b.1), a.2 && b.2, a.3.min(b.3)));
    // Only a failing step looks for the first bad particle.
    let bad = if all_good { None } else { position.iter().enumerate().find_map(|(i, x)| fault(domain, x).map(|f| (i, f))) };
    let bad_force = (first_bad_force != usize::MAX).then_some(first_bad_force);
    DriftReport { max_displacement2, max_speed2, bad, bad_force }
}

/// Whether a force and a torque are finite in every component (no branch per component).
#[inline(always)]
fn finite(f: &Vec3, t: &Vec3) -> bool {
    let small = |c: f64| c.abs() <= f64::MAX;
    small(f.x) & small(f.y) & small(f.z) & small(t.x) & small(t.y) & small(t.z)
}

/// Whether `x` lies between the corners `lo` and `hi` of [`Domain::keep_bounds`]: the
/// same answer as `fault(domain, x).is_none()`, without a branch per axis.
#[inline(always)]
fn between(x: &Vec3, lo: &Vec3, hi: &Vec3) -> bool {
    (x.x >= lo.x) & (x.x <= hi.x) & (x.y >= lo.y) & (x.y <= hi.y) & (x.z >= lo.z) & (x.z <= hi.z)
}

/// What is wrong with a position, if anything: not finite, or outside the domain.
#[inline(always)]
fn fault(domain: &Domain, x: &Vec3) -> Option<Fault> {
    if !(x[0].is_finite() && x[1].is_finite() && x[2].is_finite()) {
        Some(Fault::NonFinite)
    } else {
        domain.escaped_axis(x).map(|axis| Fault::Escaped { axis })
    }
}

/// Second half kick of free grains; returns the first particle whose force or torque is not finite.
pub fn kick(parts: &mut Particles, gravity: &Vec3, dt: f64) -> Option<usize> {
    let half = 0.5 * dt;
    let Particles { velocity, omega, inv_mass, inv_inertia, body, force, torque, .. } = parts;
    let (inv_mass, inv_inertia, body, force, torque) = (&*inv_mass, &*inv_inertia, &*body, &*force, &*torque);
    let all_finite = velocity
        .par_iter_mut()
        .zip(omega.par_iter_mut())
        .zip(force.par_iter().zip(torque.par_iter()))
        .zip(inv_mass.par_iter().zip(inv_inertia.par_iter()).zip(body.par_iter()))
        .with_min_len(MIN_LEN)
        .map(|(((v, w), (f, t)), ((inv_m, inv_i), b))| {
            if *b == NO_BODY {
                let (dv, dw) = half_kick(f, t, *inv_m, *inv_i, gravity, half);
                *v += dv;
                *w += dw;
            }
            finite(f, t)
        })
        .reduce(|| true, |a, b| a && b);
    // Only a failing step looks for the first bad particle.
    if all_finite {
        None
    } else {
        (0..force.len()).find(|&i| !finite(&force[i], &torque[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drift sweep's branch-free checks give the answers of the per-component ones they
    /// stand for: `between` that of `fault` (closed and periodic axes, the box's faces, NaN
    /// and infinities), `finite` that of `f64::is_finite` on every component.
    #[test]
    fn branch_free_checks_agree_with_the_plain_ones() {
        let domain = Domain { lo: Vec3::new(0.0, -1.0, 0.0), hi: Vec3::new(1.0, 1.0, 2.0), periodic: [true, false, false] };
        let (lo, hi) = domain.keep_bounds();
        let values = [0.5, -1.0, 1.0, 2.0, -3.0, 5.0, 1e300, f64::MAX, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let mut outside = 0;
        for &a in &values {
            for &b in &values {
                for &c in &values {
                    let x = Vec3::new(a, b, c);
                    assert_eq!(between(&x, &lo, &hi), fault(&domain, &x).is_none(), "{x:?}");
                    outside += usize::from(fault(&domain, &x).is_some());
                    let plain = |v: &Vec3| v.iter().all(|c| c.is_finite());
                    assert_eq!(finite(&x, &Vec3::zeros()), plain(&x), "{x:?}");
                    assert_eq!(finite(&Vec3::zeros(), &x), plain(&x), "{x:?}");
                }
            }
        }
        assert!(outside > 0 && outside < values.len().pow(3));
    }
}

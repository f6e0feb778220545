//! Velocity Verlet for translation and rotation of spheres, as LAMMPS `nve/sphere`:
//! half kick, drift, forces, half kick.

use rayon::prelude::*;

use crate::boundary::Domain;
use crate::state::{Particles, Vec3, NO_BODY};

const MIN_LEN: usize = 1024;

/// What the drift pass saw: the largest squared displacement since the last neighbour
/// build, the largest squared drift speed of this step, and the first particle that is
/// not finite or left the domain.
#[derive(Debug, Clone, Copy)]
pub struct DriftReport {
    pub max_displacement2: f64,
    pub max_speed2: f64,
    pub bad: Option<(usize, Fault)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    NonFinite,
    Escaped { axis: usize },
}

/// `force` holds contact forces only; gravity enters the kicks directly.
///
/// First half kick and drift of free grains (bodies move their own members). The forces
/// and torques are used up here and left at zero for the next evaluation to add into.
pub fn kick_drift(parts: &mut Particles, reference: &[Vec3], domain: &Domain, gravity: &Vec3, dt: f64) -> DriftReport {
    let half = 0.5 * dt;
    let Particles { position, velocity, omega, inv_mass, inv_inertia, body, force, torque, .. } = parts;
    let (inv_mass, inv_inertia, body) = (&*inv_mass, &*inv_inertia, &*body);
    let (max_displacement2, max_speed2, first_bad) = position
        .par_iter_mut()
        .zip(velocity.par_iter_mut())
        .zip(omega.par_iter_mut())
        .zip(force.par_iter_mut().zip(torque.par_iter_mut()))
        .enumerate()
        .with_min_len(MIN_LEN)
        .map(|(i, (((x, v), w), (f, t)))| {
            if body[i] == NO_BODY {
                *v += (*f * inv_mass[i] + gravity) * half;
                *w += *t * (half * inv_inertia[i]);
                *x += *v * dt;
            }
            *f = Vec3::zeros();
            *t = Vec3::zeros();
            let bad = if !(x[0].is_finite() && x[1].is_finite() && x[2].is_finite()) {
                Some((i, Fault::NonFinite))
            } else {
                domain.escaped_axis(x).map(|axis| (i, Fault::Escaped { axis }))
            };
            ((*x - reference[i]).norm_squared(), v.norm_squared(), bad)
        })
        .reduce(|| (0.0, 0.0, None), |a, b| (a.0.max(b.0), a.1.max(b.1), first_of(a.2, b.2)));
    DriftReport { max_displacement2, max_speed2, bad: first_bad }
}

fn first_of<T>(a: Option<(usize, T)>, b: Option<(usize, T)>) -> Option<(usize, T)> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if x.0 <= y.0 { x } else { y }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Second half kick of free grains; returns the first particle whose force or torque is not finite.
pub fn kick(parts: &mut Particles, gravity: &Vec3, dt: f64) -> Option<usize> {
    let half = 0.5 * dt;
    let Particles { velocity, omega, inv_mass, inv_inertia, body, force, torque, .. } = parts;
    let (inv_mass, inv_inertia, body, force, torque) = (&*inv_mass, &*inv_inertia, &*body, &*force, &*torque);
    velocity
        .par_iter_mut()
        .zip(omega.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .filter_map(|(i, (v, w))| {
            if body[i] == NO_BODY {
                *v += (force[i] * inv_mass[i] + gravity) * half;
                *w += torque[i] * (half * inv_inertia[i]);
            }
            let finite = force[i].iter().chain(torque[i].iter()).all(|c| c.is_finite());
            (!finite).then_some(i)
        })
        .min()
}

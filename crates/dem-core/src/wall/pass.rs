//! The pass over particles for one wall. Each wall is a separate pass, specialised on its
//! shape and tangential law, so a scene pays only for the walls it has.

use rayon::prelude::*;

use super::{Shape, Surface, Wall};
use crate::contact::{hertz_mindlin, ContactGeometry, Kinematics, MindlinHistory, NoFriction, Tangential};
use crate::state::{Particles, Vec3};

const MIN_LEN: usize = 512;

/// Add the forces and torques of `wall` at time `t` to every particle it touches, updating
/// the per-particle shear histories of this wall (`shear[i]` for internal slot `i`).
pub fn wall_forces(wall: &Wall, t: f64, parts: &mut Particles, shear: &mut [Vec3], dt: f64) {
    match (&wall.shape, wall.has_friction()) {
        (Shape::Plane(s), true) => pass::<_, MindlinHistory>(wall, s, t, parts, shear, dt),
        (Shape::Plane(s), false) => pass::<_, NoFriction>(wall, s, t, parts, shear, dt),
    }
}

fn pass<S: Surface, T: Tangential>(wall: &Wall, surface: &S, t: f64, parts: &mut Particles, shear: &mut [Vec3], dt: f64) {
    let (offset, wall_velocity) = wall.motion.at(t);
    let arm_factor = wall.arm.overlap_factor();
    let params = wall.params;
    let Particles { position, velocity, omega, radius, mass, force, torque, .. } = parts;
    let (position, velocity, omega, radius, mass) = (&*position, &*velocity, &*omega, &*radius, &*mass);
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .zip(shear.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, ((f, tq), s))| {
            let r = radius[i];
            let Some((normal, delta)) = surface.contact(&(position[i] - offset), r) else {
                if T::ACTIVE {
                    *s = Vec3::zeros();
                }
                return;
            };
            let geometry = ContactGeometry { normal, delta, reff: r, meff: mass[i], arm_i: r - arm_factor * delta, arm_j: 0.0 };
            let kin = Kinematics { v_i: velocity[i], omega_i: omega[i], v_j: wall_velocity, omega_j: Vec3::zeros() };
            let out = hertz_mindlin::<T>(&params, &geometry, &kin, s, dt);
            *f += out.force;
            if T::ACTIVE {
                *tq += out.torque_i;
            }
        });
}

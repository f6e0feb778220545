//! The pass over particles for one wall. Each wall is a separate pass, specialised on its
//! shape and tangential law, so a scene pays only for the walls it has.

use rayon::prelude::*;

use super::{Shape, Surface, Wall};
use crate::contact::{hertz_mindlin, ContactGeometry, Kinematics, MindlinHistory, NoFriction, Tangential};
use crate::state::{Particles, Vec3};

const MIN_LEN: usize = 512;

/// Add the forces and torques of `wall` to every particle it touches, updating the
/// per-particle shear histories of this wall (`shear[i]` for internal slot `i`).
/// `drive` is the container's displacement and velocity now (used if the wall is driven).
pub fn wall_forces(wall: &Wall, drive: &(Vec3, Vec3), parts: &mut Particles, shear: &mut [Vec3], dt: f64, implicit_dt: f64) {
    let motion = if wall.driven { *drive } else { (Vec3::zeros(), Vec3::zeros()) };
    let friction = wall.has_friction();
    macro_rules! dispatch {
        ($s:expr) => {
            if friction {
                pass::<_, MindlinHistory>(wall, $s, motion, parts, shear, dt, implicit_dt)
            } else {
                pass::<_, NoFriction>(wall, $s, motion, parts, shear, dt, implicit_dt)
            }
        };
    }
    match &wall.shape {
        Shape::Plane(s) => dispatch!(s),
        Shape::Cylinder(s) => dispatch!(s),
        Shape::Cone(s) => dispatch!(s),
        Shape::Mesh(s) => dispatch!(s),
    }
}

fn pass<S: Surface, T: Tangential>(
    wall: &Wall,
    surface: &S,
    (offset, wall_velocity): (Vec3, Vec3),
    parts: &mut Particles,
    shear: &mut [Vec3],
    dt: f64,
    implicit_dt: f64,
) {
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
            let out = hertz_mindlin::<T>(&params, &geometry, &kin, s, dt, implicit_dt);
            *f += out.force;
            if T::ACTIVE {
                *tq += out.torque_i;
            }
        });
}

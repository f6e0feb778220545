//! The pass over particles for one wall. Each wall is a separate pass, specialised on its
//! shape and tangential law, so a scene pays only for the walls it has.

use rayon::prelude::*;

use super::{Shape, Surface, Wall};
use crate::contact::{hertz_mindlin, ContactGeometry, ContactOutput, Kinematics, MindlinHistory, NoFriction, Tangential};
use crate::state::{Particles, Vec3};

const MIN_LEN: usize = 512;

/// Where a wall pass writes what the wall does to each grain, when asked to.
pub struct WallRecord<'a> {
    /// Normal and tangential force of the wall on each grain (internal slots).
    pub force: &'a mut [[Vec3; 2]],
    /// Energy dissipated per grain contact during the step.
    pub dissipated: &'a mut [f64],
}

/// Add the forces and torques of `wall` to every particle it touches, updating the
/// per-particle shear histories of this wall (`shear[i]` for internal slot `i`).
/// `motion` is the wall's displacement from rest and velocity now. With `record`, the
/// force on each grain and the dissipated energy are written there.
pub fn wall_forces(
    wall: &Wall,
    motion: (Vec3, Vec3),
    parts: &mut Particles,
    shear: &mut [Vec3],
    record: Option<WallRecord<'_>>,
    dt: f64,
    implicit_dt: f64,
) {
    let friction = wall.has_friction();
    macro_rules! dispatch {
        ($s:expr) => {
            match (friction, record) {
                (true, None) => pass::<_, MindlinHistory>(wall, $s, motion, parts, shear, dt, implicit_dt),
                (false, None) => pass::<_, NoFriction>(wall, $s, motion, parts, shear, dt, implicit_dt),
                (true, Some(r)) => pass_recorded::<_, MindlinHistory>(wall, $s, motion, parts, shear, r, dt, implicit_dt),
                (false, Some(r)) => pass_recorded::<_, NoFriction>(wall, $s, motion, parts, shear, r, dt, implicit_dt),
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

/// The contact of grain `i` with the wall: its normal and the kernel's output, or `None`
/// (then the grain's history with this wall ends).
#[inline(always)]
fn grain_contact<S: Surface, T: Tangential, const ENERGY: bool>(
    wall: &Wall,
    surface: &S,
    (offset, wall_velocity): (Vec3, Vec3),
    p: (&Vec3, &Vec3, &Vec3, f64, f64),
    shear: &mut Vec3,
    dt: f64,
    implicit_dt: f64,
) -> Option<(Vec3, ContactOutput)> {
    let (position, velocity, omega, r, mass) = p;
    let Some((normal, delta)) = surface.contact(&(position - offset), r) else {
        if T::ACTIVE {
            *shear = Vec3::zeros();
        }
        return None;
    };
    let arm_i = r - wall.arm.overlap_factor() * delta;
    let geometry = ContactGeometry { normal, delta, reff: r, meff: mass, arm_i, arm_j: 0.0 };
    let kin = Kinematics { v_i: *velocity, omega_i: *omega, v_j: wall_velocity, omega_j: Vec3::zeros() };
    Some((normal, hertz_mindlin::<T, ENERGY>(&wall.params, &geometry, &kin, shear, dt, implicit_dt)))
}

fn pass<S: Surface, T: Tangential>(
    wall: &Wall,
    surface: &S,
    motion: (Vec3, Vec3),
    parts: &mut Particles,
    shear: &mut [Vec3],
    dt: f64,
    implicit_dt: f64,
) {
    let Particles { position, velocity, omega, radius, mass, force, torque, .. } = parts;
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .zip(shear.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, ((f, tq), s))| {
            let grain = (&position[i], &velocity[i], &omega[i], radius[i], mass[i]);
            if let Some((_, out)) = grain_contact::<S, T, false>(wall, surface, motion, grain, s, dt, implicit_dt) {
                *f += out.force;
                if T::ACTIVE {
                    *tq += out.torque_i;
                }
            }
        });
}

/// The same pass, also writing each grain's normal and tangential force and the energy its
/// contact dissipated (for the lid, the wall_force observable and the energy balance).
fn pass_recorded<S: Surface, T: Tangential>(
    wall: &Wall,
    surface: &S,
    motion: (Vec3, Vec3),
    parts: &mut Particles,
    shear: &mut [Vec3],
    record: WallRecord<'_>,
    dt: f64,
    implicit_dt: f64,
) {
    let Particles { position, velocity, omega, radius, mass, force, torque, .. } = parts;
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .zip(shear.par_iter_mut())
        .zip(record.force.par_iter_mut().zip(record.dissipated.par_iter_mut()))
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, (((f, tq), s), (rec, diss)))| {
            let grain = (&position[i], &velocity[i], &omega[i], radius[i], mass[i]);
            (*rec, *diss) = match grain_contact::<S, T, true>(wall, surface, motion, grain, s, dt, implicit_dt) {
                Some((normal, out)) => {
                    *f += out.force;
                    if T::ACTIVE {
                        *tq += out.torque_i;
                    }
                    let fn_part = normal * out.force.dot(&normal);
                    ([fn_part, out.force - fn_part], out.dissipated)
                }
                None => ([Vec3::zeros(); 2], 0.0),
            };
        });
}

//! Particle state in structure-of-arrays form.
//!
//! Particles are stored in an internal order that the neighbour search re-sorts
//! spatially; `tag[i]` is the stable identity of internal slot `i` (the index the user
//! gave). Everything the user sees is returned in tag order.

use nalgebra::Vector3;
use rayon::prelude::*;

pub type Vec3 = Vector3<f64>;

/// Per-particle state and constants. Forces and torques are scratch, recomputed every step.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    pub tag: Vec<u32>,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    /// End-of-step velocity and spin predicted before the first half kick from the last
    /// step's accelerations, `v + dt/2 a_prev` (for the energy tally only; empty when it
    /// is not tracked).
    pub velocity_end: Vec<Vec3>,
    pub omega_end: Vec<Vec3>,
    /// The same velocity predicted without the normal damping forces (what the default
    /// rules' damping acts on), and those forces of the last step summed per grain.
    pub velocity_free: Vec<Vec3>,
    pub damping: Vec<Vec3>,
    /// Periodic image counters: unwrapped position = position + image * box length.
    pub image: Vec<[i32; 3]>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    /// 1/m and 1/I, kept so that the kicks multiply instead of divide.
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub species: Vec<u16>,
    /// Rigid body the particle belongs to, `u32::MAX` for free grains.
    pub body: Vec<u32>,
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
}

pub const NO_BODY: u32 = u32::MAX;

/// What the force passes read of the grains, every array cut to the number of grains, so
/// that one bounds check of an index covers them all.
#[derive(Debug, Clone, Copy)]
pub struct GrainView<'a> {
    pub position: &'a [Vec3],
    pub velocity: &'a [Vec3],
    pub omega: &'a [Vec3],
    pub velocity_end: &'a [Vec3],
    pub omega_end: &'a [Vec3],
    pub velocity_free: &'a [Vec3],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub species: &'a [u16],
}

/// The arrays a force pass writes: force, torque and normal damping force of each grain.
pub type GrainOutputs<'a> = (&'a mut [Vec3], &'a mut [Vec3], &'a mut [Vec3]);

impl<'a> GrainView<'a> {
    #[inline(always)]
    pub fn of(parts: &'a Particles) -> Self {
        let Particles { position, velocity, omega, velocity_end, omega_end, velocity_free, radius, mass, species, .. } = parts;
        Self::cut(position, velocity, omega, velocity_end, omega_end, velocity_free, radius, mass, species)
    }

    /// The read-only arrays of `parts`, and the ones to write.
    pub fn split(parts: &'a mut Particles) -> (Self, GrainOutputs<'a>) {
        let Particles {
            position, velocity, omega, velocity_end, omega_end, velocity_free, radius, mass, species, force, torque, damping, ..
        } = parts;
        (Self::cut(position, velocity, omega, velocity_end, omega_end, velocity_free, radius, mass, species), (force, torque, damping))
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn cut(
        position: &'a [Vec3],
        velocity: &'a [Vec3],
        omega: &'a [Vec3],
        velocity_end: &'a [Vec3],
        omega_end: &'a [Vec3],
        velocity_free: &'a [Vec3],
        radius: &'a [f64],
        mass: &'a [f64],
        species: &'a [u16],
    ) -> Self {
        let n = position.len();
        Self {
            position,
            velocity: &velocity[..n],
            omega: &omega[..n],
            velocity_end: &velocity_end[..n.min(velocity_end.len())],
            omega_end: &omega_end[..n.min(omega_end.len())],
            velocity_free: &velocity_free[..n],
            radius: &radius[..n],
            mass: &mass[..n],
            species: &species[..n],
        }
    }
}

impl Particles {
    /// At a set-up evaluation the velocities are those of the current time, so the
    /// end-of-step velocities the energy tally reads are the velocities themselves; an
    /// untracked run keeps no such arrays.
    pub fn set_up_end_velocities(&mut self, energy: bool) {
        if energy {
            self.velocity_end.clone_from(&self.velocity);
            self.omega_end.clone_from(&self.omega);
        } else {
            self.velocity_end = Vec::new();
            self.omega_end = Vec::new();
        }
    }

    pub fn len(&self) -> usize {
        self.tag.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tag.is_empty()
    }

    /// Moment of inertia of a solid sphere, 2/5 m R^2.
    #[inline]
    pub fn inertia(&self, i: usize) -> f64 {
        0.4 * self.mass[i] * self.radius[i] * self.radius[i]
    }

    /// Apply the permutation `order` (new slot k holds old slot order[k]) to every array.
    pub fn permute(&mut self, order: &[usize]) {
        fn apply<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[usize]) {
            if v.is_empty() {
                return; // an array this run does not use
            }
            let old = std::mem::take(v);
            *v = order.par_iter().map(|&k| old[k]).collect();
        }
        apply(&mut self.tag, order);
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.omega, order);
        apply(&mut self.velocity_end, order);
        apply(&mut self.omega_end, order);
        apply(&mut self.velocity_free, order);
        apply(&mut self.damping, order);
        apply(&mut self.image, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.inv_inertia, order);
        apply(&mut self.species, order);
        apply(&mut self.body, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
    }

    /// Recompute 1/m and 1/I from the masses and radii.
    pub fn update_inverses(&mut self) {
        self.inv_mass = self.mass.iter().map(|m| 1.0 / m).collect();
        self.inv_inertia = (0..self.len()).map(|i| 1.0 / self.inertia(i)).collect();
    }

    /// Internal slot of each tag: `slot_of_tag()[tag] = i`.
    pub fn slot_of_tag(&self) -> Vec<usize> {
        let mut slots = vec![0; self.len()];
        for (i, &t) in self.tag.iter().enumerate() {
            slots[t as usize] = i;
        }
        slots
    }
}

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
    /// End-of-step velocity and spin predicted by the first half kick from the last step's
    /// accelerations, `v + dt/2 a_prev` (for the energy tally only).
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

impl Particles {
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

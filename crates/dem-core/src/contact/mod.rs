//! The Hertz–Mindlin contact model (thesis eq. 2.4) and the pass over particle pairs.

mod damping;
mod edge;
mod hertz;
mod pairs;
mod tangential;

pub use damping::{NormalDamping, ThesisDamping, TsujiDamping};
pub use edge::{add_edge, edge_force, shear_time, Edge};
pub use hertz::{close_contact, elastic_energy, hertz_mindlin, hertz_normal, touching_contact, ContactGeometry, ContactOutput, Kinematics, NormalForce};
pub use pairs::{pair_forces, PairBuffers, PairContact};
pub use tangential::{MindlinHistory, MindlinProjected, MindlinWallLegacy, NoFriction, Tangential};

use crate::state::Vec3;

/// What a contact remembers from one step to the next.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactHistory {
    /// Accumulated tangential displacement of i relative to j (the Mindlin spring).
    pub shear: Vec3,
    /// Normal force the contact exerted at the last step, edge correction included, and
    /// its damping part: the end-of-step velocity the damping acts on is predicted from the
    /// last accelerations without damping, which hold the rest of this force; the
    /// contact's own change since is taken implicitly (see `hertz::normal_damping`).
    pub normal_force: f64,
    pub damping: f64,
}

impl ContactHistory {
    /// Whether the contact was touching at the last step (a history is cleared when it ends).
    #[inline]
    pub fn touched(&self) -> bool {
        // `!=` on the struct would branch on each field in turn, a branch that goes either
        // way from pair to pair. The fields' bits are or-ed instead, the sign bit shifted
        // out: nonzero exactly when a field is not +-0.0 (NaN included), the same answer.
        let Self { shear, normal_force, damping } = self;
        let bits = shear.x.to_bits() | shear.y.to_bits() | shear.z.to_bits() | normal_force.to_bits() | damping.to_bits();
        bits << 1 != 0
    }

    /// The same history seen from the other grain (the shear is a relative displacement).
    #[inline]
    pub fn flipped(self) -> Self {
        Self { shear: -self.shear, ..self }
    }
}

/// How the contacts of one force evaluation are integrated.
#[derive(Debug, Clone, Copy)]
pub struct StepRule {
    /// Time over which shear histories grow: the time step, or 0 at set-up (a first
    /// evaluation leaves the histories alone, as LAMMPS does).
    pub dt: f64,
    /// Normal damping on the end-of-step velocity over this time (see [`hertz_mindlin`]);
    /// 0 gives LAMMPS' explicit damping on the half-step velocity.
    pub implicit_dt: f64,
    /// Whether the normal damping forces are also summed per grain (`Particles::damping`),
    /// for the next step's damping-free velocity prediction (the default rules).
    pub split_damping: bool,
    /// LAMMPS' legacy wall rules: tangential force at the grain's surface and the
    /// projected shear history of `MindlinProjected` (as for its pairs).
    pub legacy_walls: bool,
    /// The edge correction of contacts that begin or end within the step (module `edge`):
    /// `Some(reach)` with the farthest two surfaces can approach or part in one step
    /// (which bounds the separated pairs worth looking at), or `None` for off.
    pub edge_reach: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touched_is_any_field_other_than_zero() {
        let values = [0.0, -0.0, 1e-310, -2.5, f64::NAN, f64::INFINITY];
        for &a in &values {
            for &b in &values {
                for field in 0..5 {
                    let mut h = ContactHistory::default();
                    let mut set = |k: usize, v: f64| match k {
                        0 => h.shear.x = v,
                        1 => h.shear.y = v,
                        2 => h.shear.z = v,
                        3 => h.normal_force = v,
                        _ => h.damping = v,
                    };
                    set(field, a);
                    set((field + 2) % 5, b);
                    assert_eq!(h.touched(), h != ContactHistory::default(), "{a} {b} at {field}");
                }
            }
        }
    }
}

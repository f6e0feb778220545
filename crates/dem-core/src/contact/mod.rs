//! The Hertz–Mindlin contact model (thesis eq. 2.4) and the pass over particle pairs.

mod damping;
mod edge;
mod hertz;
mod pairs;
mod tangential;

pub use damping::{NormalDamping, ThesisDamping, TsujiDamping};
pub use edge::{add_edge, edge_force, shear_time, Edge};
pub use hertz::{close_contact, elastic_energy, hertz_mindlin, ContactGeometry, ContactOutput, Kinematics};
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
        // way from pair to pair; `|` tests them all at once (same answer, -0.0 included).
        let Self { shear, normal_force, damping } = self;
        (shear.x != 0.0) | (shear.y != 0.0) | (shear.z != 0.0) | (*normal_force != 0.0) | (*damping != 0.0)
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

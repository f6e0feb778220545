//! The Hertz–Mindlin contact model (thesis eq. 2.4) and the pass over particle pairs.

mod edge;
mod hertz;
mod pairs;
mod tangential;

pub use edge::{add_edge, edge_force, shear_time};
pub use hertz::{elastic_energy, hertz_mindlin, ContactGeometry, ContactOutput, Kinematics};
pub use pairs::{pair_forces, PairBuffers, PairContact};
pub use tangential::{MindlinHistory, MindlinProjected, NoFriction, Tangential};

/// How the contacts of one force evaluation are integrated.
#[derive(Debug, Clone, Copy)]
pub struct StepRule {
    /// Time over which shear histories grow: the time step, or 0 at set-up (a first
    /// evaluation leaves the histories alone, as LAMMPS does).
    pub dt: f64,
    /// Normal damping on the end-of-step velocity over this time (see [`hertz_mindlin`]);
    /// 0 gives LAMMPS' explicit damping.
    pub implicit_dt: f64,
    /// The edge correction of contacts that begin or end within the step (module `edge`):
    /// `Some(reach)` with the farthest two surfaces can approach or part in one step
    /// (which bounds the separated pairs worth looking at), or `None` for off.
    pub edge_reach: Option<f64>,
}

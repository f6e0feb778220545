//! The Hertz–Mindlin contact model (thesis eq. 2.4) and the pass over particle pairs.

mod hertz;
mod pairs;
mod tangential;

pub use hertz::{elastic_energy, hertz_mindlin, ContactGeometry, ContactOutput, Kinematics};
pub use pairs::{pair_forces, PairBuffers, PairContact};
pub use tangential::{MindlinHistory, MindlinProjected, NoFriction, Tangential};

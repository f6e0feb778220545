//! On-the-fly observables, computed only when asked for.

mod energy;
mod momentum;

pub use energy::{ElasticEnergy, KineticEnergy};
pub use momentum::Momentum;

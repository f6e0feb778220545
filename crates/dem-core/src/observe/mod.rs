//! On-the-fly observables, named as in the HDF5 contract. They are computed only when
//! asked for; the two that accumulate over every step (`collective_rotation`'s Theta_c and
//! `energy_balance`) are switched on when the system is built ([`Tracking`]).

mod angular_momentum;
mod bottom_layer;
mod center_of_mass;
mod collective_rotation;
mod coordination;
mod energy;
mod energy_balance;
mod moment_of_inertia;
mod momentum;
pub mod registry;
mod trackers;
mod vane_kinetic_energy;

/// Tracker states, for the system and checkpoints.
pub mod trackers_impl {
    pub use super::trackers::{CollectiveTracker, EnergyTracker};
}
mod wall_force;

pub use bottom_layer::BottomLayer;
pub use energy::{ElasticEnergy, KineticEnergy};
pub use energy_balance::EnergyBalance;
pub use momentum::Momentum;
pub use trackers::{Trackers, Tracking};
pub use wall_force::WallForce;

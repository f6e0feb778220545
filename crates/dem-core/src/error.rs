//! Typed errors of the kernel. Each variant names the offending value so that the
//! Python layer can show it unchanged.

use thiserror::Error;

/// Everything that can go wrong when building or stepping a [`crate::System`].
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DemError {
    /// A parameter is out of its admissible range (`name` says which one, with index).
    #[error("invalid value {name} = {value}: {expected}")]
    InvalidParameter { name: String, value: f64, expected: String },

    /// Arrays that must have one entry per particle (or species) disagree.
    #[error("{name} has length {got}, expected {expected}")]
    LengthMismatch { name: String, got: usize, expected: usize },

    /// A NaN or infinity in the input.
    #[error("{name}[{index}] is not finite ({value})")]
    NonFiniteInput { name: String, index: usize, value: f64 },

    /// A grain lies outside the simulation domain along a non-periodic axis.
    #[error("particle {particle} is outside the domain along axis {axis}: {value} not in [{lo}, {hi}]")]
    OutsideDomain { particle: usize, axis: usize, value: f64, lo: f64, hi: f64 },

    /// Two grains (or a grain and a wall) overlap more than the stated tolerance.
    #[error("initial overlap too deep between {first} and {second}: delta = {delta:.6e} m is {fraction:.4} of the smaller radius, limit {limit}")]
    Overlap { first: String, second: String, delta: f64, fraction: f64, limit: f64 },

    /// The time step exceeds the stability bound of the stiffest contact.
    #[error("time step dt = {dt:.6e} s is above the stability bound {bound:.6e} s of the stiffest contact ({contact})")]
    TimeStepTooLarge { dt: f64, bound: f64, contact: String },

    /// A periodic axis is too short for the interaction range.
    #[error("periodic length {length} along axis {axis} is shorter than twice the interaction range {range}")]
    DomainTooSmall { axis: usize, length: f64, range: f64 },

    /// A NaN/inf appeared during stepping.
    #[error("simulation diverged at step {step}: {quantity} of particle {particle} is not finite")]
    Diverged { step: u64, particle: usize, quantity: &'static str },

    /// A grain left the domain along a non-periodic axis during stepping.
    #[error("particle {particle} escaped the domain at step {step} along axis {axis} (position {value})")]
    Escaped { step: u64, particle: usize, axis: usize, value: f64 },

    /// A checkpoint does not fit the system it is loaded into.
    #[error("checkpoint does not match the system: {0}")]
    BadCheckpoint(String),
}

pub type Result<T> = std::result::Result<T, DemError>;

/// Check that `value` is finite and strictly positive.
pub fn require_positive(name: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DemError::InvalidParameter { name: name.into(), value, expected: "must be finite and > 0".into() })
    }
}

/// Check that `value` is finite and non-negative.
pub fn require_non_negative(name: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(DemError::InvalidParameter { name: name.into(), value, expected: "must be finite and >= 0".into() })
    }
}

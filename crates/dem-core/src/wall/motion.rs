//! Prescribed wall motion.

use std::f64::consts::PI;

use crate::state::Vec3;

/// Displacement of a wall from its rest position as a function of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    Static,
    /// `u(t) = amplitude * direction * sin(2 pi f t + phase)` (thesis eq. 1.2 with
    /// `Gamma = A (2 pi f)^2 / g`).
    Sine { amplitude: f64, frequency: f64, phase: f64, direction: Vec3 },
}

impl Motion {
    /// Displacement and velocity at time `t`.
    pub fn at(&self, t: f64) -> (Vec3, Vec3) {
        match *self {
            Motion::Static => (Vec3::zeros(), Vec3::zeros()),
            Motion::Sine { amplitude, frequency, phase, direction } => {
                let w = 2.0 * PI * frequency;
                let arg = w * t + phase;
                (direction * (amplitude * arg.sin()), direction * (amplitude * w * arg.cos()))
            }
        }
    }
}

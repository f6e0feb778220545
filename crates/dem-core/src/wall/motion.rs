//! The drive: prescribed displacement of the container (the group of driven walls).

use std::f64::consts::PI;

use crate::state::Vec3;

/// Displacement of the driven walls from their rest position.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    Static,
    /// `u(t) = amplitude * direction * sin(2 pi f t + phase)` (thesis eq. 1.2, with
    /// `Gamma = A (2 pi f)^2 / g`).
    Sine { amplitude: f64, frequency: f64, phase: f64, direction: Vec3 },
    /// Band-limited Gaussian noise (the experiment's shaker signal, sec. 2.1.1).
    Noise(NoiseDrive),
}

impl Drive {
    /// Displacement and velocity at time `t` (for `Noise`, at the time its state was last
    /// advanced to).
    pub fn at(&self, t: f64) -> (Vec3, Vec3) {
        match self {
            Drive::Static => (Vec3::zeros(), Vec3::zeros()),
            Drive::Sine { amplitude, frequency, phase, direction } => {
                let w = 2.0 * PI * frequency;
                let arg = w * t + phase;
                (direction * (amplitude * arg.sin()), direction * (amplitude * w * arg.cos()))
            }
            Drive::Noise(n) => n.current(),
        }
    }

    /// Move the drive's internal state forward by one step (only noise has state).
    pub fn advance(&mut self) {
        if let Drive::Noise(n) = self {
            n.advance();
        }
    }
}

/// A random-phase multisine: `M` components equally spaced across `[f1, f2]` with equal
/// acceleration amplitudes (a flat acceleration spectrum in the band, none outside) and
/// phases drawn from the seed. By the central limit theorem it is Gaussian for large `M`;
/// it repeats after `M / (f2 - f1)` seconds.
///
/// Gamma of a noise drive is defined as `sqrt(2) a_rms / g`: the peak acceleration of the
/// sine with the same mean-square acceleration, so that the thesis' sine definition
/// `A (2 pi f)^2 / g` is recovered for a single component.
///
/// Each component is a unit phasor turned by `exp(i w dt)` every step (one complex product
/// per component instead of a sine); the phasors are part of the checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseDrive {
    pub direction: Vec3,
    /// Angular frequencies and displacement amplitudes of the components.
    pub omega: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// `(cos, sin)` of each component's phase now, and of its increment per step.
    pub phasor: Vec<[f64; 2]>,
    turn: Vec<[f64; 2]>,
}

impl NoiseDrive {
    pub fn new(gamma: f64, band: [f64; 2], components: usize, seed: u64, dt: f64, t0: f64, g: f64, direction: Vec3) -> Self {
        let a_rms = gamma * g / 2f64.sqrt();
        let a_k = a_rms * (2.0 / components as f64).sqrt();
        let df = (band[1] - band[0]) / components as f64;
        let mut rng = SplitMix64(seed);
        let mut omega = Vec::with_capacity(components);
        let mut amplitude = Vec::with_capacity(components);
        let mut phasor = Vec::with_capacity(components);
        let mut turn = Vec::with_capacity(components);
        for k in 0..components {
            let w = 2.0 * PI * (band[0] + (k as f64 + 0.5) * df);
            let phase = 2.0 * PI * rng.uniform() + w * t0;
            omega.push(w);
            amplitude.push(a_k / (w * w));
            phasor.push([phase.cos(), phase.sin()]);
            turn.push([(w * dt).cos(), (w * dt).sin()]);
        }
        Self { direction: direction.normalize(), omega, amplitude, phasor, turn }
    }

    /// Displacement `sum u_k sin(phi_k)` and velocity `sum u_k w_k cos(phi_k)` along `direction`.
    pub fn current(&self) -> (Vec3, Vec3) {
        let (mut u, mut v) = (0.0, 0.0);
        for ((p, a), w) in self.phasor.iter().zip(&self.amplitude).zip(&self.omega) {
            u += a * p[1];
            v += a * w * p[0];
        }
        (self.direction * u, self.direction * v)
    }

    fn advance(&mut self) {
        for (p, t) in self.phasor.iter_mut().zip(&self.turn) {
            let (c, s) = (p[0] * t[0] - p[1] * t[1], p[0] * t[1] + p[1] * t[0]);
            // Renormalise so that round-off does not change the amplitude over 1e8 steps.
            let norm = (c * c + s * s).sqrt();
            *p = [c / norm, s / norm];
        }
    }
}

/// SplitMix64: a small, well-known generator, so that a seed means the same drive on
/// every platform and version.
struct SplitMix64(u64);

impl SplitMix64 {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_acceleration_has_the_target_rms() {
        let dt = 1e-5;
        let mut d = NoiseDrive::new(40.0, [200.0, 400.0], 512, 7, dt, 0.0, 9.81, Vec3::z());
        // rms acceleration from finite differences of the velocity over a long stretch.
        let n = 200_000;
        let mut v_prev = d.current().1.z;
        let mut sum = 0.0;
        for _ in 0..n {
            d.advance();
            let v = d.current().1.z;
            sum += ((v - v_prev) / dt).powi(2);
            v_prev = v;
        }
        let gamma = 2f64.sqrt() * (sum / n as f64).sqrt() / 9.81;
        assert!((gamma / 40.0 - 1.0).abs() < 0.02, "Gamma = {gamma}");
    }
}

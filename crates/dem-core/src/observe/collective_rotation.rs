//! `collective_rotation`: the mean angular velocity of the grains about the container axis,
//! Omega_c (eq. 3.1a with eq. 3.1b), and its time integral Theta_c (eq. 3.2).

use crate::state::NO_BODY;
use crate::system::System;

impl System {
    /// Omega_c = (1/N) sum_i (r_i x v_i)_z / rho_i^2 over free grains, about the vertical
    /// axis through `axis`. Grains exactly on the axis contribute zero.
    pub fn omega_c(&self, axis: [f64; 2]) -> f64 {
        let p = &self.parts;
        let (mut sum, mut count) = (0.0, 0usize);
        for i in 0..p.len() {
            if p.body[i] != NO_BODY {
                continue;
            }
            let (x, y) = (p.position[i].x - axis[0], p.position[i].y - axis[1]);
            let rho2 = x * x + y * y;
            if rho2 > 0.0 {
                sum += (x * p.velocity[i].y - y * p.velocity[i].x) / rho2;
            }
            count += 1;
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// (Omega_c, Theta_c) when the collective rotation is tracked.
    pub fn collective_rotation(&self) -> Option<(f64, f64)> {
        self.trackers.collective.map(|c| (self.omega_c(c.axis), c.theta_c))
    }
}

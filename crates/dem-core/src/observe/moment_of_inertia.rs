//! `moment_of_inertia`: the grains' moment of inertia about the container axis,
//! I(t) = sum_i m_i r_i^2 (eq. 3.4; fig. 3.7 compares the spectrum of M_c^ax with that of
//! I Omega_c), with r_i the horizontal distance of grain i's centre from the axis, as in
//! eq. 3.1b. The grains count as point masses, as in eq. 3.4 (their own 2/5 m R^2 is left out).

use crate::state::NO_BODY;
use crate::system::System;

impl System {
    /// I = sum m_i ((x_i - axis_x)^2 + (y_i - axis_y)^2) over free grains, kg m^2.
    pub fn axial_moment_of_inertia(&self, axis: [f64; 2]) -> f64 {
        let p = &self.parts;
        (0..p.len())
            .filter(|&i| p.body[i] == NO_BODY)
            .map(|i| {
                let (x, y) = (p.position[i].x - axis[0], p.position[i].y - axis[1]);
                p.mass[i] * (x * x + y * y)
            })
            .sum()
    }
}

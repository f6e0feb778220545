//! `angular_momentum` about the container axis (sec. 3.1.4): the axial part
//! M_ax = sum m (r x v)_z and the rotational part M_rot = sum 2/5 m R^2 omega_z, free grains.

use crate::state::NO_BODY;
use crate::system::System;

impl System {
    pub fn angular_momentum(&self, axis: [f64; 2]) -> (f64, f64) {
        let p = &self.parts;
        let (mut m_ax, mut m_rot) = (0.0, 0.0);
        for i in 0..p.len() {
            if p.body[i] != NO_BODY {
                continue;
            }
            let (x, y) = (p.position[i].x - axis[0], p.position[i].y - axis[1]);
            m_ax += p.mass[i] * (x * p.velocity[i].y - y * p.velocity[i].x);
            m_rot += p.inertia(i) * p.omega[i].z;
        }
        (m_ax, m_rot)
    }
}

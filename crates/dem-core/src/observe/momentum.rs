//! Linear and angular momentum.

use crate::state::Vec3;
use crate::system::System;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    pub linear: Vec3,
    /// Orbital part `sum m x × v` about the origin (unwrapped positions).
    pub orbital: Vec3,
    /// Spin part `sum I omega`.
    pub spin: Vec3,
}

impl System {
    pub fn momentum(&self) -> Momentum {
        let p = &self.parts;
        let mut m = Momentum { linear: Vec3::zeros(), orbital: Vec3::zeros(), spin: Vec3::zeros() };
        for i in 0..p.len() {
            let x = self.domain.unwrap(&p.position[i], &p.image[i]);
            let mv = p.velocity[i] * p.mass[i];
            m.linear += mv;
            m.orbital += x.cross(&mv);
            m.spin += p.omega[i] * p.inertia(i);
        }
        m
    }
}

impl System {
    /// Number of sphere–sphere pairs currently overlapping.
    pub fn contact_count(&self) -> usize {
        let p = &self.parts;
        self.list
            .pairs
            .iter()
            .filter(|pair| {
                let (i, j) = (pair[0] as usize, pair[1] as usize);
                let d = self.domain.minimum_image(p.position[i] - p.position[j]).norm_squared();
                let s = p.radius[i] + p.radius[j];
                d < s * s
            })
            .count()
    }
}

//! `center_of_mass`: position (unwrapped) and velocity of the free grains' centre of mass.

use crate::state::{Vec3, NO_BODY};
use crate::system::System;

impl System {
    pub fn center_of_mass(&self) -> (Vec3, Vec3) {
        let p = &self.parts;
        let (mut m, mut x, mut v) = (0.0, Vec3::zeros(), Vec3::zeros());
        for i in 0..p.len() {
            if p.body[i] != NO_BODY {
                continue;
            }
            m += p.mass[i];
            x += self.domain.unwrap(&p.position[i], &p.image[i]) * p.mass[i];
            v += p.velocity[i] * p.mass[i];
        }
        if m > 0.0 { (x / m, v / m) } else { (x, v) }
    }
}

//! `wall_force`: the force the grains exert on a wall (normal and tangential parts), and
//! the vertical force of each grain on it (the bottom profile of sec. 5.2.2).

use crate::state::Vec3;
use crate::system::System;

#[derive(Debug, Clone, PartialEq)]
pub struct WallForce {
    pub normal: Vec3,
    pub tangential: Vec3,
    /// Vertical force of each grain on the wall, in tag order.
    pub profile: Vec<f64>,
}

impl System {
    /// The force of the last step on wall `w`, if that wall is recorded.
    pub fn wall_force(&self, w: usize) -> Option<WallForce> {
        if !self.recorded.get(w).copied().unwrap_or(false) {
            return None;
        }
        let rec = &self.wall_record[w];
        let mut out = WallForce { normal: Vec3::zeros(), tangential: Vec3::zeros(), profile: vec![0.0; self.len()] };
        for (i, f) in rec.iter().enumerate() {
            // Reaction: the grain pushes the wall with the opposite of the wall's force on it.
            out.normal -= f[0];
            out.tangential -= f[1];
            out.profile[self.parts.tag[i] as usize] = -(f[0].z + f[1].z);
        }
        Some(out)
    }
}

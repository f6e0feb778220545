//! `coordination`: the mean number of grain–grain contacts per free grain, Z (sec. 5.2.1),
//! counting pairs closer than `R_i + R_j + tolerance * min(R_i, R_j)`.

use crate::state::NO_BODY;
use crate::system::System;

impl System {
    pub fn coordination(&self, tolerance: f64) -> f64 {
        let p = &self.parts;
        let free = (0..p.len()).filter(|&i| p.body[i] == NO_BODY).count();
        if free == 0 {
            return 0.0;
        }
        let contacts = self
            .list
            .pairs
            .iter()
            .filter(|pair| {
                let (i, j) = (pair[0] as usize, pair[1] as usize);
                if p.body[i] != NO_BODY || p.body[j] != NO_BODY {
                    return false;
                }
                let reach = p.radius[i] + p.radius[j] + tolerance * p.radius[i].min(p.radius[j]);
                self.domain.minimum_image(p.position[i] - p.position[j]).norm_squared() < reach * reach
            })
            .count();
        2.0 * contacts as f64 / free as f64
    }
}

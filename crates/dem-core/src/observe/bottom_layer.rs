//! `bottom_layer`: the grains resting on a plane wall (the vibrating plate of the quasi-2D
//! layers, sec. 5.2.2) and their contact with it (fig. 5.5). A grain of radius R_j
//! compenetrates the plate by delta_j = R_j - d_j, d_j the distance of its centre from the
//! plane (positive part); it belongs to the bottom layer when its gap d_j - R_j is below
//! `tolerance` R_j. The next layer sits higher: in the hexagonal crystals of sec. 5.1.3 its gap
//! is sqrt(3) R, so the default tolerance 0.5 (as `granrust.analysis.bottom_layer`'s half
//! radius) separates them; a random polydisperse layer may need a smaller one. The x-velocities of the bottom grains sum to
//! v_x = sum_j v_xj, the abscissa of fig. 5.5b-d: the plate's tangential force F_x^T acts on
//! these grains only.

use crate::error::{DemError, Result};
use crate::state::NO_BODY;
use crate::system::System;
use crate::wall::Shape;

#[derive(Debug, Clone, PartialEq)]
pub struct BottomLayer {
    /// sum of v_x over the bottom grains, m/s.
    pub vx_sum: f64,
    /// Number of bottom grains.
    pub count: usize,
    /// Compenetration max(0, R_j - d_j) of each grain with the plate, in tag order (every
    /// grain, not only the bottom ones; zero for body spheres), m.
    pub compenetration: Vec<f64>,
}

impl System {
    /// The bottom layer on plane wall `w` now, grains with gap below `tolerance` x radius.
    pub fn bottom_layer(&self, w: usize, tolerance: f64) -> Result<BottomLayer> {
        let plane = match self.walls.get(w).map(|wall| &wall.shape) {
            Some(Shape::Plane(plane)) => *plane,
            Some(_) => return Err(not_a_plane(w, "is not a plane")),
            None => return Err(not_a_plane(w, &format!("does not exist (the system has {} walls)", self.walls.len()))),
        };
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(DemError::InvalidParameter {
                name: "bottom_layer.tolerance".into(),
                value: tolerance,
                expected: "a fraction of the grain radius, finite and >= 0".into(),
            });
        }
        // The plane moves with the drive (or is the lid): its offset now.
        let point = plane.point + self.wall_motion(w).0;
        let p = &self.parts;
        let mut out = BottomLayer { vx_sum: 0.0, count: 0, compenetration: vec![0.0; p.len()] };
        for i in 0..p.len() {
            if p.body[i] != NO_BODY {
                continue;
            }
            let gap = (p.position[i] - point).dot(&plane.normal) - p.radius[i];
            out.compenetration[p.tag[i] as usize] = (-gap).max(0.0);
            if gap < tolerance * p.radius[i] {
                out.vx_sum += p.velocity[i].x;
                out.count += 1;
            }
        }
        Ok(out)
    }
}

fn not_a_plane(w: usize, what: &str) -> DemError {
    DemError::InvalidParameter {
        name: "bottom_layer.wall".into(),
        value: w as f64,
        expected: format!("a plane wall for the plate; wall {w} {what}"),
    }
}

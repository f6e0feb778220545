//! The inner surface of a vertical cylinder.

use super::Surface;
use crate::state::Vec3;

/// Grains live inside `{(x - cx)^2 + (y - cy)^2 < radius^2}`; the axis is vertical (z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    pub axis: [f64; 2],
    pub radius: f64,
}

impl Cylinder {
    /// Distance of `x` from the surface, positive inside.
    pub fn distance(&self, x: &Vec3) -> f64 {
        self.radius - (x.x - self.axis[0]).hypot(x.y - self.axis[1])
    }
}

impl Surface for Cylinder {
    #[inline(always)]
    fn contact(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let (dx, dy) = (centre.x - self.axis[0], centre.y - self.axis[1]);
        let rho2 = dx * dx + dy * dy;
        let inner = self.radius - r;
        if inner > 0.0 && rho2 <= inner * inner {
            return None;
        }
        let rho = rho2.sqrt();
        if rho == 0.0 {
            return None; // a grain wider than the cylinder touches it all round: no direction
        }
        Some((Vec3::new(-dx / rho, -dy / rho, 0.0), r - (self.radius - rho)))
    }
}

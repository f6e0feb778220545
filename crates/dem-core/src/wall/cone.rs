//! A funnel: a cone with its apex down on a vertical axis, the base of the thesis'
//! cone-based cylinder (sec. 2.1.1).

use super::Surface;
use crate::state::Vec3;

/// The surface `z = apex.z + rho tan(slope)`, `rho` the distance from the axis through the
/// apex; grains live above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    pub apex: Vec3,
    /// Angle of the surface above the horizontal, in (0, pi/2).
    pub slope: f64,
    sin: f64,
    cos: f64,
}

impl Cone {
    pub fn new(apex: Vec3, slope: f64) -> Self {
        Self { apex, slope, sin: slope.sin(), cos: slope.cos() }
    }
}

impl Surface for Cone {
    /// Closest point in the grain's meridional half-plane (for a grain above the surface it
    /// is never the apex). A grain exactly on the axis touches the cone along a ring; the
    /// resultant of a ring contact is vertical, so the normal is then taken vertical
    /// (finite at the apex, where LAMMPS' curvature-aware region walls give NaN).
    #[inline(always)]
    fn contact(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let d = centre - self.apex;
        let rho = (d.x * d.x + d.y * d.y).sqrt();
        // Signed distance to the generating line, positive above the surface.
        let dist = d.z * self.cos - rho * self.sin;
        if dist >= r {
            return None;
        }
        let normal = if rho > 0.0 {
            Vec3::new(-self.sin * d.x / rho, -self.sin * d.y / rho, self.cos)
        } else {
            Vec3::z()
        };
        Some((normal, r - dist))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_perpendicular_to_the_generating_line() {
        let cone = Cone::new(Vec3::zeros(), 0.3);
        // A point at distance 1 mm above the surface, at rho = 10 mm.
        let foot = Vec3::new(0.01, 0.0, 0.01 * 0.3f64.tan());
        let n = Vec3::new(-0.3f64.sin(), 0.0, 0.3f64.cos());
        let centre = foot + n * 1e-3;
        let (normal, delta) = cone.contact(&centre, 2e-3).unwrap();
        assert!((delta - 1e-3).abs() < 1e-15);
        assert!((normal - n).norm() < 1e-14);
        assert!(cone.contact(&centre, 0.9e-3).is_none());
    }

    #[test]
    fn apex_contact_is_vertical_and_finite() {
        let cone = Cone::new(Vec3::new(0.0, 0.0, 0.0), 0.3);
        let (normal, delta) = cone.contact(&Vec3::new(0.0, 0.0, 1e-3), 2e-3).unwrap();
        assert_eq!(normal, Vec3::z());
        assert!((delta - (2e-3 - 1e-3 * 0.3f64.cos())).abs() < 1e-15);
    }
}

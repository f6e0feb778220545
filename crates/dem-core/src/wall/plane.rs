//! An infinite plane.

use super::Surface;
use crate::state::Vec3;

/// The half-space boundary `{x : (x - point) . normal = 0}`; grains live on the side the
/// normal points to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub point: Vec3,
    /// Unit normal pointing into the domain.
    pub normal: Vec3,
}

impl Plane {
    pub fn new(point: Vec3, normal: Vec3) -> Self {
        Self { point, normal: normal.normalize() }
    }

    /// Signed distance of `x` from the plane, positive on the grains' side.
    #[inline(always)]
    pub fn distance(&self, x: &Vec3) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

impl Surface for Plane {
    #[inline(always)]
    fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        let d = self.distance(centre);
        (d < radius).then_some((self.normal, radius - d))
    }
}

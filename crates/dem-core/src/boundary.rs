//! The simulation domain: an axis-aligned box, periodic along any subset of axes.

use crate::state::Vec3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    pub lo: Vec3,
    pub hi: Vec3,
    pub periodic: [bool; 3],
}

impl Domain {
    pub fn length(&self) -> Vec3 {
        self.hi - self.lo
    }

    pub fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// Minimum-image separation along periodic axes (valid when each periodic length is
    /// at least twice the interaction range, which the system checks). Positions are wrapped
    /// at every neighbour build and move less than half a skin between builds, so one
    /// conditional shift suffices (a call to `round` costs a tenth of a step).
    #[inline(always)]
    pub fn minimum_image(&self, mut d: Vec3) -> Vec3 {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.hi[a] - self.lo[a];
                if d[a] > 0.5 * l {
                    d[a] -= l;
                } else if d[a] < -0.5 * l {
                    d[a] += l;
                }
            }
        }
        d
    }

    /// Wrap a position back into the box along periodic axes, updating its image counter.
    pub fn wrap(&self, x: &mut Vec3, image: &mut [i32; 3]) {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.hi[a] - self.lo[a];
                let shift = ((x[a] - self.lo[a]) / l).floor();
                if shift != 0.0 {
                    x[a] -= shift * l;
                    image[a] += shift as i32;
                }
            }
        }
    }

    /// Position with the periodic images undone.
    #[inline]
    pub fn unwrap(&self, x: &Vec3, image: &[i32; 3]) -> Vec3 {
        let l = self.length();
        Vec3::new(
            x[0] + image[0] as f64 * l[0],
            x[1] + image[1] as f64 * l[1],
            x[2] + image[2] as f64 * l[2],
        )
    }

    /// The corners a position must lie between to be finite and not escaped (see
    /// [`Self::escaped_axis`]): the box along closed axes, the largest finite numbers along
    /// periodic ones. NaN lies between none.
    pub fn keep_bounds(&self) -> (Vec3, Vec3) {
        let pick = |a: usize, bound: f64, open: f64| if self.periodic[a] { open } else { bound };
        let lo = Vec3::new(pick(0, self.lo.x, f64::MIN), pick(1, self.lo.y, f64::MIN), pick(2, self.lo.z, f64::MIN));
        let hi = Vec3::new(pick(0, self.hi.x, f64::MAX), pick(1, self.hi.y, f64::MAX), pick(2, self.hi.z, f64::MAX));
        (lo, hi)
    }

    /// First non-periodic axis along which `x` lies outside the box (a NaN is outside).
    #[inline]
    #[allow(clippy::nonminimal_bool)] // written as "not inside" so that NaN counts as outside
    pub fn escaped_axis(&self, x: &Vec3) -> Option<usize> {
        (0..3).find(|&a| !self.periodic[a] && !(x[a] >= self.lo[a] && x[a] <= self.hi[a]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_then_unwrap_is_identity() {
        let d = Domain { lo: Vec3::zeros(), hi: Vec3::new(1.0, 2.0, 3.0), periodic: [true, true, false] };
        let orig = Vec3::new(2.25, -0.5, 1.0);
        let mut x = orig;
        let mut img = [0; 3];
        d.wrap(&mut x, &mut img);
        assert_eq!(img, [2, -1, 0]);
        assert!((x - Vec3::new(0.25, 1.5, 1.0)).norm() < 1e-15);
        assert!((d.unwrap(&x, &img) - orig).norm() < 1e-15);
    }

    #[test]
    fn minimum_image_picks_nearest_copy() {
        let d = Domain { lo: Vec3::zeros(), hi: Vec3::new(1.0, 1.0, 1.0), periodic: [true, false, false] };
        let m = d.minimum_image(Vec3::new(0.9, 0.9, 0.0));
        assert!((m - Vec3::new(-0.1, 0.9, 0.0)).norm() < 1e-15);
    }
}

//! A funnel: a cone with its apex down on a vertical axis, the base of the thesis'
//! cone-based cylinder (sec. 2.1.1).
//!
//! A sphere touches a smooth surface where the surface's normal line passes through its
//! centre. For a cone there are two such points in the sphere's meridian plane (the plane
//! through the axis and the centre), one on each generator of the V the plane cuts: the
//! closest point, on the near generator, and the foot on the opposite generator (a saddle
//! of the distance: nearest along the generator, farthest round the ring). Away from the
//! axis only the near one is within reach. A sphere close to the axis overlaps both, and
//! each is a Hertz contact with its own history ([`Cone::contact`], [`Cone::opposite`]):
//! the lateral force `sin(slope) (F_near - F_far)` then goes continuously through zero on
//! the axis, a central restoring force the wall's damping settles, and a sphere on the axis
//! rests on two symmetric contacts whose vertical forces carry its weight. With the near
//! contact alone the lateral force would be `sin(slope) F` towards the axis whatever the
//! distance, flipping as the centre crosses it: a resting grain chattered there for ever.
//!
//! The two contacts are labelled near and far by the grain's present meridian direction.
//! When the centre crosses the axis (the meridian plane turned by more than a right angle
//! in a step) the labels change places and the histories are exchanged with them, so each
//! stays with its generator ([`Cone::carry`]). Otherwise, as for every wall, a spring
//! follows its contact's normal by the length-keeping turn into the new tangent plane.
//!
//! Not solved: a grain that closes in on the axis off the meridian planes of the
//! coordinate axes ends, once round-off sets its meridian direction, in a bounce and spin
//! of a few 1e-6 m/s about the axis at sub-nanometre distances, which the damping does not
//! remove: the pair of contacts turns about the axis with the meridian plane, and the
//! springs that carry part of the weight, turned into the new tangent planes, lag behind in
//! opposite directions and twist the grain (test `cone_apex`). A grain in such a plane
//! (on the axis, or off it along x or y) settles to round-off.

use super::Surface;
use crate::contact::ContactHistory;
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

    /// The horizontal unit vector `e` from the axis towards `d` (relative to the apex) and
    /// the distance `d . e` of the centre from the axis along it; `e` is `x` on the axis
    /// (both contacts are then mirror images, whatever the direction).
    #[inline(always)]
    fn meridian(d: &Vec3) -> (f64, f64, f64) {
        let rho = (d.x * d.x + d.y * d.y).sqrt();
        if rho > 0.0 {
            (d.x / rho, d.y / rho, rho)
        } else {
            (1.0, 0.0, 0.0)
        }
    }

    /// The contact on the opposite generator of the grain's meridian plane, if the sphere
    /// reaches it: unit normal and overlap, as [`Surface::contact`]. Its foot is where the
    /// normal through the centre meets that generator, or the apex if that line meets it
    /// below the apex (a sphere sunk deep into the tip; the apex is the generator's end).
    #[inline(always)]
    pub fn opposite(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let d = centre - self.apex;
        let (ex, ey, rho) = Self::meridian(&d);
        let dist = d.z * self.cos + rho * self.sin;
        if dist >= r {
            return None;
        }
        // Position of the foot along the generator, from the apex.
        if d.z * self.sin - rho * self.cos >= 0.0 {
            return Some((Vec3::new(self.sin * ex, self.sin * ey, self.cos), r - dist));
        }
        let to_apex = d.norm();
        (to_apex < r && to_apex > 0.0).then(|| (d / to_apex, r - to_apex))
    }

    /// Carry the histories of the near and far contacts (`history[0]`, `history[1]`)
    /// from the meridian direction the centre had at `before` to the present one: when the
    /// centre crossed the axis (the direction turned by more than a right angle) the two
    /// contacts changed places, and so do their histories.
    #[inline(always)]
    pub fn carry(&self, centre: &Vec3, before: &Vec3, history: &mut [ContactHistory]) {
        let (ex, ey, _) = Self::meridian(&(centre - self.apex));
        let (bx, by, _) = Self::meridian(&(before - self.apex));
        if bx * ex + by * ey < 0.0 {
            history.swap(0, 1);
        }
    }
}

impl Surface for Cone {
    const CONTACTS: usize = 2;

    /// Closest point in the grain's meridional half-plane (for a grain above the surface it
    /// is never the apex): the near generator's contact.
    #[inline(always)]
    fn contact(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let d = centre - self.apex;
        let (ex, ey, rho) = Self::meridian(&d);
        // Signed distance to the generating line, positive above the surface.
        let dist = d.z * self.cos - rho * self.sin;
        if dist >= r {
            return None;
        }
        Some((Vec3::new(-self.sin * ex, -self.sin * ey, self.cos), r - dist))
    }

    #[inline(always)]
    fn second_contact(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        self.opposite(centre, r)
    }

    #[inline(always)]
    fn follow(&self, centre: &Vec3, before: &Vec3, history: &mut [ContactHistory]) {
        self.carry(centre, before, history)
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
        // Far from the axis the opposite generator is out of reach.
        assert!(cone.opposite(&centre, 2e-3).is_none());
    }

    #[test]
    fn on_the_axis_two_mirror_contacts_with_a_vertical_resultant() {
        let cone = Cone::new(Vec3::new(0.0, 0.0, 0.0), 0.3);
        let centre = Vec3::new(0.0, 0.0, 1e-3);
        let (n1, d1) = cone.contact(&centre, 2e-3).unwrap();
        let (n2, d2) = cone.opposite(&centre, 2e-3).unwrap();
        assert_eq!(d1, d2);
        assert!((d1 - (2e-3 - 1e-3 * 0.3f64.cos())).abs() < 1e-15);
        assert_eq!(n1 + n2, Vec3::new(0.0, 0.0, 2.0 * 0.3f64.cos()));
    }

    #[test]
    fn the_contacts_swap_smoothly_through_the_axis() {
        // Just either side of the axis the near contact of one side is the far contact of
        // the other: same normal, and the overlap moved with the centre.
        let cone = Cone::new(Vec3::new(0.1, -0.2, 0.05), 0.3);
        let (a, b) = (Vec3::new(0.1 + 1e-9, -0.2, 0.0511), Vec3::new(0.1 - 1e-9, -0.2, 0.0511));
        let (near_a, far_a) = (cone.contact(&a, 2e-3).unwrap(), cone.opposite(&a, 2e-3).unwrap());
        let (near_b, far_b) = (cone.contact(&b, 2e-3).unwrap(), cone.opposite(&b, 2e-3).unwrap());
        assert!((near_a.0 - far_b.0).norm() < 1e-15 && (far_a.0 - near_b.0).norm() < 1e-15);
        // The overlap of each generator changes by sin(slope) times the 2 nm step.
        let step = 2e-9 * 0.3f64.sin() + 1e-16;
        assert!((near_a.1 - far_b.1).abs() < step && (far_a.1 - near_b.1).abs() < step);
        let touched = |x: f64| ContactHistory { shear: Vec3::new(x, 0.0, 0.0), normal_force: 1.0, damping: 0.0 };
        let mut h = [touched(1.0), touched(2.0)];
        cone.carry(&b, &a, &mut h);
        assert_eq!((h[0].shear.x, h[1].shear.x), (2.0, 1.0));
        cone.carry(&b, &b, &mut h);
        assert_eq!((h[0].shear.x, h[1].shear.x), (2.0, 1.0));
    }

    #[test]
    fn the_opposite_contact_ends_where_its_overlap_vanishes() {
        let cone = Cone::new(Vec3::zeros(), 0.3);
        let (s, c) = (0.3f64.sin(), 0.3f64.cos());
        // Centre at height z on the axis would overlap by 1e-6; off the axis by rho the far
        // overlap is 1e-6 - rho sin.
        let z = (2e-3 - 1e-6) / c;
        let rho = 0.5e-6 / s;
        let (_, d) = cone.opposite(&Vec3::new(0.0, rho, z), 2e-3).unwrap();
        assert!((d - 0.5e-6).abs() < 1e-15);
        assert!(cone.opposite(&Vec3::new(0.0, 1.01e-6 / s, z), 2e-3).is_none());
    }

    #[test]
    fn a_sphere_sunk_into_the_tip_touches_the_apex_continuously() {
        let cone = Cone::new(Vec3::zeros(), 0.3);
        let (s, c) = (0.3f64.sin(), 0.3f64.cos());
        // Where the far foot reaches the apex, z sin = rho cos, both rules agree.
        let rho = 0.3e-3;
        let on = Vec3::new(rho, 0.0, rho * c / s);
        let (na, da) = cone.opposite(&(on + Vec3::new(0.0, 0.0, 1e-12)), 2e-3).unwrap();
        let (nb, db) = cone.opposite(&(on - Vec3::new(0.0, 0.0, 1e-12)), 2e-3).unwrap();
        assert!((na - nb).norm() < 1e-8 && (da - db).abs() < 1e-11);
    }
}

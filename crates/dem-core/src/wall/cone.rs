//! A funnel: a cone with its apex down on a vertical axis, the base of the thesis'
//! cone-based cylinder (sec. 2.1.1).
//!
//! A sphere touches a smooth surface where the surface's normal line passes through its
//! centre. Away from the axis that is the closest point, on the near generator of the
//! sphere's meridian plane (the plane through the axis and the centre). Near the apex the
//! surface is not smooth on the sphere's scale and the sphere touches it round a ring; the
//! wall takes four points of that ring, each a Hertz contact with its own history, on the
//! generators of the meridian plane and of the plane a quarter turn from it:
//! - the near generator ([`Surface::contact`] of [`Cone`]);
//! - the opposite one ([`Cone::opposite`]), the foot of the normal through the centre on the
//!   other side of the V (a saddle of the distance: nearest along the generator, farthest
//!   round the ring). With the near one it makes the lateral force
//!   `sin(slope) (F_near - F_far)` go continuously through zero on the axis. With the near
//!   contact alone that force would be `sin(slope) F` towards the axis whatever the
//!   distance, flipping as the centre crosses it: a resting grain chattered there for ever;
//! - the two side generators ([`Cone::side`]), whose distance `sqrt(rho^2 + (z cos)^2)`
//!   depends on the distance `rho` from the axis only at second order; their lateral forces
//!   cancel. Without them the grain could roll round the axis at no cost, a mode the near
//!   and opposite contacts do not damp since both follow it round: a grain released off the
//!   x and y meridian planes was left orbiting, and the whirling shear springs fed the
//!   orbit (5e-3 m/s after 100 s). The side contacts see the orbit as an approach velocity
//!   and damp it (test `cone_apex`).
//!
//! The side contacts' normals lean out of the grain's meridian plane, so their damping
//! pushes round the axis: that is what removes the orbit, and a wall with friction exerts
//! such torques anyway. A frictionless cone must push along normals in planes through its
//! axis (the total angular momentum about it is then conserved, sec. 3.1.4), and without
//! friction there is no rolling mode to remove: it takes the near and opposite contacts
//! only ([`Surface::FRICTIONLESS_CONTACTS`]).
//!
//! On the axis the four contacts share the weight equally. The opposite contact ends at
//! `rho` about `delta / (2 sin(slope))`, the sides at about `delta / sin(slope)` (`delta` the
//! near overlap): beyond that a grain sees the cone as the single closest-point contact.
//!
//! The contacts are labelled by the grain's present meridian direction. When the centre
//! crosses the axis (the meridian plane turned by more than a right angle in a step) the
//! near and opposite labels change places, and so do the two sides; the histories are
//! exchanged with them, so each stays with its generator ([`Cone::carry`]). Otherwise, as
//! for every wall, a spring follows its contact's normal by the length-keeping turn into
//! the new tangent plane.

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

    /// Signed distance of `x` from the near generator of its meridian plane, positive above
    /// the surface: no farther than any of the four contacts' feet (the opposite and side
    /// generators and the apex are at least `d.z cos` away, `d = x - apex`).
    pub fn distance(&self, x: &Vec3) -> f64 {
        let d = x - self.apex;
        d.z * self.cos - d.x.hypot(d.y) * self.sin
    }

    /// The contact on the opposite generator of the grain's meridian plane, if the sphere
    /// reaches it: unit normal and overlap, as [`Surface::contact`]. Its foot is where the
    /// normal through the centre meets that generator, or the apex if that line meets it
    /// below the apex (a sphere sunk deep into the tip; the apex is the generator's end).
    #[inline(always)]
    pub fn opposite(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let d = centre - self.apex;
        // Its distance is at least `d.z cos`: most grains on the funnel are out of reach
        // before the square root.
        if d.z * self.cos >= r {
            return None;
        }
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
            history.swap(2, 3);
        }
    }

    /// The contact on the side generator a quarter turn from the grain's meridian plane
    /// (`side` = 1: counter-clockwise seen from above, -1: clockwise), if the sphere
    /// reaches it: unit normal and overlap. The centre is `rho` off the axis, so its
    /// distance to that generator, `sqrt(rho^2 + (z cos)^2)`, grows with `rho` only at
    /// second order; the two sides carry the same load and their lateral forces cancel.
    /// The foot must lie on the generator (above the apex).
    #[inline(always)]
    pub fn side(&self, centre: &Vec3, r: f64, side: f64) -> Option<(Vec3, f64)> {
        let d = centre - self.apex;
        let along = d.z * self.sin;
        let dist2 = d.x * d.x + d.y * d.y + d.z * d.z * self.cos * self.cos;
        if dist2 >= r * r || along <= 0.0 || dist2 == 0.0 {
            return None;
        }
        let (ex, ey, _) = Self::meridian(&d);
        let dist = dist2.sqrt();
        // Generator direction: cos(slope) times the horizontal unit vector a quarter turn
        // from e, plus sin(slope) up; the foot is `along` from the apex on it.
        let g = Vec3::new(-side * ey * self.cos, side * ex * self.cos, self.sin);
        Some(((d - g * along) / dist, r - dist))
    }
}

impl Surface for Cone {
    const CONTACTS: usize = 4;
    const FRICTIONLESS_CONTACTS: usize = 2;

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

    /// The opposite and side generators are at least `d.z cos` from the centre.
    #[inline(always)]
    fn further_in_reach(&self, centre: &Vec3, r: f64) -> bool {
        (centre.z - self.apex.z) * self.cos < r
    }

    #[inline(always)]
    fn further_contact(&self, k: usize, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        match k {
            1 => self.opposite(centre, r),
            2 => self.side(centre, r, 1.0),
            _ => self.side(centre, r, -1.0),
        }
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
    fn on_the_axis_four_contacts_round_the_ring_share_the_load() {
        let cone = Cone::new(Vec3::zeros(), 0.3);
        let centre = Vec3::new(0.0, 0.0, 1e-3);
        let found: Vec<_> = (0..4).map(|k| if k == 0 { cone.contact(&centre, 2e-3) } else { cone.further_contact(k, &centre, 2e-3) }.unwrap()).collect();
        let delta = 2e-3 - 1e-3 * 0.3f64.cos();
        assert!(found.iter().all(|(_, d)| (d - delta).abs() < 1e-15));
        let sum = found.iter().fold(Vec3::zeros(), |s, (n, _)| s + n);
        assert!((sum - Vec3::new(0.0, 0.0, 4.0 * 0.3f64.cos())).norm() < 1e-15);
        // The side normals are a quarter turn from the meridian plane (x on the axis).
        assert!(found[2].0.x.abs() < 1e-18 && found[3].0.x.abs() < 1e-18 && found[2].0.y < 0.0 && found[3].0.y > 0.0);
    }

    #[test]
    fn the_side_contacts_are_conservative_and_end_where_their_overlap_vanishes() {
        // Off the axis the two sides have one overlap, depending on rho at second order; the
        // sum of their normals, weighted by a force law f(delta), is minus the gradient of
        // the potential of f: their lateral parts cancel across the meridian plane.
        let (cone, r) = (Cone::new(Vec3::zeros(), 0.3), 2e-3);
        let c = Vec3::new(1.1e-6, -0.7e-6, (r - 1e-6) / 0.3f64.cos());
        let potential = |x: &Vec3| [1.0, -1.0].iter().filter_map(|&k| cone.side(x, r, k)).map(|(_, d)| d.powf(2.5)).sum::<f64>();
        let force = [1.0, -1.0].iter().filter_map(|&k| cone.side(&c, r, k)).fold(Vec3::zeros(), |f, (n, d)| f + n * 2.5 * d.powf(1.5));
        let h = 1e-10;
        for axis in 0..3 {
            let mut e = Vec3::zeros();
            e[axis] = h;
            let grad = (potential(&(c + e)) - potential(&(c - e))) / (2.0 * h);
            assert!((force[axis] + grad).abs() < 1e-6 * force.norm(), "axis {axis}: {} against {}", force[axis], -grad);
        }
        let (s1, s2) = (cone.side(&c, r, 1.0).unwrap(), cone.side(&c, r, -1.0).unwrap());
        assert_eq!(s1.1, s2.1);
        // At height z on the axis the overlap is r - z cos; at rho it is r - hypot(rho, z cos).
        let z = (r - 1e-6) / 0.3f64.cos();
        let edge = (r * r - (z * 0.3f64.cos()).powi(2)).sqrt();
        assert!(cone.side(&Vec3::new(0.999 * edge, 0.0, z), r, 1.0).is_some());
        assert!(cone.side(&Vec3::new(1.001 * edge, 0.0, z), r, 1.0).is_none());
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
        let mut h = [touched(1.0), touched(2.0), touched(3.0), touched(4.0)];
        cone.carry(&b, &a, &mut h);
        assert_eq!(h.map(|h| h.shear.x), [2.0, 1.0, 4.0, 3.0]);
        cone.carry(&b, &b, &mut h);
        assert_eq!(h.map(|h| h.shear.x), [2.0, 1.0, 4.0, 3.0]);
        // The side generators change places too: the left one of a is the right one of b
        // (the normals differ by the 2 nm step over the distance, the overlaps at second
        // order).
        let (left_a, right_b) = (cone.side(&a, 2e-3, 1.0).unwrap(), cone.side(&b, 2e-3, -1.0).unwrap());
        assert!((left_a.0 - right_b.0).norm() < 1.01 * 2e-9 / (2e-3 - left_a.1));
        assert!((left_a.1 - right_b.1).abs() < 1e-15);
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

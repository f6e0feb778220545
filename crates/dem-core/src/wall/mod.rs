//! Walls: surfaces a grain touches as a sphere of infinite radius and mass, optionally
//! moving with a prescribed displacement.

mod cone;
mod cylinder;
mod mesh;
mod motion;
mod pass;
mod plane;

pub use cone::Cone;
pub use cylinder::Cylinder;
pub use mesh::Mesh;
pub use motion::{Drive, NoiseDrive};
pub use pass::{wall_forces, MeshGaps, WallRecord};
pub use plane::Plane;

use crate::contact::ContactHistory;
use crate::species::ContactParams;
use crate::state::Vec3;

/// Where a wall applies the tangential force on a grain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeverArm {
    /// At the middle of the overlap, `R - delta/2` from the centre: the same rule as for
    /// sphere pairs (granrust's default).
    ContactPoint,
    /// At the sphere's surface, `R` from the centre, as LAMMPS' `fix wall/gran` does.
    Surface,
}

impl LeverArm {
    /// Factor `c` in `arm = R - c delta`.
    #[inline]
    pub fn overlap_factor(self) -> f64 {
        match self {
            LeverArm::ContactPoint => 0.5,
            LeverArm::Surface => 0.0,
        }
    }
}

/// The geometric primitives a wall can be.
#[derive(Debug, Clone)]
pub enum Shape {
    Plane(Plane),
    Cylinder(Cylinder),
    Cone(Cone),
    Mesh(Mesh),
}

impl Shape {
    /// Contact of a sphere with the shape in its rest frame.
    pub fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        match self {
            Shape::Plane(s) => s.contact(centre, radius),
            Shape::Cylinder(s) => s.contact(centre, radius),
            Shape::Cone(s) => s.contact(centre, radius),
            Shape::Mesh(s) => s.contact(centre, radius),
        }
    }

    /// Every contact of a sphere with the shape, in the order of its histories (the
    /// cone's second contact is its opposite generator near the axis).
    pub fn contacts(&self, centre: &Vec3, radius: f64) -> [Option<(Vec3, f64)>; 2] {
        match self {
            Shape::Cone(s) => [s.contact(centre, radius), s.opposite(centre, radius)],
            _ => [self.contact(centre, radius), None],
        }
    }

    /// How many contacts (and contact histories) a grain can have with the shape.
    pub fn contacts_per_grain(&self) -> usize {
        match self {
            Shape::Cone(_) => Cone::CONTACTS,
            _ => 1,
        }
    }

    /// Fresh contact histories for `n` grains: `contacts_per_grain` consecutive entries
    /// per grain slot.
    pub fn new_histories(&self, n: usize) -> Vec<ContactHistory> {
        vec![ContactHistory::default(); n * self.contacts_per_grain()]
    }

    /// Histories of `n` grains from a checkpoint, which may predate the cone's second
    /// contact (one entry per grain): the missing entries start untouched.
    pub fn histories_from(&self, saved: &[ContactHistory], n: usize) -> Option<Vec<ContactHistory>> {
        let per = self.contacts_per_grain();
        match saved.len() {
            len if len == n * per => Some(saved.to_vec()),
            len if len == n => Some(saved.iter().flat_map(|h| std::iter::once(*h).chain(std::iter::repeat_n(ContactHistory::default(), per - 1))).collect()),
            _ => None,
        }
    }
}

/// Re-order the wall histories `history` of `order.len()` grains as the grains were:
/// grain slot `k` takes the entries of old slot `order[k]`.
pub fn permute_histories(history: &mut Vec<ContactHistory>, order: &[usize]) {
    let per = history.len() / order.len().max(1);
    let old = std::mem::take(history);
    *history = if per == 1 { order.iter().map(|&k| old[k]).collect() } else { order.iter().flat_map(|&k| old[k * per..(k + 1) * per].iter().copied()).collect() };
}

/// Closest-point contact of a sphere with a surface in the surface's rest frame.
pub trait Surface: Sync {
    /// How many contacts a grain can have with the surface: one, or two for the cone (its
    /// near and opposite generators, module `cone`).
    const CONTACTS: usize = 1;

    /// Unit normal (from the surface towards the centre) and overlap, if touching.
    fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)>;

    /// The same for grain `i` (internal slot): surfaces that keep data per grain (a mesh's
    /// candidate triangles) use it; the others answer as `contact`.
    #[inline(always)]
    fn contact_of(&self, _i: usize, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        self.contact(centre, radius)
    }

    /// The second contact, where `CONTACTS` is 2.
    #[inline(always)]
    fn second_contact(&self, _centre: &Vec3, _radius: f64) -> Option<(Vec3, f64)> {
        None
    }

    /// Carry the histories of the two contacts from where the centre was at `before`
    /// (where `CONTACTS` is 2: the cone's).
    #[inline(always)]
    fn follow(&self, _centre: &Vec3, _before: &Vec3, _history: &mut [ContactHistory]) {}
}

/// A wall: its shape, contact parameters, tangential switch, lever-arm rule, and whether
/// it moves with the system's drive (the container) or stays at rest.
#[derive(Debug, Clone)]
pub struct Wall {
    pub shape: Shape,
    pub params: ContactParams,
    /// Tangential interaction on or off (the angular-momentum-conserving runs, sec. 3.1.4).
    pub tangential: bool,
    pub arm: LeverArm,
    pub driven: bool,
}

impl Wall {
    pub fn has_friction(&self) -> bool {
        self.tangential && self.params.has_friction()
    }
}

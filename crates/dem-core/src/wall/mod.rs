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
pub use pass::{wall_forces, WallGaps, WallRecord};
pub use plane::Plane;

use rayon::prelude::*;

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
    /// cone's further contacts are its opposite and side generators near the axis; without
    /// `friction`, the opposite one only, as the wall pass takes them).
    pub fn contacts(&self, centre: &Vec3, radius: f64, friction: bool) -> [Option<(Vec3, f64)>; MAX_CONTACTS] {
        match self {
            Shape::Cone(s) => {
                let count = Cone::contacts_taken(friction);
                std::array::from_fn(|k| match k {
                    0 => s.contact(centre, radius),
                    k if k < count => s.further_contact(k, centre, radius),
                    _ => None,
                })
            }
            _ => [self.contact(centre, radius), None, None, None],
        }
    }

    /// A lower bound of how far a sphere of radius `radius` at `centre` is from touching the
    /// shape (negative: it may touch), for every contact the shape can make. It changes by
    /// at most as much as the centre or the shape moves (the distance to a surface is
    /// 1-Lipschitz), which lets the wall pass skip the grains that cannot reach the wall
    /// until the next neighbour build (`WallGaps`).
    pub fn gap(&self, centre: &Vec3, radius: f64) -> f64 {
        match self {
            Shape::Plane(s) => s.distance(centre) - radius,
            Shape::Cylinder(s) => s.distance(centre) - radius,
            Shape::Cone(s) => s.distance(centre) - radius,
            Shape::Mesh(s) => s.distance(centre) - radius,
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

    /// Histories of `n` grains from a checkpoint, which may predate the cone's further
    /// contacts (one entry per grain, or two: near and opposite): the missing entries start
    /// untouched.
    pub fn histories_from(&self, saved: &[ContactHistory], n: usize) -> Option<Vec<ContactHistory>> {
        let per = self.contacts_per_grain();
        let old = [per, 1, 2].into_iter().find(|&k| k <= per && n * k == saved.len())?;
        let fresh = std::iter::repeat_n(ContactHistory::default(), per - old);
        Some(saved.chunks(old).flat_map(|h| h.iter().copied().chain(fresh.clone())).collect())
    }
}

/// Re-order the wall histories `history` of `order.len()` grains as the grains were:
/// grain slot `k` takes the entries of old slot `order[k]`.
pub fn permute_histories(history: &mut [ContactHistory], order: &[usize]) {
    let per = history.len() / order.len().max(1);
    if per == 0 {
        return; // no grain yet has a history with this wall
    }
    let old = history.to_vec();
    history.par_chunks_mut(per).zip(order.par_iter()).with_min_len(1024).for_each(|(new, &k)| new.copy_from_slice(&old[k * per..(k + 1) * per]));
}

/// The most contacts a grain can have with one wall (the cone's, near its apex).
pub const MAX_CONTACTS: usize = 4;

/// Closest-point contact of a sphere with a surface in the surface's rest frame.
pub trait Surface: Sync {
    /// How many contacts a grain can have with the surface: one, or four for the cone
    /// (near, opposite and side generators, module `cone`); at most `MAX_CONTACTS`.
    const CONTACTS: usize = 1;

    /// How many of them a frictionless wall takes (the first ones): a wall of revolution
    /// without friction must push along normals in planes through its axis, which the
    /// cone's side contacts do not.
    const FRICTIONLESS_CONTACTS: usize = Self::CONTACTS;

    /// How many contacts a wall of this surface takes, with or without friction.
    #[inline(always)]
    fn contacts_taken(friction: bool) -> usize {
        if friction {
            Self::CONTACTS
        } else {
            Self::FRICTIONLESS_CONTACTS
        }
    }

    /// Unit normal (from the surface towards the centre) and overlap, if touching.
    fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)>;

    /// The same for grain `i` (internal slot): surfaces that keep data per grain (a mesh's
    /// candidate triangles) use it; the others answer as `contact`.
    #[inline(always)]
    fn contact_of(&self, _i: usize, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        self.contact(centre, radius)
    }

    /// Contact `k` (1 to `CONTACTS - 1`), where `CONTACTS` is more than one.
    #[inline(always)]
    fn further_contact(&self, _k: usize, _centre: &Vec3, _radius: f64) -> Option<(Vec3, f64)> {
        None
    }

    /// Whether a sphere at `centre` can reach any contact after the first (a necessary
    /// condition, cheap to test; the cone's are all within a few micrometres of its axis).
    #[inline(always)]
    fn further_in_reach(&self, _centre: &Vec3, _radius: f64) -> bool {
        true
    }

    /// Carry the histories of the contacts from where the centre was at `before` (where
    /// `CONTACTS` is more than one: the cone's).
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

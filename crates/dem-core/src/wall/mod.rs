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
}

/// Closest-point contact of a sphere with a surface in the surface's rest frame.
pub trait Surface: Sync {
    /// Unit normal (from the surface towards the centre) and overlap, if touching.
    fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)>;

    /// The same for grain `i` (internal slot): surfaces that keep data per grain (a mesh's
    /// candidate triangles) use it; the others answer as `contact`.
    #[inline(always)]
    fn contact_of(&self, _i: usize, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        self.contact(centre, radius)
    }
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

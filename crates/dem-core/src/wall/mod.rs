//! Walls: surfaces a grain touches as a sphere of infinite radius and mass, optionally
//! moving with a prescribed displacement.

mod motion;
mod pass;
mod plane;

pub use motion::Motion;
pub use pass::wall_forces;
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
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Plane(Plane),
}

/// Closest-point contact of a sphere with a surface in the surface's rest frame.
pub trait Surface: Sync {
    /// Unit normal (from the surface towards the centre) and overlap, if touching.
    fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)>;
}

/// A wall: its shape, contact parameters, tangential switch, lever-arm rule and motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    pub shape: Shape,
    pub params: ContactParams,
    /// Tangential interaction on or off (the angular-momentum-conserving runs, sec. 3.1.4).
    pub tangential: bool,
    pub arm: LeverArm,
    pub motion: Motion,
}

impl Wall {
    pub fn has_friction(&self) -> bool {
        self.tangential && self.params.has_friction()
    }
}

//! Rigid bodies: clumps of glued spheres turning about a fixed vertical axis (the vane
//! tracer), and a lid (a horizontal plane wall moving vertically with its own mass).

mod clump;
mod lid;

pub use clump::{Clump, ClumpSpec};
pub use lid::Lid;

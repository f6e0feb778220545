//! Triangle-mesh walls through parry: the closest point of the mesh to the grain's centre
//! is the contact point, as for the analytic shapes.

use std::sync::Arc;

use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

use super::Surface;
use crate::error::{DemError, Result};
use crate::state::Vec3;

/// A triangle mesh (shared, immutable). Both sides repel grains.
#[derive(Clone)]
pub struct Mesh {
    mesh: Arc<TriMesh>,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Mesh({} triangles)", self.mesh.num_triangles())
    }
}

impl Mesh {
    pub fn new(vertices: &[Vec3], triangles: Vec<[u32; 3]>) -> Result<Self> {
        let bad = |why: String| DemError::InvalidParameter { name: "mesh".into(), value: triangles.len() as f64, expected: why };
        if let Some(t) = triangles.iter().find(|t| t.iter().any(|&v| v as usize >= vertices.len())) {
            return Err(bad(format!("triangle {t:?} indexes beyond the {} vertices", vertices.len())));
        }
        let v = vertices.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
        let mesh = TriMesh::new(v, triangles.clone()).map_err(|e| bad(format!("a valid triangle mesh ({e:?})")))?;
        Ok(Self { mesh: Arc::new(mesh) })
    }
}

impl Surface for Mesh {
    #[inline]
    fn contact(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let p = Vector::new(centre.x, centre.y, centre.z);
        let proj = self.mesh.project_local_point_with_max_dist(p, false, r)?;
        let d = Vec3::new(centre.x - proj.point.x, centre.y - proj.point.y, centre.z - proj.point.z);
        let dist = d.norm();
        if dist >= r || dist == 0.0 {
            return None;
        }
        Some((d / dist, r - dist))
    }
}

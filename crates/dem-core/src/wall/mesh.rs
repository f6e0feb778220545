//! Triangle-mesh walls through parry: the closest point of the mesh to the grain's centre
//! is the contact point, as for the analytic shapes.

use std::sync::Arc;

use parry3d_f64::bounding_volume::Aabb;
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

    /// Indices of the triangles whose bounding boxes reach within `range` of `point` (a
    /// superset of those within that distance), in the order of the mesh's tree.
    pub fn triangles_near(&self, point: &Vec3, range: f64) -> Vec<u32> {
        let (c, h) = (Vector::new(point.x, point.y, point.z), Vector::splat(range));
        let aabb = Aabb::new(c - h, c + h);
        self.mesh.bvh().intersect_aabb(&aabb).collect()
    }

    /// The contact of a sphere with the mesh, looking only at the triangles `candidates`
    /// (which must hold every triangle within `r` of `centre`): the same closest point as
    /// [`Surface::contact`], without the search through the whole mesh.
    #[inline]
    pub fn contact_among(&self, candidates: &[u32], centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let p = Vector::new(centre.x, centre.y, centre.z);
        let mut best: Option<(f64, Vector)> = None;
        for &t in candidates {
            let point = self.mesh.triangle(t).project_local_point(p, false).point;
            let dist2 = (p - point).length_squared();
            if best.is_none_or(|(d2, _)| dist2 < d2) {
                best = Some((dist2, point));
            }
        }
        let (_, point) = best?;
        touching(centre, point, r)
    }

    /// Distance from `point` to the closest point of the mesh.
    pub fn distance(&self, point: &Vec3) -> f64 {
        self.mesh.distance_to_local_point(Vector::new(point.x, point.y, point.z), false)
    }

    /// How many triangles the vertical ray from `point` downwards crosses: odd inside a
    /// closed mesh, and above the floor of a container open at the top. The ray is moved
    /// sideways by a fixed irrational fraction (about 1e-9) of the mesh's size, so that it
    /// never runs exactly along an edge or through a vertex of a regular mesh (which would
    /// count one crossing twice).
    pub fn crossings_below(&self, point: &Vec3) -> usize {
        let aabb = self.mesh.local_aabb();
        let size = (aabb.maxs - aabb.mins).length();
        let (x, y) = (point.x + size * 1.234_567_9e-9 * 2f64.sqrt(), point.y + size * 0.765_432_1e-9 * 3f64.sqrt());
        let crosses = |t: &parry3d_f64::shape::Triangle| {
            let (a, b, c) = (t.a, t.b, t.c);
            // Barycentric weights of (x, y) in the triangle's projection on the xy plane.
            let area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
            if area == 0.0 {
                return false; // a vertical triangle: the ray runs beside it
            }
            let wb = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / area;
            let wc = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / area;
            let wa = 1.0 - wb - wc;
            wa >= 0.0 && wb >= 0.0 && wc >= 0.0 && wa * a.z + wb * b.z + wc * c.z < point.z
        };
        self.mesh.triangles().filter(|t| crosses(t)).count()
    }
}

impl Surface for Mesh {
    #[inline]
    fn contact(&self, centre: &Vec3, r: f64) -> Option<(Vec3, f64)> {
        let p = Vector::new(centre.x, centre.y, centre.z);
        let proj = self.mesh.project_local_point_with_max_dist(p, false, r)?;
        touching(centre, proj.point, r)
    }
}

/// Normal and overlap of a sphere of radius `r` at `centre` whose closest mesh point is
/// `point`, if it touches.
#[inline(always)]
fn touching(centre: &Vec3, point: Vector, r: f64) -> Option<(Vec3, f64)> {
    let d = Vec3::new(centre.x - point.x, centre.y - point.y, centre.z - point.z);
    let dist = d.norm();
    if dist >= r || dist == 0.0 {
        return None;
    }
    Some((d / dist, r - dist))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed unit cube, two triangles a face.
    fn cube() -> Mesh {
        let v: Vec<Vec3> = (0..8).map(|k| Vec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64)).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let t = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
        Mesh::new(&v, t).unwrap()
    }

    #[test]
    fn vertical_ray_counts_each_face_once_even_over_a_shared_edge() {
        let m = cube();
        // (0.5, 0.5) lies on the diagonal edge shared by the two triangles of the floor and lid.
        assert_eq!(m.crossings_below(&Vec3::new(0.5, 0.5, 0.5)), 1);
        assert_eq!(m.crossings_below(&Vec3::new(0.5, 0.5, 1.5)), 2);
        assert_eq!(m.crossings_below(&Vec3::new(0.5, 0.5, -0.5)), 0);
        assert_eq!(m.crossings_below(&Vec3::new(1.5, 0.5, 0.5)), 0);
        assert_eq!(m.crossings_below(&Vec3::new(0.2, 0.7, 0.9)), 1);
    }

    #[test]
    fn distance_is_to_the_nearest_face() {
        let m = cube();
        assert!((m.distance(&Vec3::new(0.5, 0.5, 0.3)) - 0.3).abs() < 1e-15);
        assert!((m.distance(&Vec3::new(0.5, 0.5, 1.25)) - 0.25).abs() < 1e-15);
        assert!((m.distance(&Vec3::new(2.0, 2.0, 0.5)) - 2f64.sqrt()).abs() < 1e-15);
    }
}

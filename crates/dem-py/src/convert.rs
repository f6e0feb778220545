//! Conversions between numpy arrays and dem-core types.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;

use dem_core::{ContactParams, Mesh, PairTable, Vec3};

use crate::errors::scene_error;

/// Rows of an (N, 3) array as vectors.
pub fn vec3_rows(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec3>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(scene_error(&format!("{name} must have shape (N, 3), got {:?}", v.shape())));
    }
    Ok(v.rows().into_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect())
}

/// A triangle mesh from `vertices` (V, 3) and `triangles` (T, 3) vertex indices.
pub fn mesh_from_arrays(owner: &str, v: &PyReadonlyArray2<'_, f64>, t: &PyReadonlyArray2<'_, i64>) -> PyResult<Mesh> {
    let vertices = vec3_rows(&format!("{owner}.vertices"), v)?;
    let tri = t.as_array();
    if tri.ncols() != 3 {
        return Err(scene_error(&format!("{owner}.triangles must have shape (T, 3)")));
    }
    let triangles =
        tri.rows().into_iter().map(|r| [r[0], r[1], r[2]].map(|k| u32::try_from(k).unwrap_or(u32::MAX))).collect();
    Mesh::new(&vertices, triangles).map_err(crate::errors::to_py)
}

pub fn vectors_to_array<'py>(py: Python<'py>, v: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| [x[0], x[1], x[2]]).collect();
    Array2::from_shape_vec((v.len(), 3), flat).expect("shape").into_pyarray(py)
}

pub fn finite(name: &str, v: &[f64]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(scene_error(&format!("{name}[{i}] = {} is not finite", v[i]))),
        None => Ok(()),
    }
}

/// Contact table from an (S, S, 6) array of (kn, kt, gamma_n, gamma_t, mu, alpha_n).
pub fn pair_table(a: &PyReadonlyArray3<'_, f64>, clip_attraction: bool) -> PyResult<PairTable> {
    let v = a.as_array();
    let s = v.shape();
    if s[0] != s[1] || s[2] != 6 {
        return Err(scene_error(&format!("pair_params must have shape (S, S, 6), got {s:?}")));
    }
    let params = (0..s[0])
        .flat_map(|i| (0..s[1]).map(move |j| (i, j)))
        .map(|(i, j)| ContactParams {
            kn: v[[i, j, 0]],
            kt: v[[i, j, 1]],
            gamma_n: v[[i, j, 2]],
            gamma_t: v[[i, j, 3]],
            mu: v[[i, j, 4]],
            alpha_n: v[[i, j, 5]],
            clip_attraction,
        })
        .collect();
    PairTable::new(s[0], params).map_err(crate::errors::to_py)
}

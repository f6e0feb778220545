//! Observables as dicts of floats and numpy arrays, keyed as in the HDF5 contract.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use dem_core::observe::registry::{self, Shape};
use dem_core::{System, Vec3};

use crate::errors::scene_error;

fn vector<'py>(py: Python<'py>, v: Vec3) -> Bound<'py, numpy::PyArray1<f64>> {
    v.as_slice().to_vec().into_pyarray(py)
}

pub fn observe<'py>(
    py: Python<'py>,
    s: &System,
    name: &str,
    axis: [f64; 2],
    wall: Option<usize>,
    tolerance: f64,
    body: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let not_tracked = |what: &str| scene_error(&format!("observable '{name}' needs {what} when the system is built"));
    match name {
        "vane" => {
            let (theta, omega) = s.clump_state(body).ok_or_else(|| scene_error(&format!("observable 'vane': the system has no body {body}")))?;
            d.set_item("theta", theta)?;
            d.set_item("omega", omega)?;
        }
        "lid" => {
            let (z, vz) = s.lid_state().ok_or_else(|| scene_error("observable 'lid': the system has no lid"))?;
            d.set_item("z", z)?;
            d.set_item("vz", vz)?;
        }
        "collective_rotation" => {
            let (omega_c, theta_c) = s.collective_rotation().ok_or_else(|| not_tracked("track={'collective_axis': ...}"))?;
            d.set_item("omega_c", omega_c)?;
            d.set_item("theta_c", theta_c)?;
        }
        "angular_momentum" => {
            let (m_ax, m_rot) = s.angular_momentum(axis);
            d.set_item("m_ax", m_ax)?;
            d.set_item("m_rot", m_rot)?;
        }
        "center_of_mass" => {
            let (x, v) = s.center_of_mass();
            d.set_item("position", vector(py, x))?;
            d.set_item("velocity", vector(py, v))?;
        }
        "kinetic_energy" => {
            let k = s.kinetic_energy();
            d.set_item("translational", k.translational)?;
            d.set_item("rotational", k.rotational)?;
        }
        "coordination" => {
            d.set_item("z", s.coordination(tolerance))?;
        }
        "wall_force" => {
            let w = wall.ok_or_else(|| scene_error("observable 'wall_force' needs wall=<index>"))?;
            let f = s.wall_force(w).ok_or_else(|| not_tracked(&format!("track={{'walls': [{w}]}}")))?;
            d.set_item("normal", vector(py, f.normal))?;
            d.set_item("tangential", vector(py, f.tangential))?;
            d.set_item("profile", f.profile.into_pyarray(py))?;
        }
        "energy_balance" => {
            let e = s.energy_balance().ok_or_else(|| not_tracked("track={'energy': True}"))?;
            d.set_item("drive_work", e.drive_work + e.torque_work)?;
            d.set_item("dissipated", e.dissipated)?;
            d.set_item("kinetic", e.kinetic)?;
            d.set_item("potential", e.potential)?;
            d.set_item("elastic", e.elastic)?;
            d.set_item("residual", e.residual)?;
        }
        "moment_of_inertia" => {
            d.set_item("axial", s.axial_moment_of_inertia(axis))?;
        }
        "vane_kinetic_energy" => {
            let (kinetic, inertia) = s
                .vane_kinetic_energy(body)
                .ok_or_else(|| scene_error(&format!("observable 'vane_kinetic_energy': the system has no body {body}")))?;
            d.set_item("kinetic", kinetic)?;
            d.set_item("inertia", inertia)?;
        }
        "bottom_layer" => {
            let w = wall.ok_or_else(|| scene_error("observable 'bottom_layer' needs wall=<index> (the plate)"))?;
            let layer = s.bottom_layer(w, tolerance).map_err(|e| scene_error(&format!("observable 'bottom_layer': {e}")))?;
            d.set_item("vx_sum", layer.vx_sum)?;
            d.set_item("count", layer.count as f64)?;
            d.set_item("compenetration", layer.compenetration.into_pyarray(py))?;
        }
        other => {
            return Err(scene_error(&format!(
                "unknown observable '{other}' (expected {})",
                registry::names()
            )))
        }
    }
    Ok(d)
}

/// The observable registry (`dem_core::observe::registry`) as a list of dicts: name,
/// fields (name, shape "scalar" | "vector" | "per_grain", unit), options, tracker, doc.
pub fn registry_table<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    registry::OBSERVABLES
        .iter()
        .map(|o| {
            let d = PyDict::new(py);
            d.set_item("name", o.name)?;
            let fields = o
                .fields
                .iter()
                .map(|f| {
                    let fd = PyDict::new(py);
                    fd.set_item("name", f.name)?;
                    let shape = match f.shape {
                        Shape::Scalar => "scalar",
                        Shape::Vector => "vector",
                        Shape::PerGrain => "per_grain",
                    };
                    fd.set_item("shape", shape)?;
                    fd.set_item("unit", f.unit)?;
                    Ok(fd)
                })
                .collect::<PyResult<Vec<_>>>()?;
            d.set_item("fields", fields)?;
            d.set_item("options", o.options.to_vec())?;
            d.set_item("tracker", o.tracker)?;
            d.set_item("doc", o.doc)?;
            Ok(d)
        })
        .collect()
}

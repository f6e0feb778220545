//! Mapping of kernel errors onto the Python exception tree of `granrust.errors`.

use dem_core::DemError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn python_error(class: &str, message: String, extra: &[(&str, u64)]) -> PyErr {
    Python::attach(|py| {
        let made = (|| -> PyResult<PyErr> {
            let cls = py.import("granrust.errors")?.getattr(class)?;
            let exc = cls.call1((message.clone(),))?;
            for (k, v) in extra {
                exc.setattr(*k, *v)?;
            }
            Ok(PyErr::from_value(exc))
        })();
        made.unwrap_or_else(|_| PyValueError::new_err(message))
    })
}

/// `SceneError` (a `ValueError`) for bad input, `SimulationDiverged` for faults while stepping.
pub fn to_py(err: DemError) -> PyErr {
    let message = err.to_string();
    match err {
        DemError::Diverged { step, particle, .. } | DemError::Escaped { step, particle, .. } => {
            python_error("SimulationDiverged", message, &[("step", step), ("particle", particle as u64)])
        }
        _ => python_error("SceneError", message, &[]),
    }
}

pub fn scene_error(message: &str) -> PyErr {
    python_error("SceneError", message.to_string(), &[])
}

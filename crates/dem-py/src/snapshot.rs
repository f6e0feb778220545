//! `Snapshot`: the kernel's checkpoint state as a Python object. Its getters give every
//! field the run file stores (numpy arrays, lists of arrays for the walls, lists or None
//! for the lid and trackers, ints for the counters); `to_arrays()` gives them all as the
//! dict the run file writes under `checkpoint/state`, and `Snapshot.from_arrays` rebuilds
//! the snapshot from that dict (an old run file's too), checking each field's type and
//! shape. Whether it fits a system is checked by the kernel when it is loaded.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use dem_core::contact::ContactHistory;
use dem_core::observe::trackers_impl::{CollectiveTracker, EnergyTracker};
use dem_core::observe::Trackers;
use dem_core::{Snapshot, Vec3};

use crate::convert::{vec3_rows, vectors_to_array};
use crate::errors::scene_error;

/// The fields of a snapshot, in the order `to_arrays()` gives them.
const FIELDS: [&str; 23] = [
    "tag",
    "position",
    "velocity",
    "omega",
    "force",
    "torque",
    "reference",
    "damping",
    "shear",
    "normal_force",
    "normal_damping",
    "image",
    "pairs",
    "wall_shear",
    "wall_normal_force",
    "wall_normal_damping",
    "drive_phasor",
    "clumps",
    "lid",
    "collective",
    "energy",
    "step",
    "builds",
];

/// The full dynamical state of a system (a checkpoint): `System.snapshot()`, loaded by
/// `System.restore` and `System.start_from`. Picklable.
#[pyclass(name = "Snapshot", module = "granrust._core", frozen)]
pub struct PySnapshot {
    pub inner: Snapshot,
}

type Floats<'py> = Bound<'py, PyArray1<f64>>;
type Vectors<'py> = Bound<'py, PyArray2<f64>>;

#[pymethods]
impl PySnapshot {
    /// Rebuild a snapshot from the dict of `to_arrays()` (the run file's checkpoint state).
    #[staticmethod]
    fn from_arrays(arrays: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self { inner: snapshot_from_dict(arrays)? })
    }

    /// Every field as a dict (the run file's checkpoint layout).
    fn to_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in FIELDS {
            d.set_item(name, self.field(py, name)?)?;
        }
        Ok(d)
    }

    /// Pickled as its arrays (dask workers, copies).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let rebuild = slf.get_type().getattr("from_arrays")?;
        Ok((rebuild, (slf.get().to_arrays(slf.py())?,)))
    }

    /// Particle tags in the kernel's slot order (every per-particle field is in this order).
    #[getter]
    fn tag<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.inner.tag.clone().into_pyarray(py)
    }
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.position)
    }
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.velocity)
    }
    #[getter]
    fn omega<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.omega)
    }
    /// Contact forces of the last step.
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.force)
    }
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.torque)
    }
    /// Positions at the last neighbour-list build.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.reference)
    }
    /// Normal damping forces of the last step per particle.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &self.inner.damping)
    }
    /// Shear displacement of each listed pair.
    #[getter]
    fn shear<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        vectors_to_array(py, &shears(&self.inner.history))
    }
    #[getter]
    fn normal_force<'py>(&self, py: Python<'py>) -> Floats<'py> {
        normal_forces(&self.inner.history).into_pyarray(py)
    }
    #[getter]
    fn normal_damping<'py>(&self, py: Python<'py>) -> Floats<'py> {
        normal_dampings(&self.inner.history).into_pyarray(py)
    }
    /// Periodic image counters, (N, 3).
    #[getter]
    fn image<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i32>> {
        rows(&self.inner.image).into_pyarray(py)
    }
    /// Slots of the listed pairs, (P, 2).
    #[getter]
    fn pairs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        rows(&self.inner.pairs).into_pyarray(py)
    }
    /// Shear displacement of each particle with each wall, one (N, 3) array per wall.
    #[getter]
    fn wall_shear<'py>(&self, py: Python<'py>) -> Vec<Vectors<'py>> {
        self.inner.wall_history.iter().map(|w| vectors_to_array(py, &shears(w))).collect()
    }
    #[getter]
    fn wall_normal_force<'py>(&self, py: Python<'py>) -> Vec<Floats<'py>> {
        self.inner.wall_history.iter().map(|w| normal_forces(w).into_pyarray(py)).collect()
    }
    #[getter]
    fn wall_normal_damping<'py>(&self, py: Python<'py>) -> Vec<Floats<'py>> {
        self.inner.wall_history.iter().map(|w| normal_dampings(w).into_pyarray(py)).collect()
    }
    /// Phasors of a noise drive, (K, 2) (K = 0 otherwise).
    #[getter]
    fn drive_phasor<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        rows(&self.inner.drive_phasor).into_pyarray(py)
    }
    /// (theta, omega, torque) of each body, (B, 3).
    #[getter]
    fn clumps<'py>(&self, py: Python<'py>) -> Vectors<'py> {
        rows(&self.inner.clumps).into_pyarray(py)
    }
    /// [z, vz, force] of the lid, or None.
    #[getter]
    fn lid(&self) -> Option<Vec<f64>> {
        self.inner.lid.map(|l| l.to_vec())
    }
    /// [axis x, axis y, theta_c, last omega_c] of the collective-rotation tracker, or None.
    #[getter]
    fn collective(&self) -> Option<Vec<f64>> {
        self.inner.trackers.collective.map(|c| vec![c.axis[0], c.axis[1], c.theta_c, c.last_omega_c])
    }
    /// [initial, drive work, torque work, dissipated, last drive, torque and dissipation
    /// powers] of the energy tracker, or None.
    #[getter]
    fn energy(&self) -> Option<Vec<f64>> {
        self.inner.trackers.energy.map(|e| {
            vec![e.initial, e.drive_work, e.torque_work, e.dissipated, e.last_drive_power, e.last_torque_power, e.last_dissipation_power]
        })
    }
    #[getter]
    fn step(&self) -> u64 {
        self.inner.step
    }
    /// Neighbour-list builds so far.
    #[getter]
    fn builds(&self) -> u64 {
        self.inner.builds
    }
}

impl PySnapshot {
    /// The field `name` of `FIELDS` as its getter gives it.
    fn field<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let value = match name {
            "tag" => self.tag(py).into_any(),
            "position" => self.position(py).into_any(),
            "velocity" => self.velocity(py).into_any(),
            "omega" => self.omega(py).into_any(),
            "force" => self.force(py).into_any(),
            "torque" => self.torque(py).into_any(),
            "reference" => self.reference(py).into_any(),
            "damping" => self.damping(py).into_any(),
            "shear" => self.shear(py).into_any(),
            "normal_force" => self.normal_force(py).into_any(),
            "normal_damping" => self.normal_damping(py).into_any(),
            "image" => self.image(py).into_any(),
            "pairs" => self.pairs(py).into_any(),
            "wall_shear" => self.wall_shear(py).into_pyobject(py)?.into_any(),
            "wall_normal_force" => self.wall_normal_force(py).into_pyobject(py)?.into_any(),
            "wall_normal_damping" => self.wall_normal_damping(py).into_pyobject(py)?.into_any(),
            "drive_phasor" => self.drive_phasor(py).into_any(),
            "clumps" => self.clumps(py).into_any(),
            "lid" => self.lid().into_pyobject(py)?.into_any(),
            "collective" => self.collective().into_pyobject(py)?.into_any(),
            "energy" => self.energy().into_pyobject(py)?.into_any(),
            "step" => self.step().into_pyobject(py)?.into_any(),
            "builds" => self.builds().into_pyobject(py)?.into_any(),
            other => unreachable!("{other} is not a snapshot field"),
        };
        Ok(value)
    }
}

/// Fixed-width rows as a 2-d array.
fn rows<T: Copy, const K: usize>(v: &[[T; K]]) -> Array2<T> {
    Array2::from_shape_vec((v.len(), K), v.iter().flatten().copied().collect()).expect("shape")
}

fn shears(history: &[ContactHistory]) -> Vec<Vec3> {
    history.iter().map(|h| h.shear).collect()
}
fn normal_forces(history: &[ContactHistory]) -> Vec<f64> {
    history.iter().map(|h| h.normal_force).collect()
}
fn normal_dampings(history: &[ContactHistory]) -> Vec<f64> {
    history.iter().map(|h| h.damping).collect()
}

/// A field of the dict, extracted as `T`; the error names the field and what it must be.
fn field<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, name: &str, expected: &str) -> PyResult<T> {
    let item = d.get_item(name)?.ok_or_else(|| scene_error(&format!("checkpoint is missing '{name}'")))?;
    item.extract().map_err(|_| scene_error(&format!("checkpoint field {name} must be {expected}")))
}

fn vectors(d: &Bound<'_, PyDict>, name: &str) -> PyResult<Vec<Vec3>> {
    let a: PyReadonlyArray2<'_, f64> = field(d, name, "a float (N, 3) array")?;
    vec3_rows(name, &a)
}

/// Rows of a `K`-column array field.
fn fixed_rows<'py, T: numpy::Element + Copy + 'static, const K: usize>(d: &Bound<'py, PyDict>, name: &str, expected: &str) -> PyResult<Vec<[T; K]>> {
    let a: PyReadonlyArray2<'py, T> = field(d, name, expected)?;
    let a = a.as_array();
    if a.ncols() != K {
        return Err(scene_error(&format!("checkpoint field {name} must be {expected}, got shape {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| std::array::from_fn(|k| r[k])).collect())
}

/// Contact histories from shear vectors, normal forces and their damping parts.
fn join_histories(shear: Vec<Vec3>, normal_force: Vec<f64>, damping: Vec<f64>, name: &str) -> PyResult<Vec<ContactHistory>> {
    if normal_force.len() != shear.len() || damping.len() != shear.len() {
        return Err(scene_error(&format!(
            "checkpoint: {} normal forces and {} damping forces for {} {name} vectors",
            normal_force.len(),
            damping.len(),
            shear.len()
        )));
    }
    Ok((0..shear.len()).map(|k| ContactHistory { shear: shear[k], normal_force: normal_force[k], damping: damping[k] }).collect())
}

fn floats(a: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let a: PyReadonlyArray1<'_, f64> = a.extract().map_err(|_| scene_error(&format!("checkpoint field {name} must be float arrays")))?;
    Ok(a.as_array().to_vec())
}

fn wall_histories(d: &Bound<'_, PyDict>) -> PyResult<Vec<Vec<ContactHistory>>> {
    let list = |name: &str| -> PyResult<Vec<Bound<'_, PyAny>>> { field(d, name, "a list of arrays, one per wall") };
    let (shear, normal_force, damping) = (list("wall_shear")?, list("wall_normal_force")?, list("wall_normal_damping")?);
    if normal_force.len() != shear.len() || damping.len() != shear.len() {
        return Err(scene_error(&format!(
            "checkpoint: wall_normal_force and wall_normal_damping have {} and {} walls, wall_shear {}",
            normal_force.len(),
            damping.len(),
            shear.len()
        )));
    }
    (0..shear.len())
        .map(|w| {
            let s: PyReadonlyArray2<'_, f64> =
                shear[w].extract().map_err(|_| scene_error("checkpoint field wall_shear must be float (N, 3) arrays"))?;
            join_histories(vec3_rows("wall_shear", &s)?, floats(&normal_force[w], "wall_normal_force")?, floats(&damping[w], "wall_normal_damping")?, "wall_shear")
        })
        .collect()
}

fn snapshot_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Snapshot> {
    let tag: PyReadonlyArray1<'_, u32> = field(d, "tag", "a uint32 array")?;
    let history = join_histories(
        vectors(d, "shear")?,
        field::<PyReadonlyArray1<'_, f64>>(d, "normal_force", "a float array")?.as_array().to_vec(),
        field::<PyReadonlyArray1<'_, f64>>(d, "normal_damping", "a float array")?.as_array().to_vec(),
        "shear",
    )?;
    let collective: Option<[f64; 4]> = field(d, "collective", "None or 4 floats")?;
    let energy: Option<[f64; 7]> = field(d, "energy", "None or 7 floats")?;
    Ok(Snapshot {
        tag: tag.as_array().to_vec(),
        position: vectors(d, "position")?,
        velocity: vectors(d, "velocity")?,
        omega: vectors(d, "omega")?,
        image: fixed_rows(d, "image", "an int32 (N, 3) array")?,
        force: vectors(d, "force")?,
        torque: vectors(d, "torque")?,
        reference: vectors(d, "reference")?,
        pairs: fixed_rows(d, "pairs", "a uint32 (P, 2) array")?,
        history,
        damping: vectors(d, "damping")?,
        wall_history: wall_histories(d)?,
        drive_phasor: fixed_rows(d, "drive_phasor", "a float (K, 2) array")?,
        clumps: fixed_rows(d, "clumps", "a float (B, 3) array")?,
        lid: field(d, "lid", "None or 3 floats")?,
        trackers: Trackers {
            collective: collective.map(|c| CollectiveTracker { axis: [c[0], c[1]], theta_c: c[2], last_omega_c: c[3] }),
            energy: energy.map(|e| EnergyTracker {
                initial: e[0],
                drive_work: e[1],
                torque_work: e[2],
                dissipated: e[3],
                last_drive_power: e[4],
                last_torque_power: e[5],
                last_dissipation_power: e[6],
            }),
        },
        step: field(d, "step", "a non-negative int")?,
        builds: field(d, "builds", "a non-negative int")?,
    })
}

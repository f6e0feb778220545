//! PyO3 bindings of dem-core, exposed as `granrust._core`. This crate only converts
//! typed specs (`specs`), snapshots (`snapshot`), arrays and errors; the physics and its
//! checks live in dem-core.

mod convert;
mod cpu;
mod errors;
mod observe;
mod snapshot;
mod specs;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use dem_core::{Convention, RebuildPolicy, System, SystemConfig, Vec3, Wall};

use convert::{mesh_from_arrays, pair_table, vec3_rows, vectors_to_array};
use errors::to_py;
use snapshot::PySnapshot;
use specs::{drive_of, tracking_of, PyClump, PyContact, PyDomain, PyDrive, PyGrains, PyLid, PyTracking, PyWall};

type Array1<'py> = Bound<'py, PyArray1<f64>>;

/// Steps run between two checks for Ctrl-C.
const SIGNAL_CHUNK: u64 = 2000;

/// A DEM system (see `granrust.System` for the documented Python front).
#[pyclass(name = "System", module = "granrust._core", unsendable)]
struct PySystem {
    inner: System,
}

#[pymethods]
impl PySystem {
    /// A system of `grains` in `domain` with the contact table `pair_params` (S, S, 6) of
    /// (kn, kt, gamma_n, gamma_t, mu, alpha_n) per species pair; `drive` moves the walls
    /// made with `driven=True`; a `lid` becomes the last wall.
    #[new]
    #[pyo3(signature = (grains, pair_params, domain, gravity, dt, *, clip_attraction=false, walls=Vec::new(), drive=None, bodies=Vec::new(), lid=None, tracking=None, skin=None, threads=0, max_initial_overlap=dem_core::DEFAULT_MAX_INITIAL_OVERLAP, rebuild_every_step=false, start_time=0.0, lammps_legacy=false, edge_correction=true))]
    fn new(
        grains: PyRef<'_, PyGrains>,
        pair_params: numpy::PyReadonlyArray3<'_, f64>,
        domain: PyRef<'_, PyDomain>,
        gravity: [f64; 3],
        dt: f64,
        clip_attraction: bool,
        walls: Vec<PyRef<'_, PyWall>>,
        drive: Option<PyRef<'_, PyDrive>>,
        bodies: Vec<PyRef<'_, PyClump>>,
        lid: Option<PyRef<'_, PyLid>>,
        tracking: Option<PyRef<'_, PyTracking>>,
        skin: Option<f64>,
        threads: usize,
        max_initial_overlap: f64,
        rebuild_every_step: bool,
        start_time: f64,
        lammps_legacy: bool,
        edge_correction: bool,
    ) -> PyResult<Self> {
        let mut walls: Vec<Wall> = walls.iter().map(|w| w.inner.clone()).collect();
        let lid = lid.map(|l| {
            walls.push(l.wall.clone());
            (walls.len() - 1, l.mass)
        });
        let cfg = SystemConfig {
            position: grains.position.clone(),
            velocity: grains.velocity.clone(),
            omega: grains.omega.clone(),
            radius: grains.radius.clone(),
            mass: grains.mass.clone(),
            species: grains.species.clone(),
            table: pair_table(&pair_params, clip_attraction)?,
            walls,
            drive: drive_of(drive, dt, start_time),
            clumps: bodies.iter().map(|b| b.inner.clone()).collect(),
            lid,
            tracking: tracking_of(tracking),
            gravity: Vec3::from(gravity),
            domain: domain.inner,
            dt,
            skin,
            threads,
            max_initial_overlap,
            rebuild: if rebuild_every_step { RebuildPolicy::EveryStep } else { RebuildPolicy::Auto },
            convention: if lammps_legacy { Convention::LammpsLegacy } else { Convention::Granrust },
            edge_correction,
            start_time,
        };
        Ok(Self { inner: System::new(cfg).map_err(to_py)? })
    }

    /// Advance `steps` time steps with the GIL released; Ctrl-C is honoured between chunks.
    fn run(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let mut left = steps;
        while left > 0 {
            let chunk = left.min(SIGNAL_CHUNK);
            let inner = &mut self.inner;
            py.detach(|| inner.run(chunk)).map_err(to_py)?;
            left -= chunk;
            py.check_signals()?;
        }
        Ok(())
    }

    #[getter]
    fn n(&self) -> usize {
        self.inner.len()
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    #[getter]
    fn step(&self) -> u64 {
        self.inner.step_count()
    }
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }
    #[getter]
    fn stable_dt(&self) -> f64 {
        self.inner.stable_dt()
    }
    #[getter]
    fn skin(&self) -> f64 {
        self.inner.skin()
    }
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }
    #[getter]
    fn neighbour_builds(&self) -> u64 {
        self.inner.neighbour_builds()
    }

    /// Positions wrapped into the periodic box, tag order, shape (N, 3).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors_to_array(py, &self.tag_ordered(|p, i| p.position[i]))
    }
    /// Positions with periodic images undone.
    #[getter]
    fn unwrapped_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let d = *self.inner.domain();
        vectors_to_array(py, &self.tag_ordered(|p, i| d.unwrap(&p.position[i], &p.image[i])))
    }
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors_to_array(py, &self.tag_ordered(|p, i| p.velocity[i]))
    }
    #[getter]
    fn omega<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors_to_array(py, &self.tag_ordered(|p, i| p.omega[i]))
    }
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors_to_array(py, &self.tag_ordered(|p, i| p.force[i]))
    }
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vectors_to_array(py, &self.tag_ordered(|p, i| p.torque[i]))
    }
    #[getter]
    fn radius<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.tag_ordered(|p, i| p.radius[i]).into_pyarray(py)
    }
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.tag_ordered(|p, i| p.mass[i]).into_pyarray(py)
    }

    /// Replace velocities and spins (tag order).
    fn set_velocities(&mut self, velocity: PyReadonlyArray2<'_, f64>, omega: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let v = vec3_rows("velocity", &velocity)?;
        let w = vec3_rows("omega", &omega)?;
        self.inner.set_velocities(&v, &w).map_err(to_py)
    }

    /// (translational, rotational) kinetic energy in J.
    fn kinetic_energy(&self) -> (f64, f64) {
        let e = self.inner.kinetic_energy();
        (e.translational, e.rotational)
    }
    /// (normal Hertz, tangential spring) elastic energy of all contacts in J.
    fn elastic_energy(&self) -> (f64, f64) {
        let e = self.inner.elastic_energy();
        (e.normal, e.tangential)
    }
    fn potential_energy(&self) -> f64 {
        self.inner.potential_energy()
    }
    /// (linear, orbital angular, spin angular) momentum about the origin.
    fn momentum<'py>(&self, py: Python<'py>) -> (Array1<'py>, Array1<'py>, Array1<'py>) {
        let m = self.inner.momentum();
        let a = |v: Vec3| v.as_slice().to_vec().into_pyarray(py);
        (a(m.linear), a(m.orbital), a(m.spin))
    }
    /// Displacement and velocity of the driven walls now (the kernel's drive state).
    fn drive_state<'py>(&self, py: Python<'py>) -> (Array1<'py>, Array1<'py>) {
        let (u, v) = self.inner.drive_state();
        (u.as_slice().to_vec().into_pyarray(py), v.as_slice().to_vec().into_pyarray(py))
    }
    /// Wall-clock seconds per stage of the step: integrate, neighbour, pairs, walls.
    fn stage_times(&self) -> std::collections::HashMap<&'static str, f64> {
        let t = self.inner.stage_times();
        [("integrate", t.integrate), ("neighbour", t.neighbour), ("pairs", t.pairs), ("walls", t.walls)].into_iter().collect()
    }

    /// The observable `name` now, as a dict of floats and arrays (names of the HDF5 contract).
    #[pyo3(signature = (name, axis=(0.0, 0.0), wall=None, tolerance=0.0, body=0))]
    fn observe<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        axis: (f64, f64),
        wall: Option<usize>,
        tolerance: f64,
        body: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        observe::observe(py, &self.inner, name, [axis.0, axis.1], wall, tolerance, body)
    }

    /// Number of sphere-sphere contacts (overlap > 0).
    fn contact_count(&self) -> usize {
        self.inner.contact_count()
    }

    /// The full dynamical state (a checkpoint).
    fn snapshot(&self) -> PySnapshot {
        PySnapshot { inner: self.inner.snapshot() }
    }
    /// Load a `snapshot()` of a system built from the same configuration.
    fn restore(&mut self, snapshot: PyRef<'_, PySnapshot>) -> PyResult<()> {
        self.inner.restore(&snapshot.inner).map_err(to_py)
    }
    /// Switch the drive on (or off, None) on the walls flagged in `driven`.
    #[pyo3(signature = (drive, driven))]
    fn set_drive(&mut self, drive: Option<PyRef<'_, PyDrive>>, driven: Vec<bool>) -> PyResult<()> {
        let drive = drive_of(drive, self.inner.dt(), self.inner.time());
        self.inner.set_drive(drive, &driven).map_err(to_py)
    }
    /// Put a lid on: its plane becomes the last wall.
    fn add_lid(&mut self, lid: PyRef<'_, PyLid>) -> PyResult<()> {
        self.inner.add_lid(lid.wall.clone(), lid.mass).map_err(to_py)
    }
    /// Add a container wall before any lid.
    fn add_wall(&mut self, wall: PyRef<'_, PyWall>) -> PyResult<()> {
        self.inner.add_wall(wall.inner.clone()).map_err(to_py)
    }
    fn set_applied_torque(&mut self, body: usize, torque: f64) -> PyResult<()> {
        self.inner.set_applied_torque(body, torque).map_err(to_py)
    }
    fn remove_lid(&mut self) -> PyResult<()> {
        self.inner.remove_lid().map_err(to_py)
    }
    /// Start the accumulating observables of `tracking` now (those running before stop).
    fn set_tracking(&mut self, tracking: PyRef<'_, PyTracking>) -> PyResult<()> {
        self.inner.set_tracking(&tracking.inner).map_err(to_py)
    }
    fn set_domain(&mut self, domain: PyRef<'_, PyDomain>) -> PyResult<()> {
        self.inner.set_domain(domain.inner).map_err(to_py)
    }
    /// Count the time from `time` at step 0.
    fn restart_clock(&mut self, time: f64) {
        self.inner.restart_clock(time)
    }
    fn translate(&mut self, shift: [f64; 3]) -> PyResult<()> {
        self.inner.translate(Vec3::from(shift)).map_err(to_py)
    }
    /// Start from a `snapshot()` of a system with the same walls and bodies, at `time`
    /// (another time step or contact rules allowed; trackers start afresh).
    fn start_from(&mut self, snapshot: PyRef<'_, PySnapshot>, time: f64) -> PyResult<()> {
        self.inner.start_from(&snapshot.inner, time).map_err(to_py)
    }
}

impl PySystem {
    fn tag_ordered<T: Copy + Default>(&self, f: impl Fn(&dem_core::state::Particles, usize) -> T) -> Vec<T> {
        let p = self.inner.particles();
        let mut out = vec![T::default(); p.len()];
        for i in 0..p.len() {
            out[p.tag[i] as usize] = f(p, i);
        }
        out
    }
}

/// Rayleigh time, thesis eq. 2.6.
#[pyfunction]
fn rayleigh_time(radius_min: f64, density: f64, young: f64, poisson: f64) -> f64 {
    dem_core::rayleigh_time(radius_min, density, &dem_core::Material { young, poisson })
}

/// (kn, kt) from the two materials, thesis eq. 2.5.
#[pyfunction]
fn stiffness_from_materials(young_a: f64, poisson_a: f64, young_b: f64, poisson_b: f64) -> (f64, f64) {
    dem_core::stiffness_from_materials(
        &dem_core::Material { young: young_a, poisson: poisson_a },
        &dem_core::Material { young: young_b, poisson: poisson_b },
    )
}

/// For each point, its distance to the triangle mesh and how many of the mesh's triangles
/// a vertical ray from it downwards crosses (odd: inside a closed mesh, or above the floor
/// of a container open at the top); `granrust.scenes.mesh.inside_sites` fills containers with it.
#[pyfunction]
fn mesh_probe<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'_, f64>,
    triangles: PyReadonlyArray2<'_, i64>,
    points: PyReadonlyArray2<'_, f64>,
) -> PyResult<(Array1<'py>, Bound<'py, PyArray1<i64>>)> {
    let mesh = mesh_from_arrays("mesh", &vertices, &triangles)?;
    let points = vec3_rows("points", &points)?;
    let distance: Vec<f64> = points.iter().map(|p| mesh.distance(p)).collect();
    let crossings: Vec<i64> = points.iter().map(|p| mesh.crossings_below(p) as i64).collect();
    Ok((distance.into_pyarray(py), crossings.into_pyarray(py)))
}

/// The observables of the HDF5 contract, from the kernel's registry: a list of dicts with
/// name, fields (name, shape, unit), options, tracker and doc.
#[pyfunction]
fn observables(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    observe::registry_table(py)
}

/// Displacement and velocity at t = 0 of a drive (the noise drive's multisine with its
/// seeded phases), without building a system.
#[pyfunction]
fn drive_start<'py>(py: Python<'py>, drive: PyRef<'py, PyDrive>) -> PyResult<(Array1<'py>, Array1<'py>)> {
    let (u, v) = drive.to_kernel(1.0, 0.0).at(0.0);
    Ok((u.as_slice().to_vec().into_pyarray(py), v.as_slice().to_vec().into_pyarray(py)))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let missing = cpu::missing_features();
    if !missing.is_empty() {
        return Err(pyo3::exceptions::PyImportError::new_err(format!(
            "granrust's kernel was built for x86-64-v3 and this processor lacks {}; rebuild it on this \
             machine, in the project's checkout: RUSTFLAGS=\"-C target-cpu=native\" pip install .",
            missing.join(", ")
        )));
    }
    m.add("target_features", cpu::compiled_features())?;
    m.add_class::<PySystem>()?;
    m.add_class::<PySnapshot>()?;
    m.add_class::<PyContact>()?;
    m.add_class::<PyWall>()?;
    m.add_class::<PyDrive>()?;
    m.add_class::<PyClump>()?;
    m.add_class::<PyLid>()?;
    m.add_class::<PyTracking>()?;
    m.add_class::<PyGrains>()?;
    m.add_class::<PyDomain>()?;
    m.add_function(wrap_pyfunction!(rayleigh_time, m)?)?;
    m.add_function(wrap_pyfunction!(stiffness_from_materials, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_probe, m)?)?;
    m.add_function(wrap_pyfunction!(observables, m)?)?;
    m.add_function(wrap_pyfunction!(drive_start, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

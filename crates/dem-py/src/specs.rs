//! Typed specifications handed from Python to the kernel: contact parameters, walls, the
//! drive, bodies, the lid, tracking, the grains and the domain. Each constructor takes
//! named, typed arguments, converts them to the kernel's type at once and raises
//! `SceneError` naming the argument; what the kernel checks itself when the spec is used
//! (ranges of contact parameters, masses, the lid's plane, body members, domain bounds) is
//! left to it, so that each check is made once.

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use dem_core::{ClumpSpec, Cone, ContactParams, Cylinder, Domain, Drive, LeverArm, NoiseDrive, Plane, Shape, Tracking, Vec3, Wall};

use crate::convert::{finite, mesh_from_arrays, vec3_rows};
use crate::errors::{scene_error, to_py};

/// Hertz–Mindlin parameters of one kind of contact (thesis eq. 2.4), checked by the
/// kernel's `ContactParams::validate` when made.
#[pyclass(name = "Contact", module = "granrust._core", frozen)]
pub struct PyContact {
    pub inner: ContactParams,
}

#[pymethods]
impl PyContact {
    #[new]
    #[pyo3(signature = (kn, kt, gamma_n, gamma_t, mu, alpha_n, clip_attraction=false))]
    fn new(kn: f64, kt: f64, gamma_n: f64, gamma_t: f64, mu: f64, alpha_n: f64, clip_attraction: bool) -> PyResult<Self> {
        let inner = ContactParams { kn, kt, gamma_n, gamma_t, mu, alpha_n, clip_attraction };
        inner.validate("contact").map_err(to_py)?;
        Ok(Self { inner })
    }
    #[getter]
    fn kn(&self) -> f64 {
        self.inner.kn
    }
    #[getter]
    fn kt(&self) -> f64 {
        self.inner.kt
    }
    #[getter]
    fn gamma_n(&self) -> f64 {
        self.inner.gamma_n
    }
    #[getter]
    fn gamma_t(&self) -> f64 {
        self.inner.gamma_t
    }
    #[getter]
    fn mu(&self) -> f64 {
        self.inner.mu
    }
    #[getter]
    fn alpha_n(&self) -> f64 {
        self.inner.alpha_n
    }
    #[getter]
    fn clip_attraction(&self) -> bool {
        self.inner.clip_attraction
    }
}

/// A wall of one of the kernel's shapes, made by `Wall.plane`, `.cylinder`, `.cone` or
/// `.mesh`. `arm` is where the tangential force acts ("contact" or "surface"); a `driven`
/// wall moves with the system's drive.
#[pyclass(name = "Wall", module = "granrust._core", frozen)]
pub struct PyWall {
    pub inner: Wall,
}

#[pymethods]
impl PyWall {
    /// The plane through `point` whose `normal` (any non-zero length) points into the domain.
    #[staticmethod]
    #[pyo3(signature = (point, normal, contact, *, tangential=true, arm="contact", driven=false))]
    fn plane(point: [f64; 3], normal: [f64; 3], contact: PyRef<'_, PyContact>, tangential: bool, arm: &str, driven: bool) -> PyResult<Self> {
        finite("plane.point", &point)?;
        finite("plane.normal", &normal)?;
        let n = Vec3::from(normal);
        if !(n.norm() > 0.0) {
            return Err(scene_error("plane.normal must be a non-zero vector"));
        }
        Self::made(Shape::Plane(Plane::new(Vec3::from(point), n)), &contact, tangential, arm, driven)
    }

    /// The inner surface of a vertical cylinder of `radius` about the axis `(x, y)`.
    #[staticmethod]
    #[pyo3(signature = (radius, axis, contact, *, tangential=true, arm="contact", driven=false))]
    fn cylinder(radius: f64, axis: [f64; 2], contact: PyRef<'_, PyContact>, tangential: bool, arm: &str, driven: bool) -> PyResult<Self> {
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(scene_error(&format!("invalid value cylinder.radius = {radius}: must be > 0")));
        }
        finite("cylinder.axis", &axis)?;
        Self::made(Shape::Cylinder(Cylinder { axis, radius }), &contact, tangential, arm, driven)
    }

    /// A funnel with its apex down at `apex` and `slope` (rad) above the horizontal.
    #[staticmethod]
    #[pyo3(signature = (apex, slope, contact, *, tangential=true, arm="contact", driven=false))]
    fn cone(apex: [f64; 3], slope: f64, contact: PyRef<'_, PyContact>, tangential: bool, arm: &str, driven: bool) -> PyResult<Self> {
        finite("cone.apex", &apex)?;
        if !(slope > 0.0 && slope < std::f64::consts::FRAC_PI_2) {
            return Err(scene_error(&format!("invalid value cone.slope = {slope}: must be in (0, pi/2) rad")));
        }
        Self::made(Shape::Cone(Cone::new(Vec3::from(apex), slope)), &contact, tangential, arm, driven)
    }

    /// A triangle mesh: `vertices` (V, 3) in m, `triangles` (T, 3) vertex indices.
    #[staticmethod]
    #[pyo3(signature = (vertices, triangles, contact, *, tangential=true, arm="contact", driven=false))]
    fn mesh(
        vertices: PyReadonlyArray2<'_, f64>,
        triangles: PyReadonlyArray2<'_, i64>,
        contact: PyRef<'_, PyContact>,
        tangential: bool,
        arm: &str,
        driven: bool,
    ) -> PyResult<Self> {
        let mesh = mesh_from_arrays("mesh", &vertices, &triangles)?;
        Self::made(Shape::Mesh(mesh), &contact, tangential, arm, driven)
    }

    /// "plane", "cylinder", "cone" or "mesh".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner.shape {
            Shape::Plane(_) => "plane",
            Shape::Cylinder(_) => "cylinder",
            Shape::Cone(_) => "cone",
            Shape::Mesh(_) => "mesh",
        }
    }
    #[getter]
    fn driven(&self) -> bool {
        self.inner.driven
    }
}

impl PyWall {
    fn made(shape: Shape, contact: &PyContact, tangential: bool, arm: &str, driven: bool) -> PyResult<Self> {
        let arm = match arm {
            "contact" => LeverArm::ContactPoint,
            "surface" => LeverArm::Surface,
            other => return Err(scene_error(&format!("arm = '{other}': expected 'contact' or 'surface'"))),
        };
        Ok(Self { inner: Wall { shape, params: contact.inner, tangential, arm, driven } })
    }
}

/// The parameters of a drive; the kernel's `Drive` is made from them when a system gets it
/// (a noise drive advances its phasors by the system's time step from its start time).
#[derive(Clone, Debug)]
enum DriveKind {
    Sine { amplitude: f64, frequency: f64, phase: f64, direction: Vec3 },
    Noise { gamma: f64, band: [f64; 2], components: usize, seed: u64, g: f64, direction: Vec3 },
}

/// The container's drive: `Drive.sine` (thesis eq. 1.2) or `Drive.noise` (the shaker's
/// band-limited signal, sec. 2.1.1).
#[pyclass(name = "Drive", module = "granrust._core", frozen)]
pub struct PyDrive {
    kind: DriveKind,
}

#[pymethods]
impl PyDrive {
    /// `amplitude * direction * sin(2 pi frequency t + phase)`; `direction` is normalised.
    #[staticmethod]
    #[pyo3(signature = (amplitude, frequency, phase, direction))]
    fn sine(amplitude: f64, frequency: f64, phase: f64, direction: [f64; 3]) -> PyResult<Self> {
        let direction = checked_direction(direction)?.normalize();
        Ok(Self { kind: DriveKind::Sine { amplitude, frequency, phase, direction } })
    }

    /// A random-phase multisine of `components` accelerations over `band` (Hz) with
    /// Gamma = sqrt(2) a_rms / g, reproducible from `seed`.
    #[staticmethod]
    #[pyo3(signature = (gamma, band, components, seed, direction, g))]
    fn noise(gamma: f64, band: [f64; 2], components: usize, seed: u64, direction: [f64; 3], g: f64) -> PyResult<Self> {
        let direction = checked_direction(direction)?;
        if !(band[0] > 0.0 && band[1] > band[0]) {
            return Err(scene_error(&format!("drive.band = {band:?}: expected 0 < f1 < f2")));
        }
        if components == 0 {
            return Err(scene_error("drive.components must be >= 1"));
        }
        Ok(Self { kind: DriveKind::Noise { gamma, band, components, seed, g, direction } })
    }

    /// "sine" or "noise".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.kind {
            DriveKind::Sine { .. } => "sine",
            DriveKind::Noise { .. } => "noise",
        }
    }
}

fn checked_direction(direction: [f64; 3]) -> PyResult<Vec3> {
    let d = Vec3::from(direction);
    if !(d.norm() > 0.0) {
        return Err(scene_error("drive.direction must be a non-zero vector"));
    }
    finite("drive.direction", d.as_slice())?;
    Ok(d)
}

impl PyDrive {
    /// The kernel's drive for a system stepping by `dt` from `t0`.
    pub fn to_kernel(&self, dt: f64, t0: f64) -> Drive {
        match self.kind.clone() {
            DriveKind::Sine { amplitude, frequency, phase, direction } => Drive::Sine { amplitude, frequency, phase, direction },
            DriveKind::Noise { gamma, band, components, seed, g, direction } => {
                Drive::Noise(NoiseDrive::new(gamma, band, components, seed, dt, t0, g, direction))
            }
        }
    }
}

/// The kernel's drive of an optional spec (none: the walls stand still).
pub fn drive_of(drive: Option<PyRef<'_, PyDrive>>, dt: f64, t0: f64) -> Drive {
    drive.map_or(Drive::Static, |d| d.to_kernel(dt, t0))
}

/// A rigid body of particles (`members`, tag indices) turning about the vertical axis
/// through `centre` only, at `omega` (rad/s), driven by `torque` (N m).
#[pyclass(name = "Clump", module = "granrust._core", frozen)]
pub struct PyClump {
    pub inner: ClumpSpec,
}

#[pymethods]
impl PyClump {
    #[new]
    #[pyo3(signature = (members, centre, omega=0.0, torque=0.0))]
    fn new(members: Vec<i64>, centre: [f64; 3], omega: f64, torque: f64) -> PyResult<Self> {
        let members = members
            .into_iter()
            .map(|m| u32::try_from(m).map_err(|_| scene_error(&format!("body.members has the invalid index {m}"))))
            .collect::<PyResult<_>>()?;
        finite("body.centre", &centre)?;
        finite("body.omega", &[omega])?;
        finite("body.torque", &[torque])?;
        Ok(Self { inner: ClumpSpec { members, centre: Vec3::from(centre), omega, applied_torque: torque } })
    }
}

/// A lid: a horizontal plane `wall` (normal down, not driven) of `mass` kg that moves
/// vertically under gravity and the grains' forces (the kernel checks both when it is put on).
#[pyclass(name = "Lid", module = "granrust._core", frozen)]
pub struct PyLid {
    pub wall: Wall,
    pub mass: f64,
}

#[pymethods]
impl PyLid {
    #[new]
    fn new(wall: PyRef<'_, PyWall>, mass: f64) -> Self {
        Self { wall: wall.inner.clone(), mass }
    }
}

/// The accumulating observables: Theta_c about `collective_axis` (eq. 3.2; None: not
/// kept), the energy balance, and the force records of the walls of index `walls`.
#[pyclass(name = "Tracking", module = "granrust._core", frozen)]
pub struct PyTracking {
    pub inner: Tracking,
}

#[pymethods]
impl PyTracking {
    #[new]
    #[pyo3(signature = (collective_axis=None, energy=false, walls=Vec::new()))]
    fn new(collective_axis: Option<[f64; 2]>, energy: bool, walls: Vec<usize>) -> PyResult<Self> {
        if let Some(axis) = collective_axis {
            finite("tracking.collective_axis", &axis)?;
        }
        Ok(Self { inner: Tracking { collective_axis, energy, walls } })
    }
}

/// The tracking of an optional spec (none: nothing accumulated).
pub fn tracking_of(tracking: Option<PyRef<'_, PyTracking>>) -> Tracking {
    tracking.map(|t| t.inner.clone()).unwrap_or_default()
}

/// The particles in tag order: positions, velocities and spins (N, 3), radii, masses and
/// species indices (N). Lengths, finiteness and ranges are the kernel's checks.
#[pyclass(name = "Grains", module = "granrust._core", frozen)]
pub struct PyGrains {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub species: Vec<u16>,
}

#[pymethods]
impl PyGrains {
    #[new]
    fn new(
        position: PyReadonlyArray2<'_, f64>,
        velocity: PyReadonlyArray2<'_, f64>,
        omega: PyReadonlyArray2<'_, f64>,
        radius: PyReadonlyArray1<'_, f64>,
        mass: PyReadonlyArray1<'_, f64>,
        species: PyReadonlyArray1<'_, i64>,
    ) -> PyResult<Self> {
        let species = species
            .as_array()
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                u16::try_from(s).map_err(|_| scene_error(&format!("invalid value species[{i}] = {s}: must be a non-negative species index")))
            })
            .collect::<PyResult<_>>()?;
        Ok(Self {
            position: vec3_rows("position", &position)?,
            velocity: vec3_rows("velocity", &velocity)?,
            omega: vec3_rows("omega", &omega)?,
            radius: radius.as_array().to_vec(),
            mass: mass.as_array().to_vec(),
            species,
        })
    }
    /// Number of particles.
    #[getter]
    fn n(&self) -> usize {
        self.position.len()
    }
}

/// The simulation box `lo`..`hi` (m), periodic along the axes flagged in `periodic`.
#[pyclass(name = "Domain", module = "granrust._core", frozen)]
pub struct PyDomain {
    pub inner: Domain,
}

#[pymethods]
impl PyDomain {
    #[new]
    #[pyo3(signature = (lo, hi, periodic=[false, false, false]))]
    fn new(lo: [f64; 3], hi: [f64; 3], periodic: [bool; 3]) -> Self {
        Self { inner: Domain { lo: Vec3::from(lo), hi: Vec3::from(hi), periodic } }
    }
}

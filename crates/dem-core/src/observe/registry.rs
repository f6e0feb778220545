//! The one list of observables: names, fields, per-sample shapes, units, options and what
//! must be switched on when the system is built. The binding, the Python front (scene-file
//! schema, HDF5 writer), the type stub and the docs all read this table, so that a new
//! observable is declared here once.

/// Shape of one sample of a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One number.
    Scalar,
    /// A 3-vector.
    Vector,
    /// One number per grain (body spheres excluded).
    PerGrain,
}

/// One field of an observable.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    pub name: &'static str,
    pub shape: Shape,
    /// SI unit as written in the docs ("1" for a pure number).
    pub unit: &'static str,
}

/// One observable of the HDF5 contract.
#[derive(Clone, Copy, Debug)]
pub struct Observable {
    pub name: &'static str,
    pub fields: &'static [Field],
    /// Options a scene may give it (`[record].<name>.<option>`).
    pub options: &'static [&'static str],
    /// What has to be switched on when the system is built, because the observable
    /// accumulates every step (`None`: computed from the state when asked).
    pub tracker: Option<&'static str>,
    /// What it is, with the thesis equation or section it follows.
    pub doc: &'static str,
}

const fn scalar(name: &'static str, unit: &'static str) -> Field {
    Field { name, shape: Shape::Scalar, unit }
}

const fn vector(name: &'static str, unit: &'static str) -> Field {
    Field { name, shape: Shape::Vector, unit }
}

/// Every observable, in the order of the HDF5 contract.
pub const OBSERVABLES: &[Observable] = &[
    Observable {
        name: "vane",
        fields: &[scalar("theta", "rad"), scalar("omega", "rad/s")],
        options: &[],
        tracker: None,
        doc: "the vane's turn since the start of the run (unwrapped) and its angular velocity (sec. 2.2.1)",
    },
    Observable {
        name: "lid",
        fields: &[scalar("z", "m"), scalar("vz", "m/s")],
        options: &[],
        tracker: None,
        doc: "the lid's height and vertical velocity (sec. 6.2)",
    },
    Observable {
        name: "collective_rotation",
        fields: &[scalar("omega_c", "rad/s"), scalar("theta_c", "rad")],
        options: &[],
        tracker: Some("track_collective"),
        doc: "the grains' collective angular velocity Omega_c (eq. 3.1) and its integral Theta_c (eq. 3.2)",
    },
    Observable {
        name: "angular_momentum",
        fields: &[scalar("m_ax", "kg m^2/s"), scalar("m_rot", "kg m^2/s")],
        options: &[],
        tracker: None,
        doc: "axial angular momentum of the grains' motion and of their spins about the axis (sec. 3.1.4)",
    },
    Observable {
        name: "center_of_mass",
        fields: &[vector("position", "m"), vector("velocity", "m/s")],
        options: &[],
        tracker: None,
        doc: "the grains' centre of mass and its velocity (the drift V^CM of ch. 5)",
    },
    Observable {
        name: "kinetic_energy",
        fields: &[scalar("translational", "J"), scalar("rotational", "J")],
        options: &[],
        tracker: None,
        doc: "the grains' kinetic energy (ch. 6)",
    },
    Observable {
        name: "coordination",
        fields: &[scalar("z", "1")],
        options: &["tolerance"],
        tracker: None,
        doc: "mean number of contacts per grain, gaps up to tolerance x the smaller radius counted (sec. 5.2.1)",
    },
    Observable {
        name: "wall_force",
        fields: &[
            vector("normal", "N"),
            vector("tangential", "N"),
            Field { name: "profile", shape: Shape::PerGrain, unit: "N" },
        ],
        options: &["wall"],
        tracker: Some("track_walls"),
        doc: "a wall's total normal and tangential force on the grains and each grain's normal force (sec. 5.2.2)",
    },
    Observable {
        name: "energy_balance",
        fields: &[
            scalar("drive_work", "J"),
            scalar("dissipated", "J"),
            scalar("kinetic", "J"),
            scalar("potential", "J"),
            scalar("elastic", "J"),
            scalar("residual", "J"),
        ],
        options: &[],
        tracker: Some("track_energy"),
        doc: "work done by the drive, energy dissipated, the energies, and the residual of the balance",
    },
    Observable {
        name: "moment_of_inertia",
        fields: &[scalar("axial", "kg m^2")],
        options: &[],
        tracker: None,
        doc: "the grains' moment of inertia about the container axis, I = sum m_i r_i^2 with r_i the distance from the axis (eq. 3.4, fig. 3.7)",
    },
    Observable {
        name: "vane_kinetic_energy",
        fields: &[scalar("kinetic", "J"), scalar("inertia", "kg m^2")],
        options: &[],
        tracker: None,
        doc: "the vane's I omega^2/2 and its moment of inertia I; the time average minus I <omega>^2/2 is K_v = I Var(omega)/2 (sec. 6.2, fig. 6.1b)",
    },
    Observable {
        name: "bottom_layer",
        fields: &[
            scalar("vx_sum", "m/s"),
            scalar("count", "1"),
            Field { name: "compenetration", shape: Shape::PerGrain, unit: "m" },
        ],
        options: &["wall", "tolerance"],
        tracker: None,
        doc: "the grains within tolerance x R of a plane wall (default the bottom plate, tolerance 0.5): the sum of their v_x and their number, and each grain's compenetration max(0, R - d) with the plate (sec. 5.2.2, fig. 5.5)",
    },
];

/// The observable called `name`.
pub fn observable(name: &str) -> Option<&'static Observable> {
    OBSERVABLES.iter().find(|o| o.name == name)
}

/// The names of all observables, comma separated (for error messages).
pub fn names() -> String {
    OBSERVABLES.iter().map(|o| o.name).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_fields_are_unique() {
        for (i, a) in OBSERVABLES.iter().enumerate() {
            assert!(OBSERVABLES[i + 1..].iter().all(|b| b.name != a.name), "{} twice", a.name);
            for (j, f) in a.fields.iter().enumerate() {
                assert!(a.fields[j + 1..].iter().all(|g| g.name != f.name), "{}.{} twice", a.name, f.name);
            }
        }
        assert_eq!(observable("wall_force").unwrap().tracker, Some("track_walls"));
        assert!(observable("nothing").is_none());
        // Computed from the state when recorded: nothing accumulates in the step loop.
        for name in ["moment_of_inertia", "vane_kinetic_energy", "bottom_layer"] {
            assert_eq!(observable(name).unwrap().tracker, None, "{name}");
        }
    }
}

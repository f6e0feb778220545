//! Per-step accumulations for the observables that integrate over time.

/// Which accumulations a system keeps (chosen when it is built, so that a run that does
/// not record them pays nothing, and a run that does gives the same trajectory).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tracking {
    /// Axis `(x, y)` of the collective rotation Theta_c (eq. 3.2).
    pub collective_axis: Option<[f64; 2]>,
    /// Energy balance: drive and torque work, dissipation.
    pub energy: bool,
    /// Walls whose force on each grain is kept (for `wall_force`).
    pub walls: Vec<usize>,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CollectiveTracker {
    pub axis: [f64; 2],
    /// Theta_c = integral of Omega_c dt (trapezoidal rule over the steps).
    pub theta_c: f64,
    pub last_omega_c: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyTracker {
    pub initial: f64,
    pub drive_work: f64,
    pub torque_work: f64,
    pub dissipated: f64,
    pub last_drive_power: f64,
    pub last_torque_power: f64,
    pub last_dissipation_power: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trackers {
    pub collective: Option<CollectiveTracker>,
    pub energy: Option<EnergyTracker>,
}

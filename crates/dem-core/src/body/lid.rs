//! A lid: a horizontal plane wall (normal pointing down) free to move vertically, with its
//! own mass and gravity (sec. 6.2: 218 g resting on the grains).

/// Vertical state of the lid; its wall is `walls[wall]` of the system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lid {
    pub wall: usize,
    /// Height of the wall's plane at rest (its `point.z`).
    pub rest: f64,
    pub z: f64,
    pub vz: f64,
    pub mass: f64,
    /// Vertical force of the last evaluation, gravity included.
    pub force: f64,
}

impl Lid {
    pub fn kick_drift(&mut self, dt: f64) {
        self.vz += 0.5 * dt * self.force / self.mass;
        self.z += self.vz * dt;
    }

    pub fn kick(&mut self, force: f64, dt: f64) {
        self.force = force;
        self.vz += 0.5 * dt * force / self.mass;
    }
}

//! `vane_kinetic_energy`: the vane's rotational kinetic energy I omega^2 / 2 about its axis
//! now, and its moment of inertia I (sec. 6.2, fig. 6.1b). The thesis' K_v = I [<Omega^2> -
//! <Omega>^2] / 2 is the time average of the first minus I <omega>^2 / 2: the energy of the
//! fluctuations about the mean rotation a motor imposes.

use crate::system::System;

impl System {
    /// (I omega^2 / 2, I) of clump `k`, if the system has it.
    pub fn vane_kinetic_energy(&self, k: usize) -> Option<(f64, f64)> {
        self.clumps().get(k).map(|c| (0.5 * c.inertia * c.omega * c.omega, c.inertia))
    }
}

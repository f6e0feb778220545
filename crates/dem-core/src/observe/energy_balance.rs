//! `energy_balance`: work of the drive and of applied torques, energy dissipated in
//! contacts, and the mechanical energy; the residual
//! `E(t) - E(0) - W_drive - W_torque + D` measures the integration error of the run.

use crate::state::Vec3;
use crate::system::System;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBalance {
    pub drive_work: f64,
    pub torque_work: f64,
    pub dissipated: f64,
    pub kinetic: f64,
    pub potential: f64,
    pub elastic: f64,
    pub residual: f64,
}

impl System {
    /// Kinetic energy of grains and bodies, J.
    pub(crate) fn total_kinetic(&self) -> f64 {
        let k = self.kinetic_energy();
        let bodies: f64 = self.clumps.iter().map(|c| 0.5 * c.inertia * c.omega * c.omega).sum();
        let lid = self.lid.map_or(0.0, |l| 0.5 * l.mass * l.vz * l.vz);
        k.translational + k.rotational + bodies + lid
    }

    /// Gravitational energy of grains and the lid (bodies turn about a fixed axis).
    pub(crate) fn total_potential(&self) -> f64 {
        self.potential_energy() - self.lid.map_or(0.0, |l| l.mass * self.gravity.z * l.z)
    }

    /// Kinetic + gravitational + Hertz elastic energy (the tangential springs are counted
    /// in the dissipation, see `hertz_mindlin`).
    pub(crate) fn mechanical_energy(&self) -> f64 {
        self.total_kinetic() + self.total_potential() + self.elastic_energy().normal
    }

    /// Power the drive delivers to the grains through the driven walls now.
    pub(crate) fn drive_power(&self) -> f64 {
        let v = self.drive_now.1;
        if v == Vec3::zeros() {
            return 0.0;
        }
        let mut p = 0.0;
        for (w, wall) in self.walls.iter().enumerate() {
            if wall.driven && !self.wall_record[w].is_empty() {
                p += self.wall_record[w].iter().map(|f| (f[0] + f[1]).dot(&v)).sum::<f64>();
            }
        }
        p
    }

    pub(crate) fn torque_power(&self) -> f64 {
        self.clumps.iter().map(|c| c.applied_torque * c.omega).sum()
    }

    /// Power dissipated in all contacts at the end of the last step (or at set-up), W.
    pub(crate) fn dissipation_power(&self) -> f64 {
        self.pair_dissipation() + self.wall_dissipation.iter().flatten().sum::<f64>()
    }

    pub fn energy_balance(&self) -> Option<EnergyBalance> {
        let t = self.trackers.energy?;
        let (kinetic, potential, elastic) = (self.total_kinetic(), self.total_potential(), self.elastic_energy().normal);
        let residual = kinetic + potential + elastic - t.initial - t.drive_work - t.torque_work + t.dissipated;
        Some(EnergyBalance {
            drive_work: t.drive_work,
            torque_work: t.torque_work,
            dissipated: t.dissipated,
            kinetic,
            potential,
            elastic,
            residual,
        })
    }
}


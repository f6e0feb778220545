//! Kinetic, potential and elastic energies.

use crate::contact::elastic_energy;
use crate::state::Vec3;
use crate::system::System;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KineticEnergy {
    pub translational: f64,
    pub rotational: f64,
}

/// Elastic energy stored in contacts: Hertz normal part and tangential springs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticEnergy {
    pub normal: f64,
    pub tangential: f64,
}

impl System {
    /// Kinetic energy of translation and rotation of the free grains, summed in internal order.
    pub fn kinetic_energy(&self) -> KineticEnergy {
        let p = &self.parts;
        let mut e = KineticEnergy { translational: 0.0, rotational: 0.0 };
        for i in (0..p.len()).filter(|&i| p.body[i] == crate::state::NO_BODY) {
            e.translational += 0.5 * p.mass[i] * p.velocity[i].norm_squared();
            e.rotational += 0.5 * p.inertia(i) * p.omega[i].norm_squared();
        }
        e
    }

    /// Gravitational potential energy `-sum m g . x` of the unwrapped positions.
    pub fn potential_energy(&self) -> f64 {
        let p = &self.parts;
        (0..p.len())
            .filter(|&i| p.body[i] == crate::state::NO_BODY)
            .map(|i| -p.mass[i] * self.gravity.dot(&self.domain.unwrap(&p.position[i], &p.image[i])))
            .sum()
    }

    /// Elastic energy of all current contacts, sphere pairs and walls.
    pub fn elastic_energy(&self) -> ElasticEnergy {
        let p = &self.parts;
        let mut e = ElasticEnergy { normal: 0.0, tangential: 0.0 };
        for (pair, history) in self.list.pairs.iter().zip(&self.list.history) {
            let (i, j) = (pair[0] as usize, pair[1] as usize);
            let sum = p.radius[i] + p.radius[j];
            let delta = sum - self.domain.minimum_image(p.position[i] - p.position[j]).norm();
            if delta > 0.0 {
                let params = self.table.get(p.species[i] as usize, p.species[j] as usize);
                let (n, t) = elastic_energy(params, p.radius[i] * p.radius[j] / sum, delta, &history.shear);
                e.normal += n;
                e.tangential += t;
            }
        }
        for (w, (wall, history)) in self.walls.iter().zip(&self.wall_history).enumerate() {
            let offset = self.wall_motion(w).0;
            let per = wall.shape.contacts_per_grain();
            for i in 0..p.len() {
                let found = wall.shape.contacts(&(p.position[i] - offset), p.radius[i], wall.has_friction());
                for (k, (_, delta)) in found.iter().enumerate().filter_map(|(k, c)| c.map(|c| (k, c))) {
                    let s = if wall.has_friction() { history[i * per + k].shear } else { Vec3::zeros() };
                    let (n, t) = elastic_energy(&wall.params, p.radius[i], delta, &s);
                    e.normal += n;
                    e.tangential += t;
                }
            }
        }
        e
    }
}

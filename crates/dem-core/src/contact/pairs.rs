//! The pass over particle pairs: forces into per-pair buffers in parallel, then a
//! per-particle reduction in a fixed order (no atomics, bitwise identical for any
//! thread count).

use rayon::prelude::*;

use super::{hertz_mindlin, ContactGeometry, Kinematics, Tangential};
use crate::boundary::Domain;
use crate::neighbor::PairList;
use crate::species::PairTable;
use crate::state::{Particles, Vec3};

const MIN_LEN: usize = 1024;

/// Per-pair scratch: the force on the first member, and the torques on both members
/// (left empty for frictionless scenes).
#[derive(Debug, Clone, Default)]
pub struct PairBuffers {
    pub force: Vec<Vec3>,
    pub torque: Vec<[Vec3; 2]>,
}

/// Contact forces of all pairs in `list`, summed into `parts.force`/`parts.torque`
/// together with gravity (the arrays are overwritten). `dt` is the shear increment time
/// (zero during set-up, as LAMMPS does, so that a first evaluation leaves history alone).
pub fn pair_forces<T: Tangential>(
    parts: &mut Particles,
    domain: &Domain,
    table: &PairTable,
    list: &mut PairList,
    buffers: &mut PairBuffers,
    gravity: &Vec3,
    dt: f64,
) {
    let npairs = list.pairs.len();
    buffers.force.resize(npairs, Vec3::zeros());
    if T::ACTIVE {
        buffers.torque.resize(npairs, [Vec3::zeros(); 2]);
    }
    let p = &*parts;
    let evaluate = |pair: &[u32; 2], shear: &mut Vec3| -> (Vec3, [Vec3; 2]) {
        let (i, j) = (pair[0] as usize, pair[1] as usize);
        let d = domain.minimum_image(p.position[i] - p.position[j]);
        let dist2 = d.norm_squared();
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let sum = ri + rj;
        if dist2 >= sum * sum {
            if T::ACTIVE {
                *shear = Vec3::zeros();
            }
            return (Vec3::zeros(), [Vec3::zeros(); 2]);
        }
        let dist = dist2.sqrt();
        let delta = sum - dist;
        let (mi, mj) = (p.mass[i], p.mass[j]);
        let geometry = ContactGeometry {
            normal: d / dist,
            delta,
            reff: ri * rj / sum,
            meff: mi * mj / (mi + mj),
            arm_i: ri - 0.5 * delta,
            arm_j: rj - 0.5 * delta,
        };
        let kin = Kinematics { v_i: p.velocity[i], omega_i: p.omega[i], v_j: p.velocity[j], omega_j: p.omega[j] };
        let params = table.get(p.species[i] as usize, p.species[j] as usize);
        let out = hertz_mindlin::<T>(params, &geometry, &kin, shear, dt);
        (out.force, [out.torque_i, out.torque_j])
    };
    if T::ACTIVE {
        list.pairs
            .par_iter()
            .zip(list.shear.par_iter_mut())
            .zip(buffers.force.par_iter_mut().zip(buffers.torque.par_iter_mut()))
            .with_min_len(MIN_LEN)
            .for_each(|((pair, shear), (f, t))| {
                (*f, *t) = evaluate(pair, shear);
            });
    } else {
        list.pairs
            .par_iter()
            .zip(list.shear.par_iter_mut())
            .zip(buffers.force.par_iter_mut())
            .with_min_len(MIN_LEN)
            .for_each(|((pair, shear), f)| {
                *f = evaluate(pair, shear).0;
            });
    }
    reduce::<T>(parts, list, buffers, gravity);
}

/// Sum the per-pair buffers into each particle in pair order, plus gravity.
fn reduce<T: Tangential>(parts: &mut Particles, list: &PairList, buffers: &PairBuffers, gravity: &Vec3) {
    let Particles { mass, force, torque, .. } = parts;
    let mass = &*mass;
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, (f, t))| {
            let mut fi = Vec3::zeros();
            let mut ti = Vec3::zeros();
            for k in list.first[i] as usize..list.first[i + 1] as usize {
                fi += buffers.force[k];
                if T::ACTIVE {
                    ti += buffers.torque[k][0];
                }
            }
            for &k in &list.second_pairs[list.second_start[i] as usize..list.second_start[i + 1] as usize] {
                fi -= buffers.force[k as usize];
                if T::ACTIVE {
                    ti += buffers.torque[k as usize][1];
                }
            }
            *f = fi + gravity * mass[i];
            *t = ti;
        });
}

//! The one contact kernel shared by particle pairs and walls: it sees only the contact
//! geometry and the kinematics of the two bodies.

use super::tangential::Tangential;
use crate::species::ContactParams;
use crate::state::Vec3;

/// Geometry of a contact seen from body i. A wall is body j with infinite radius and mass:
/// `reff = R_i`, `meff = m_i`, `arm_j = 0`.
#[derive(Debug, Clone, Copy)]
pub struct ContactGeometry {
    /// Unit normal pointing from j (or the wall) to i.
    pub normal: Vec3,
    /// Overlap delta > 0.
    pub delta: f64,
    pub reff: f64,
    pub meff: f64,
    /// Distances from the centres to the contact point where the tangential force acts:
    /// `R - delta/2` for sphere pairs (thesis sec. 2.2.1), so that the torques of the
    /// pair sum with the orbital term to zero.
    pub arm_i: f64,
    pub arm_j: f64,
}

/// Velocities of the two bodies (the wall's spin is zero).
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    pub v_i: Vec3,
    pub omega_i: Vec3,
    pub v_j: Vec3,
    pub omega_j: Vec3,
}

/// Force on i and torques on i and j (the force on j is `-force`), and, when the energy
/// balance is tracked, the energy the contact dissipated during the step.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactOutput {
    pub force: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
    pub dissipated: f64,
}

/// Hertz–Mindlin force, thesis eq. 2.4 in the LAMMPS `gran/hertz/history` convention:
/// `F_n = sqrt(Reff delta) (kn delta - meff gamma_n v_n) n` with the signed normal
/// velocity `v_n = (v_i - v_j) . n` (SEED-NOTES item 1), optionally clipped at zero, plus
/// the tangential law `T` acting at the contact point.
///
/// Velocity Verlet evaluates forces with the half-step velocities, which makes a damped
/// contact only first-order accurate (LAMMPS' behaviour). With `implicit_dt = dt/2` the
/// damping acts on the end-of-step normal velocity instead, `v_n + (dt/2) F_n / meff`, solved
/// exactly for the contact: `F_n = sqrt(Reff delta)(kn delta - meff gamma_n v_n) /
/// (1 + gamma_n sqrt(Reff delta) dt/2)`; `implicit_dt = 0` gives the explicit form.
/// `shear_dt` is the time over which the shear history grows (`dt`, or less for a contact
/// that began inside the step, see `edge::shear_time`).
#[inline(always)]
pub fn hertz_mindlin<T: Tangential, const ENERGY: bool>(
    p: &ContactParams,
    g: &ContactGeometry,
    k: &Kinematics,
    shear: &mut Vec3,
    dt: f64,
    shear_dt: f64,
    implicit_dt: f64,
) -> ContactOutput {
    let n = g.normal;
    let v_rel = k.v_i - k.v_j;
    let vn = v_rel.dot(&n);
    let poly = (g.reff * g.delta).sqrt();
    let explicit = poly * (p.kn * g.delta - g.meff * p.gamma_n * vn);
    let normal_force = (explicit / (1.0 + p.gamma_n * poly * implicit_dt)).max(p.normal_floor());
    let mut out = ContactOutput { force: n * normal_force, torque_i: Vec3::zeros(), torque_j: Vec3::zeros(), dissipated: 0.0 };
    if ENERGY {
        // Power of the non-elastic part of the normal force on the velocity it acts on.
        let damping = normal_force - poly * p.kn * g.delta;
        let v_end = vn + implicit_dt * normal_force / g.meff;
        out.dissipated = -damping * v_end * dt;
    }
    if T::ACTIVE {
        // Velocity of the contact point of i relative to that of j.
        let spin = k.omega_i * g.arm_i + k.omega_j * g.arm_j;
        let vc = v_rel - spin.cross(&n);
        let vt = vc - n * vc.dot(&n);
        let ft = T::force(p, shear, &n, &vt, poly, g.meff, normal_force, shear_dt);
        out.force += ft;
        if ENERGY {
            // All the work of the tangential force counts as dissipated: the Mindlin spring
            // on the accumulated shear has no potential (its stiffness follows the overlap),
            // so what it holds is returned, if at all, as negative dissipation.
            out.dissipated += -ft.dot(&vt) * dt;
        }
        // r x F with r = -arm_i n for i, and +arm_j n with force -ft for j.
        let nxf = n.cross(&ft);
        out.torque_i = -nxf * g.arm_i;
        out.torque_j = -nxf * g.arm_j;
    }
    out
}

/// Elastic energy stored in a contact: Hertz `2/5 kn sqrt(Reff) delta^(5/2)` plus the
/// tangential spring `1/2 kt sqrt(Reff delta) |s|^2`.
#[inline]
pub fn elastic_energy(p: &ContactParams, reff: f64, delta: f64, shear: &Vec3) -> (f64, f64) {
    let poly = (reff * delta).sqrt();
    (0.4 * p.kn * poly * delta * delta, 0.5 * p.kt * poly * shear.norm_squared())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{MindlinHistory, NoFriction};

    fn steel() -> ContactParams {
        ContactParams { kn: 153e6, kt: 190e6, gamma_n: 3.1e4, gamma_t: 9.3e3, mu: 0.5, clip_attraction: false }
    }

    fn geometry(delta: f64) -> ContactGeometry {
        ContactGeometry { normal: Vec3::x(), delta, reff: 1e-3, meff: 1.34e-4, arm_i: 2e-3 - delta / 2.0, arm_j: 2e-3 - delta / 2.0 }
    }

    #[test]
    fn static_normal_force_is_hertz() {
        let k = Kinematics { v_i: Vec3::zeros(), omega_i: Vec3::zeros(), v_j: Vec3::zeros(), omega_j: Vec3::zeros() };
        let delta = 1e-5;
        let out = hertz_mindlin::<NoFriction, false>(&steel(), &geometry(delta), &k, &mut Vec3::zeros(), 1e-5, 1e-5, 0.0);
        let expected = 153e6 * (1e-3f64).sqrt() * delta.powf(1.5);
        assert!((out.force.x - expected).abs() < 1e-12 * expected);
    }

    #[test]
    fn approaching_grains_feel_extra_repulsion() {
        let k = Kinematics { v_i: Vec3::new(-1.0, 0.0, 0.0), omega_i: Vec3::zeros(), v_j: Vec3::zeros(), omega_j: Vec3::zeros() };
        let g = geometry(1e-5);
        let out = hertz_mindlin::<NoFriction, false>(&steel(), &g, &k, &mut Vec3::zeros(), 1e-5, 1e-5, 0.0);
        let poly = (g.reff * g.delta).sqrt();
        let expected = poly * (153e6 * 1e-5 + g.meff * 3.1e4);
        assert!((out.force.x - expected).abs() < 1e-12 * expected);
    }

    #[test]
    fn pair_torques_cancel_the_orbital_torque() {
        // Total angular momentum change: r_i x F + r_j x (-F) + tau_i + tau_j = 0.
        let k = Kinematics { v_i: Vec3::new(0.0, 0.3, -0.1), omega_i: Vec3::new(10.0, -5.0, 2.0), v_j: Vec3::zeros(), omega_j: Vec3::new(0.0, 3.0, 1.0) };
        let delta = 2e-5;
        let g = geometry(delta);
        let mut s = Vec3::zeros();
        let out = hertz_mindlin::<MindlinHistory, false>(&steel(), &g, &k, &mut s, 1e-5, 1e-5, 0.0);
        let dist = 4e-3 - delta;
        let r_ij = g.normal * dist;
        let total = r_ij.cross(&out.force) + out.torque_i + out.torque_j;
        assert!(total.norm() < 1e-15 * out.force.norm().max(1.0), "{total:?}");
    }
}

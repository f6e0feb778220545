//! The one contact kernel shared by particle pairs and walls: it sees only the contact
//! geometry and the kinematics of the two bodies.

use super::damping::NormalDamping;
use super::tangential::Tangential;
use super::ContactHistory;
use crate::species::ContactParams;
use crate::state::Vec3;

/// Geometry of a contact seen from body i. A wall is body j with infinite radius and mass:
/// `reff = R_i`, `meff = m_i`, `arm_j = 0`.
#[derive(Debug, Clone, Copy, Default)]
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

impl Kinematics {
    /// Velocity of the contact point of i relative to that of j, and its normal part.
    #[inline(always)]
    fn contact_velocity(&self, g: &ContactGeometry) -> (Vec3, f64) {
        let spin = self.omega_i * g.arm_i + self.omega_j * g.arm_j;
        let vc = self.v_i - self.v_j - spin.cross(&g.normal);
        (vc, vc.dot(&g.normal))
    }
}

/// Force on i and torques on i and j (the force on j is `-force`), the signed normal force
/// and its elastic part, and, when the energy balance is tracked, the power the contact
/// dissipates at the end of the step (W).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactOutput {
    pub force: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
    /// Signed normal force, its elastic part and its damping part (the rest, up to the
    /// clip, before any edge correction).
    pub normal: f64,
    pub elastic: f64,
    pub damping: f64,
    pub dissipation: f64,
}

/// The normal force of a touching contact before any edge correction: `sqrt(Reff delta)`,
/// its Hertz part and the total with the damping, clipped at the law's floor.
#[derive(Debug, Clone, Copy, Default)]
pub struct NormalForce {
    pub poly: f64,
    pub elastic: f64,
    pub total: f64,
}

/// Hertz–Mindlin normal force, thesis eq. 2.4a in the LAMMPS `gran/hertz/history`
/// convention: `F_n = sqrt(Reff delta) (kn delta - meff gamma_n v_n) n` with the signed
/// normal velocity `v_n = (v_i - v_j) . n` (SEED-NOTES item 1), optionally clipped at zero.
/// `D` is the normal damping law (module `damping`: the thesis' `meff gamma_n sqrt(Reff
/// delta)`, or with LAMMPS' Tsuji term).
///
/// `k` holds the half-step velocities the force pass sees, `vn_free` the end-of-step normal
/// velocity predicted without the normal damping forces. Velocity Verlet evaluates forces
/// with the half-step velocities, which makes a damped contact only first-order accurate
/// (LAMMPS' behaviour, `implicit_dt = 0`). With `implicit_dt = dt/2` the damping acts on the
/// end-of-step normal velocity instead (see [`normal_damping`]), which makes damped impacts
/// second order and vanishes with the relative normal velocity, so a contact at rest
/// carries exactly the Hertz force.
#[inline(always)]
pub fn hertz_normal<D: NormalDamping>(
    p: &ContactParams,
    g: &ContactGeometry,
    k: &Kinematics,
    vn_free: f64,
    history: &ContactHistory,
    implicit_dt: f64,
) -> NormalForce {
    let poly = (g.reff * g.delta).sqrt();
    let elastic = poly * p.kn * g.delta;
    let damping = normal_damping::<D>(p, g, poly, elastic, k, vn_free, history, implicit_dt);
    NormalForce { poly, elastic, total: (elastic + damping).max(p.normal_floor()) }
}

/// Hertz–Mindlin force of a touching contact, thesis eq. 2.4: the normal force `normal`
/// ([`hertz_normal`]) plus the tangential law `T` acting at the contact point, on a shear
/// history already turned into the contact's tangent plane ([`Tangential::turn`]).
///
/// `end` holds the end-of-step velocities predicted from the last step's accelerations
/// (`v + dt/2 a_prev`, for the energy tally). `shear_dt` is the time over which the shear
/// history grows (`dt`, or less for a contact that began inside the step, see
/// `edge::shear_time`). The caller finishes the contact with [`close_contact`] once any
/// edge correction is added. The two halves are apart so that the pair pass can take the
/// normal forces of several pairs before their tangential ones (module `pairs`).
#[inline(always)]
pub fn hertz_mindlin<T: Tangential, const ENERGY: bool>(
    p: &ContactParams,
    g: &ContactGeometry,
    k: &Kinematics,
    end: &Kinematics,
    normal: NormalForce,
    history: &mut ContactHistory,
    shear_dt: f64,
) -> ContactOutput {
    let n = g.normal;
    let NormalForce { poly, elastic, total: normal_force } = normal;
    let mut out =
        ContactOutput { force: n * normal_force, normal: normal_force, elastic, damping: normal_force - elastic, ..ContactOutput::default() };
    if T::ACTIVE {
        let (vc, vcn) = k.contact_velocity(g);
        let vt = vc - n * vcn;
        let ft = T::force(p, &mut history.shear, &n, &vt, poly, g.meff, normal_force, shear_dt);
        out.force += ft;
        if ENERGY {
            // All the work of the tangential force counts as dissipated: the Mindlin spring
            // on the accumulated shear has no potential (its stiffness follows the overlap),
            // so what it holds is returned, if at all, as negative dissipation. Verlet
            // applies this force over the half kicks on either side of the end of the step,
            // so its work is its power on the end-of-step velocity (predicted: second order).
            let (vc_end, _) = end.contact_velocity(g);
            out.dissipation = -ft.dot(&vc_end);
        }
        // r x F with r = -arm_i n for i, and +arm_j n with force -ft for j.
        let nxf = n.cross(&ft);
        out.torque_i = -nxf * g.arm_i;
        out.torque_j = -nxf * g.arm_j;
    }
    out
}

/// A touching contact's force from the start: its history turned by `T`, then
/// [`hertz_normal`] and [`hertz_mindlin`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn touching_contact<T: Tangential, D: NormalDamping, const ENERGY: bool>(
    p: &ContactParams,
    g: &ContactGeometry,
    k: &Kinematics,
    end: &Kinematics,
    vn_free: f64,
    history: &mut ContactHistory,
    shear_dt: f64,
    implicit_dt: f64,
) -> ContactOutput {
    T::turn(&mut history.shear, &g.normal);
    let normal = hertz_normal::<D>(p, g, k, vn_free, history, implicit_dt);
    hertz_mindlin::<T, ENERGY>(p, g, k, end, normal, history, shear_dt)
}

/// The normal damping force `-meff c u` (signed along the normal), `c` the damping rate of
/// `D` (`gamma_n sqrt(Reff delta)` for the thesis' law).
///
/// With `h = implicit_dt = 0`, `u` is the half-step normal velocity (LAMMPS). Otherwise `u`
/// is the end-of-step normal velocity `u_free + h (F_free - F_free,prev + F_d) / meff`:
/// `u_free` is predicted from the last step's accelerations of both bodies without the
/// normal damping forces: gravity, walls, every contact's elastic and tangential force,
/// this contact's own last damping-free force `F_free,prev` among them. The change of that
/// force since, and the damping `F_d` itself, are taken implicitly:
/// `F_d = -c (meff u_free + h (elastic - F_free,prev)) / (1 + c h)`, `c` at the current overlap.
/// At rest `u_free = 0` and nothing changes, so the damping vanishes; for a lone pair this
/// is the exact end-of-step damping of the contact. The damping of the neighbouring contacts
/// is left out of the prediction: it would feed each contact's damping into the next
/// step's damping of its neighbours, a lagged iteration that diverged in dense packs at a
/// third of the damping that runs now (measured: gamma_n = 3e8 against 6e8 at the thesis'
/// step); it is small wherever the grains move slowly. A lone contact is then stable for
/// any `gamma_n dt`; a grain with `Z` contacts, each solved alone, is over-corrected once
/// `Z a / (1 + a) > 2`, `a = c h`, the dense-pack limit of `species::stable_time_step`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn normal_damping<D: NormalDamping>(
    p: &ContactParams,
    g: &ContactGeometry,
    poly: f64,
    elastic: f64,
    k: &Kinematics,
    vn_free: f64,
    history: &ContactHistory,
    h: f64,
) -> f64 {
    let rate = D::rate(p, poly, g.meff);
    if h == 0.0 {
        return -g.meff * rate * (k.v_i - k.v_j).dot(&g.normal);
    }
    let previous_free = history.normal_force - history.damping;
    -rate * (g.meff * vn_free + h * (elastic - previous_free)) / (1.0 + rate * h)
}

/// Finish a contact once its normal force is final (edge correction added): with
/// `ENERGY`, add the power of the non-elastic part of the normal force on the end-of-step
/// normal velocity to the dissipation; remember the normal force for the next step.
#[inline(always)]
pub fn close_contact<const ENERGY: bool>(
    out: &mut ContactOutput,
    history: &mut ContactHistory,
    end: &Kinematics,
    normal: &Vec3,
    meff: f64,
    dt: f64,
) {
    if ENERGY {
        let vn_end = (end.v_i - end.v_j).dot(normal) + 0.5 * dt * (out.normal - history.normal_force) / meff;
        out.dissipation -= (out.normal - out.elastic) * vn_end;
    }
    (history.normal_force, history.damping) = (out.normal, out.damping);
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
    use crate::contact::{MindlinHistory, NoFriction, ThesisDamping};
    use crate::species::STEEL_STEEL;

    fn geometry(delta: f64) -> ContactGeometry {
        ContactGeometry { normal: Vec3::x(), delta, reff: 1e-3, meff: 1.34e-4, arm_i: 2e-3 - delta / 2.0, arm_j: 2e-3 - delta / 2.0 }
    }

    #[test]
    fn static_normal_force_is_hertz() {
        let k = Kinematics { v_i: Vec3::zeros(), omega_i: Vec3::zeros(), v_j: Vec3::zeros(), omega_j: Vec3::zeros() };
        let delta = 1e-5;
        let out = touching_contact::<NoFriction, ThesisDamping, false>(&STEEL_STEEL, &geometry(delta), &k, &k, 0.0, &mut ContactHistory::default(), 1e-5, 0.0);
        let expected = 153e6 * (1e-3f64).sqrt() * delta.powf(1.5);
        assert!((out.force.x - expected).abs() < 1e-12 * expected);
    }

    #[test]
    fn approaching_grains_feel_extra_repulsion() {
        let k = Kinematics { v_i: Vec3::new(-1.0, 0.0, 0.0), omega_i: Vec3::zeros(), v_j: Vec3::zeros(), omega_j: Vec3::zeros() };
        let g = geometry(1e-5);
        let out = touching_contact::<NoFriction, ThesisDamping, false>(&STEEL_STEEL, &g, &k, &k, 0.0, &mut ContactHistory::default(), 1e-5, 0.0);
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
        let mut history = ContactHistory::default();
        let out = touching_contact::<MindlinHistory, ThesisDamping, false>(&STEEL_STEEL, &g, &k, &k, 0.0, &mut history, 1e-5, 0.0);
        let dist = 4e-3 - delta;
        let r_ij = g.normal * dist;
        let total = r_ij.cross(&out.force) + out.torque_i + out.torque_j;
        assert!(total.norm() < 1e-15 * out.force.norm().max(1.0), "{total:?}");
    }
}

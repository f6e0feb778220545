//! Tangential sub-models. `NoFriction` is zero-sized and makes the compiler drop all
//! tangential and torque work for frictionless scenes.

use crate::species::ContactParams;
use crate::state::Vec3;

/// A tangential contact law. `ACTIVE = false` removes the tangential part at compile time.
pub trait Tangential: Copy + Send + Sync + 'static {
    const ACTIVE: bool;

    /// Tangential force on body i. `shear` is the contact's accumulated shear
    /// displacement, `vt` the tangential relative velocity of the contact point,
    /// `poly = sqrt(Reff delta)`, `normal_force` the signed normal force magnitude.
    fn force(
        params: &ContactParams,
        shear: &mut Vec3,
        normal: &Vec3,
        vt: &Vec3,
        poly: f64,
        meff: f64,
        normal_force: f64,
        dt: f64,
    ) -> Vec3;

    /// Turn the shear history into the tangent plane of the contact's current normal, before
    /// [`Tangential::force`] (nothing for the laws that project it there themselves).
    #[inline(always)]
    fn turn(_shear: &mut Vec3, _normal: &Vec3) {}
}

/// No tangential interaction (frictionless contacts, the quasi-2D side walls).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFriction;

impl Tangential for NoFriction {
    const ACTIVE: bool = false;

    #[inline(always)]
    fn force(_: &ContactParams, _: &mut Vec3, _: &Vec3, _: &Vec3, _: f64, _: f64, _: f64, _: f64) -> Vec3 {
        Vec3::zeros()
    }
}

/// Mindlin spring with history and Coulomb cap, as in LAMMPS `gran/hertz/history`
/// (thesis eq. 2.4b–c in its LAMMPS form):
/// `F_t = -sqrt(Reff delta) (kt s + meff gamma_t v_t)`, capped at `mu |F_n|`; when the
/// cap acts the spring is reset so that spring + damping equal the capped force.
///
/// The shear displacement `s` is first turned into the current tangent plane keeping
/// its length ([`Tangential::turn`]; LAMMPS' legacy style only projects it, which shortens
/// it by a second-order amount as the contact rolls), then incremented by `v_t dt`.
#[derive(Debug, Clone, Copy, Default)]
pub struct MindlinHistory;

impl Tangential for MindlinHistory {
    const ACTIVE: bool = true;

    #[inline(always)]
    fn turn(shear: &mut Vec3, normal: &Vec3) {
        rotate_into_tangent_plane(shear, normal);
    }

    #[inline(always)]
    fn force(
        p: &ContactParams,
        shear: &mut Vec3,
        _normal: &Vec3,
        vt: &Vec3,
        poly: f64,
        meff: f64,
        normal_force: f64,
        dt: f64,
    ) -> Vec3 {
        *shear += vt * dt;
        coulomb_cap(p, shear, vt, poly, meff, normal_force, 1.0)
    }
}

/// The same Mindlin law with LAMMPS' legacy history update: the increment `v_t dt` is
/// added first and the normal component is then projected out (shortening the history a
/// little as the contact rolls). Selected for side-by-side runs with LAMMPS, with its
/// Coulomb branch too: a contact whose history is exactly zero when the cap acts gets no
/// tangential force at all (LAMMPS leaves the history alone during its set-up, so every
/// contact present then, whose damping exceeds the cap, starts with zero tangential force).
/// That is LAMMPS' behaviour, not physics: granrust's own law caps the force.
///
/// `WALL` gives LAMMPS' `fix wall/gran hertz/history` (its granular-model framework, 2023
/// on): a capped contact's history is reset dividing by `kt` alone where the force used
/// `kt sqrt(Reff delta)`, which leaves the reset spring `sqrt(Reff delta)` times the one
/// that gives the capped force. Reproduced for side-by-side runs, as LAMMPS' behaviour.
#[derive(Debug, Clone, Copy, Default)]
pub struct MindlinLegacy<const WALL: bool>;

/// LAMMPS' `gran/hertz/history` pair rule.
pub type MindlinProjected = MindlinLegacy<false>;
/// LAMMPS' `fix wall/gran hertz/history` wall rule.
pub type MindlinWallLegacy = MindlinLegacy<true>;

impl<const WALL: bool> Tangential for MindlinLegacy<WALL> {
    const ACTIVE: bool = true;

    #[inline(always)]
    fn force(
        p: &ContactParams,
        shear: &mut Vec3,
        normal: &Vec3,
        vt: &Vec3,
        poly: f64,
        meff: f64,
        normal_force: f64,
        dt: f64,
    ) -> Vec3 {
        legacy_force::<WALL>(p, shear, normal, vt, poly, meff, normal_force, dt)
    }
}

/// The legacy update of [`MindlinLegacy`]; `WALL` selects the wall's reset.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn legacy_force<const WALL: bool>(
    p: &ContactParams,
    shear: &mut Vec3,
    normal: &Vec3,
    vt: &Vec3,
    poly: f64,
    meff: f64,
    normal_force: f64,
    dt: f64,
) -> Vec3 {
    *shear += vt * dt;
    let unset = *shear == Vec3::zeros();
    *shear -= normal * shear.dot(normal);
    if unset {
        // Damping alone: within the cap it acts, beyond it LAMMPS drops the force.
        let ft = -vt * (meff * p.gamma_t * poly);
        return if ft.norm_squared() > (p.mu * normal_force).powi(2) { Vec3::zeros() } else { ft };
    }
    coulomb_cap(p, shear, vt, poly, meff, normal_force, if WALL { poly } else { 1.0 })
}

/// Spring + damping force, capped at `mu |F_n|` with the spring reset to the capped force
/// (times `reset_scale`: 1 but for LAMMPS' walls, see [`MindlinLegacy`]).
#[inline(always)]
fn coulomb_cap(p: &ContactParams, shear: &mut Vec3, vt: &Vec3, poly: f64, meff: f64, normal_force: f64, reset_scale: f64) -> Vec3 {
    let damping = vt * (meff * p.gamma_t);
    let mut ft = -(*shear * p.kt + damping) * poly;
    let cap = p.mu * normal_force.abs();
    let ft2 = ft.norm_squared();
    if ft2 > cap * cap {
        ft *= cap / ft2.sqrt();
        *shear = if p.kt > 0.0 { -(ft / poly + damping) * (reset_scale / p.kt) } else { Vec3::zeros() };
    }
    ft
}

/// Remove the normal component of `s` and restore its length.
#[inline(always)]
fn rotate_into_tangent_plane(s: &mut Vec3, n: &Vec3) {
    let sn = s.dot(n);
    if sn != 0.0 {
        let before = s.norm_squared();
        *s -= n * sn;
        let after = s.norm_squared();
        if after > 0.0 {
            *s *= (before / after).sqrt();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ContactParams {
        ContactParams { kn: 1e6, kt: 2e6, gamma_n: 0.0, gamma_t: 0.0, mu: 0.5, alpha_n: 0.0, clip_attraction: false }
    }

    #[test]
    fn spring_below_cap_is_linear_in_displacement() {
        let n = Vec3::z();
        let mut s = Vec3::new(1e-6, 0.0, 0.0);
        let f = MindlinHistory::force(&params(), &mut s, &n, &Vec3::zeros(), 1e-3, 1e-4, 10.0, 1e-5);
        assert!((f - Vec3::new(-2e6 * 1e-6 * 1e-3, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn cap_limits_force_and_resets_spring() {
        let n = Vec3::z();
        let mut s = Vec3::new(1.0, 0.0, 0.0);
        let f = MindlinHistory::force(&params(), &mut s, &n, &Vec3::zeros(), 1e-3, 1e-4, 10.0, 1e-5);
        assert!((f.norm() - 5.0).abs() < 1e-12);
        // The reset spring alone now produces exactly the capped force.
        assert!((s.x * 2e6 * 1e-3 - 5.0).abs() < 1e-9);
    }

    #[test]
    fn history_turns_with_the_contact_and_keeps_its_length() {
        let mut s = Vec3::new(1.0, 0.0, 0.5);
        rotate_into_tangent_plane(&mut s, &Vec3::z());
        assert!(s.z.abs() < 1e-15);
        assert!((s.norm() - 1.25f64.sqrt()).abs() < 1e-15);
    }
}

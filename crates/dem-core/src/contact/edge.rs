//! Contacts that begin or end inside a time step.
//!
//! Velocity Verlet changes the momentum of a contact by `dt * sum_k F(t_k)`: the trapezoid
//! rule on the step grid. That rule is second order for smooth forces, but a Hertz contact
//! switches on and off with a singular time dependence: after onset at `t0`, with approach
//! speed `u`, `delta = u (t - t0)`, so the damping `meff gamma_n sqrt(Reff delta) u` grows
//! like `(t - t0)^(1/2)` and the elastic force like `(t - t0)^(3/2)`. For such a term
//! `A (t - t0)^p` whose first grid point lies `sigma dt` after the onset, the trapezoid sum
//! exceeds the integral by `A dt^(p+1) zeta(-p, sigma)` (Hurwitz zeta; Navot's extension of
//! Euler–Maclaurin), an error of order `dt^(3/2)` whose sign and size follow the phase
//! `sigma` of the onset on the grid. It dominates the restitution error of damped impacts
//! and makes it erratic in dt. The same holds, mirrored, at the release.
//!
//! The correction removes that term: at the first grid point inside a contact, and at the
//! first one after it, the normal force gets `-A dt^p zeta(-p, sigma)` (an impulse of
//! `-A dt^(p+1) zeta(-p, sigma)` over the two half kicks). The onset phase needs no
//! history: Verlet moves the bodies on straight lines within a step with the half-step
//! velocities the force pass sees, so `sigma = delta / (u dt)` on entry and
//! `1 + delta / (u dt)` (delta <= 0) after release. The correction acts along the normal,
//! so momentum and angular momentum are conserved as by the contact itself.
//!
//! The tangential spring of a contact that began inside the step grows only over the part
//! of the step it existed ([`shear_time`]). The tangential force's own `sqrt(delta)` onset
//! is not corrected (an order-`dt^(3/2)` term, smaller than the normal one for the
//! tables' `gamma_t`).
//!
//! LAMMPS' Tsuji damping (module `damping`) grows as `delta^(1/4) u`, a `(t - t0)^(1/4)`
//! onset: its term `A dt^(1/4) zeta(-1/4, sigma)` is removed the same way.
//!
//! Not corrected either: a damped contact whose normal force turns attractive before the
//! release (`clip_attraction` off, LAMMPS' rule) takes the Coulomb cap `mu |F_n|` through
//! zero, and a stuck spring is reset there to a value set by where the grid points fall:
//! a first-order error of the tangential impulse of contacts that stick. Measured on a
//! steel sphere hitting the appendix-A wall at 1 m/s, 10 degrees from the normal: the
//! rebound spin is off by 4.8e-3 of `v_t` at t_ray/50, halving with dt; with
//! `clip_attraction` 15 to 25 times less.

use super::damping::NormalDamping;
use super::ContactOutput;
use crate::species::ContactParams;
use crate::state::Vec3;

/// Add the edge correction of a contact with unit normal `normal` (from j to i) to `out`
/// (its work is counted with the rest of the normal force by `close_contact`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn add_edge<D: NormalDamping>(out: &mut ContactOutput, p: &ContactParams, reff: f64, meff: f64, normal: &Vec3, edge: Edge) {
    let correction = edge_force::<D>(p, reff, meff, edge);
    out.force += normal * correction;
    out.normal += correction;
}

/// A contact seen at a grid point: signed overlap `delta` (negative: apart), normal
/// velocity `vn = (v_i - v_j) . n` (negative: approaching), whether it was touching at the
/// last grid point, and the time step.
#[derive(Debug, Clone, Copy)]
pub struct Edge {
    pub delta: f64,
    pub vn: f64,
    pub touched: bool,
    pub dt: f64,
}

/// Where the contact's edge lies on the step grid: `(sigma, damping sign)` with `sigma`
/// in (0, 1] the distance in steps from the onset to this grid point (entry: touching
/// now, not at the last grid point) or from the last grid point in contact to the release
/// (exit: touching then, not now), and the sign of the damping force near the edge; `None`
/// inside or away from a contact. A contact that lasts, however light, has no edge: only
/// its history tells it from one that just began with an overlap below `|vn| dt`.
#[inline(always)]
fn edge_phase(e: Edge) -> Option<(f64, f64)> {
    // The history and the overlap's sign are tested first: they are the same from step to
    // step for a lasting contact (touched, overlapping), which then takes no branch on the
    // sign of its normal velocity, a coin toss for grains at rest.
    let travel = e.vn.abs() * e.dt;
    if e.touched {
        (e.delta <= 0.0 && e.vn > 0.0 && e.delta > -travel).then(|| (1.0 + e.delta / travel, -1.0))
    } else {
        (e.delta > 0.0 && e.vn < 0.0 && e.delta <= travel).then(|| (e.delta / travel, 1.0))
    }
}

/// How long the contact has existed within the last step: `dt`, or `sigma dt` for one that
/// began during it. The tangential spring grows over that time only (counting the whole
/// step would stretch it by `(1 - sigma) v_t dt` for the rest of the contact, a first-order
/// error in the tangential impulse).
#[inline(always)]
pub fn shear_time(edge: Edge) -> f64 {
    match edge_phase(edge) {
        Some((sigma, _)) if edge.delta > 0.0 => sigma * edge.dt,
        _ => edge.dt,
    }
}

/// Normal-force correction for a contact at this grid point (0 if it neither began nor
/// ended during the last step).
///
/// With `clip_attraction` the force vanishes before the contact opens (the damping
/// outweighs the spring near the release), so the release is smooth and left alone.
/// `D` adds the Tsuji damping's `(t - t0)^(1/4)` term when it can be present.
#[inline]
pub fn edge_force<D: NormalDamping>(p: &ContactParams, reff: f64, meff: f64, edge: Edge) -> f64 {
    let Some((sigma, damping)) = edge_phase(edge) else {
        return 0.0;
    };
    let (vn, dt) = (edge.vn, edge.dt);
    if damping < 0.0 && p.clip_attraction {
        return 0.0;
    }
    let u = vn.abs();
    let scale = reff.sqrt() * u * u.sqrt();
    let root_dt = dt.sqrt();
    let (zeta_half, zeta_three_halves) = hurwitz_zeta_pair(sigma);
    let thesis = -scale * (damping * meff * p.gamma_n * root_dt * zeta_half + p.kn * dt * root_dt * zeta_three_halves);
    if D::TSUJI && p.has_tsuji() {
        // The Tsuji force alpha_n sqrt(meff kn) (Reff delta)^(1/4) u, delta = u (t - t0):
        // A (t - t0)^(1/4) with A dt^(1/4) = alpha_n sqrt(meff kn) (Reff u dt)^(1/4) u.
        let quarter = (reff * u * dt).sqrt().sqrt();
        return thesis - damping * p.alpha_n * (meff * p.kn).sqrt() * quarter * u * hurwitz_zeta_quarter(sigma);
    }
    thesis
}

/// Terms summed directly before Euler–Maclaurin takes over the tail.
const HEAD: usize = 12;

/// `(zeta(-1/2, a), zeta(-3/2, a))`, the Hurwitz zeta function `zeta(s, a) = sum_k (k + a)^(-s)`
/// (analytically continued) at the two orders the edge needs, for `a` in (0, 1]: twelve terms
/// summed, then Euler–Maclaurin on the tail with five Bernoulli terms (absolute error below
/// 1e-12). Half-integer powers are square roots times integer powers: no `powf` on the
/// contact path.
fn hurwitz_zeta_pair(a: f64) -> (f64, f64) {
    let (mut half, mut three_halves) = (0.0, 0.0);
    for k in 0..HEAD {
        let x = k as f64 + a;
        let root = x.sqrt();
        half += root;
        three_halves += x * root;
    }
    let x = a + HEAD as f64;
    let root = x.sqrt();
    // x^e for a half-integer e.
    let power_of = |e: f64| root * x.powi((e - 0.5).round() as i32);
    (half + zeta_tail(-0.5, x, power_of), three_halves + zeta_tail(-1.5, x, power_of))
}

/// `zeta(-1/4, a)` for `a` in (0, 1], the Tsuji damping's edge term, as
/// [`hurwitz_zeta_pair`] (quarter powers are square roots of square roots).
fn hurwitz_zeta_quarter(a: f64) -> f64 {
    let quarter: f64 = (0..HEAD).map(|k| (k as f64 + a).sqrt().sqrt()).sum();
    let x = a + HEAD as f64;
    let root_of_root = x.sqrt().sqrt();
    // x^e for e a multiple of 1/4.
    let power_of = |e: f64| root_of_root.powi((4.0 * e).round() as i32);
    quarter + zeta_tail(-0.25, x, power_of)
}

/// Euler–Maclaurin tail `sum_{k >= 0} (x + k)^(-s)`, with `power_of(e) = x^e` for the
/// exponents `1 - s - 2j` the expansion needs (exact powers for the orders used).
fn zeta_tail(s: f64, x: f64, power_of: impl Fn(f64) -> f64) -> f64 {
    // B_2j / (2j)! for j = 1..5.
    const BERNOULLI: [f64; 5] = [1.0 / 12.0, -1.0 / 720.0, 1.0 / 30240.0, -1.0 / 1209600.0, 1.0 / 47900160.0];
    let mut sum = power_of(1.0 - s) / (s - 1.0) + 0.5 * power_of(-s);
    // Rising factorial s (s+1) ... (s+2j-2), times x^(-s-2j+1).
    let mut rising = s;
    let mut power = power_of(-s - 1.0);
    for (j, b) in BERNOULLI.iter().enumerate() {
        sum += b * rising * power;
        let m = 2.0 * (j as f64 + 1.0);
        rising *= (s + m - 1.0) * (s + m);
        power /= x * x;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ThesisDamping, TsujiDamping};

    // Riemann zeta at -1/2 and -3/2 (zeta(s, 1) = zeta(s)).
    const ZETA_M_HALF: f64 = -0.207_886_224_977_354_6;
    const ZETA_M_THREE_HALVES: f64 = -0.025_485_201_889_833_03;

    #[test]
    fn hurwitz_zeta_matches_known_values() {
        let (half, three_halves) = hurwitz_zeta_pair(1.0);
        assert!((half - ZETA_M_HALF).abs() < 1e-13);
        assert!((three_halves - ZETA_M_THREE_HALVES).abs() < 1e-13);
        // zeta(s, 1/2) = (2^s - 1) zeta(s).
        let (half, three_halves) = hurwitz_zeta_pair(0.5);
        assert!((half - (2f64.powf(-0.5) - 1.0) * ZETA_M_HALF).abs() < 1e-13);
        assert!((three_halves - (2f64.powf(-1.5) - 1.0) * ZETA_M_THREE_HALVES).abs() < 1e-13);
        // zeta(s, a) = a^(-s) + zeta(s, a + 1) (beyond the range used, a check of the tail),
        // and zeta(s, 0+) = zeta(s, 1).
        for a in [0.1f64, 0.37, 0.9] {
            let (half, three_halves) = hurwitz_zeta_pair(a);
            let (half_1, three_halves_1) = hurwitz_zeta_pair(a + 1.0);
            assert!((half - a.powf(0.5) - half_1).abs() < 1e-12);
            assert!((three_halves - a.powf(1.5) - three_halves_1).abs() < 1e-12);
        }
        assert!((hurwitz_zeta_pair(1e-12).0 - ZETA_M_HALF).abs() < 1e-6);
    }

    /// What the Hurwitz-zeta term leaves of the trapezoid error of `f = (t - t0)^p` on a grid
    /// of phase `sigma`: `sum_k dt f(t_k)` against the exact integral up to a far grid point
    /// (where the trapezoid end weight is 1/2), less the predicted `dt^(p+1) zeta(-p, sigma)`
    /// and the smooth end's `(dt^2 / 12) f'(t)` term.
    fn unexplained_trapezoid_error(p: f64, zeta: fn(f64) -> f64, sigma: f64) -> f64 {
        let (dt, n) = (1e-3, 4000);
        let nodes: Vec<f64> = (0..=n).map(|k| (k as f64 + sigma) * dt).collect();
        let last = *nodes.last().unwrap();
        let sum: f64 = nodes.iter().map(|t| t.powf(p) * dt).sum::<f64>() - 0.5 * dt * last.powf(p);
        let exact = last.powf(p + 1.0) / (p + 1.0);
        let predicted = dt.powf(p + 1.0) * zeta(sigma);
        let remainder = dt * dt / 12.0 * p * last.powf(p - 1.0);
        println!("p {p}, sigma {sigma}: trapezoid error {:.3e}, predicted {predicted:.3e}", sum - exact);
        sum - exact - predicted - remainder
    }

    #[test]
    fn trapezoid_error_of_a_square_root_onset_is_removed() {
        for sigma in [0.05, 0.3, 0.77, 1.0] {
            let left = unexplained_trapezoid_error(0.5, |s| hurwitz_zeta_pair(s).0, sigma);
            assert!(left.abs() < 1e-13, "sigma {sigma}: left {left:e}");
        }
    }

    /// Riemann zeta at -1/4, from the functional equation and zeta(5/4) (scipy).
    const ZETA_M_QUARTER: f64 = -0.320_451_264_228_577_17;

    #[test]
    fn quarter_order_zeta_matches_known_values() {
        assert!((hurwitz_zeta_quarter(1.0) - ZETA_M_QUARTER).abs() < 1e-13);
        assert!((hurwitz_zeta_quarter(0.5) - (2f64.powf(-0.25) - 1.0) * ZETA_M_QUARTER).abs() < 1e-13);
        for a in [0.1f64, 0.37, 0.9] {
            assert!((hurwitz_zeta_quarter(a) - a.powf(0.25) - hurwitz_zeta_quarter(a + 1.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn trapezoid_error_of_a_quarter_power_onset_is_removed() {
        for sigma in [0.05, 0.3, 0.77, 1.0] {
            let left = unexplained_trapezoid_error(0.25, hurwitz_zeta_quarter, sigma);
            assert!(left.abs() < 1e-13, "sigma {sigma}: left {left:e}");
        }
    }

    #[test]
    fn tsuji_term_adds_its_own_edge() {
        // A pure Tsuji contact entering at phase sigma: the damping part of the correction
        // is -A dt^(1/4) zeta(-1/4, sigma), the elastic part that of the thesis' law.
        let p = ContactParams { kn: 6.17e7, kt: 0.0, gamma_n: 0.0, gamma_t: 0.0, mu: 0.0, alpha_n: 0.7, clip_attraction: false };
        let (reff, meff, dt, u): (f64, f64, f64, f64) = (2e-3, 2.7e-4, 1e-6, 1.0);
        let edge = Edge { delta: 0.3 * u * dt, vn: -u, touched: false, dt };
        let amplitude = p.alpha_n * (meff * p.kn).sqrt() * reff.powf(0.25) * u.powf(1.25);
        let expected = -amplitude * dt.powf(0.25) * hurwitz_zeta_quarter(0.3);
        let got = edge_force::<TsujiDamping>(&p, reff, meff, edge) - edge_force::<ThesisDamping>(&p, reff, meff, edge);
        assert!((got / expected - 1.0).abs() < 1e-12, "{got} vs {expected}");
    }

    #[test]
    fn no_correction_inside_or_away_from_a_contact() {
        let p = ContactParams { kn: 6.17e7, kt: 0.0, gamma_n: 1.2e7, gamma_t: 0.0, mu: 0.0, alpha_n: 0.0, clip_attraction: false };
        let (dt, vn) = (1e-6, -1.0);
        let at = |delta: f64, vn: f64, touched: bool| Edge { delta, vn, touched, dt };
        assert_eq!(edge_force::<ThesisDamping>(&p, 2e-3, 2.7e-4, at(1.5e-6, vn, false)), 0.0); // deeper than one step's travel
        assert_eq!(edge_force::<ThesisDamping>(&p, 2e-3, 2.7e-4, at(0.5e-6, vn, true)), 0.0); // a light contact that lasts
        assert_eq!(edge_force::<ThesisDamping>(&p, 2e-3, 2.7e-4, at(-1e-7, vn, false)), 0.0); // approaching, apart
        assert_ne!(edge_force::<ThesisDamping>(&p, 2e-3, 2.7e-4, at(0.5e-6, vn, false)), 0.0); // entered this step
        assert_ne!(edge_force::<ThesisDamping>(&p, 2e-3, 2.7e-4, at(-0.5e-6, -vn, true)), 0.0); // left this step
        assert_eq!(edge_force::<ThesisDamping>(&p, 2e-3, 2.7e-4, at(-0.5e-6, -vn, false)), 0.0); // was not touching
        let clipped = ContactParams { clip_attraction: true, ..p };
        assert_eq!(edge_force::<ThesisDamping>(&clipped, 2e-3, 2.7e-4, at(-0.5e-6, -vn, true)), 0.0);
    }
}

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
//! Not corrected either: a damped contact whose normal force turns attractive before the
//! release (`clip_attraction` off, LAMMPS' rule) takes the Coulomb cap `mu |F_n|` through
//! zero, and a stuck spring is reset there to a value set by where the grid points fall:
//! a first-order error of the tangential impulse of contacts that stick. Measured on a
//! steel sphere hitting the appendix-A wall at 1 m/s, 10 degrees from the normal: the
//! rebound spin is off by 4.8e-3 of `v_t` at t_ray/50, halving with dt; with
//! `clip_attraction` 15 to 25 times less.

use super::ContactOutput;
use crate::species::ContactParams;
use crate::state::Vec3;

/// Add the edge correction of a contact with unit normal `normal` (from j to i) to `out`
/// (its work is counted with the rest of the normal force by `close_contact`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn add_edge(out: &mut ContactOutput, p: &ContactParams, reff: f64, meff: f64, normal: &Vec3, edge: Edge) {
    let correction = edge_force(p, reff, meff, edge);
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
    let travel = e.vn.abs() * e.dt;
    if !e.touched && e.vn < 0.0 && e.delta > 0.0 && e.delta <= travel {
        Some((e.delta / travel, 1.0))
    } else if e.touched && e.vn > 0.0 && e.delta <= 0.0 && e.delta > -travel {
        Some((1.0 + e.delta / travel, -1.0))
    } else {
        None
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
#[inline]
pub fn edge_force(p: &ContactParams, reff: f64, meff: f64, edge: Edge) -> f64 {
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
    -scale * (damping * meff * p.gamma_n * root_dt * zeta_half + p.kn * dt * root_dt * zeta_three_halves)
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
    (half + zeta_tail(-0.5, x, root), three_halves + zeta_tail(-1.5, x, root))
}

/// Euler–Maclaurin tail `sum_{k >= 0} (x + k)^(-s)` of a half-integer order `s`, with
/// `root = sqrt(x)`.
fn zeta_tail(s: f64, x: f64, root: f64) -> f64 {
    // B_2j / (2j)! for j = 1..5.
    const BERNOULLI: [f64; 5] = [1.0 / 12.0, -1.0 / 720.0, 1.0 / 30240.0, -1.0 / 1209600.0, 1.0 / 47900160.0];
    // x^e for a half-integer e.
    let power_of = |e: f64| root * x.powi((e - 0.5).round() as i32);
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

    #[test]
    fn trapezoid_error_of_a_square_root_onset_is_removed() {
        // sum_k dt f(t_k) for f = sqrt(t - t0) on a grid with phase sigma, against the
        // exact integral up to a far grid point (where the trapezoid end weight is 1/2).
        let dt = 1e-3;
        for sigma in [0.05, 0.3, 0.77, 1.0] {
            let n = 4000;
            let nodes: Vec<f64> = (0..=n).map(|k| (k as f64 + sigma) * dt).collect();
            let last = *nodes.last().unwrap();
            let sum: f64 = nodes.iter().map(|t| t.sqrt() * dt).sum::<f64>() - 0.5 * dt * last.sqrt();
            let exact = 2.0 / 3.0 * last.powf(1.5);
            let predicted = dt.powf(1.5) * hurwitz_zeta_pair(sigma).0;
            // What remains is the smooth end's (dt^2 / 12) f'(t) term.
            let remainder = dt * dt / 12.0 * 0.5 / last.sqrt();
            let left = sum - exact - predicted - remainder;
            println!("sigma {sigma}: trapezoid error {:.3e}, predicted {predicted:.3e}, left {left:.1e}", sum - exact);
            assert!(left.abs() < 1e-13, "sigma {sigma}");
        }
    }

    #[test]
    fn no_correction_inside_or_away_from_a_contact() {
        let p = ContactParams { kn: 6.17e7, kt: 0.0, gamma_n: 1.2e7, gamma_t: 0.0, mu: 0.0, clip_attraction: false };
        let (dt, vn) = (1e-6, -1.0);
        let at = |delta: f64, vn: f64, touched: bool| Edge { delta, vn, touched, dt };
        assert_eq!(edge_force(&p, 2e-3, 2.7e-4, at(1.5e-6, vn, false)), 0.0); // deeper than one step's travel
        assert_eq!(edge_force(&p, 2e-3, 2.7e-4, at(0.5e-6, vn, true)), 0.0); // a light contact that lasts
        assert_eq!(edge_force(&p, 2e-3, 2.7e-4, at(-1e-7, vn, false)), 0.0); // approaching, apart
        assert_ne!(edge_force(&p, 2e-3, 2.7e-4, at(0.5e-6, vn, false)), 0.0); // entered this step
        assert_ne!(edge_force(&p, 2e-3, 2.7e-4, at(-0.5e-6, -vn, true)), 0.0); // left this step
        assert_eq!(edge_force(&p, 2e-3, 2.7e-4, at(-0.5e-6, -vn, false)), 0.0); // was not touching
        let clipped = ContactParams { clip_attraction: true, ..p };
        assert_eq!(edge_force(&clipped, 2e-3, 2.7e-4, at(-0.5e-6, -vn, true)), 0.0);
    }
}

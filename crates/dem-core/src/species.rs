//! Contact parameters per pair of species and per wall, material relations
//! (thesis eq. 2.5 and 2.6) and the stability bound of a contact.

use crate::error::{require_non_negative, require_positive, Result};

/// Hertz–Mindlin parameters of one kind of contact, in the convention of LAMMPS
/// `gran/hertz/history` (thesis eq. 2.4): `kn`, `kt` in Pa, `gamma_n`, `gamma_t` in (s m)^-1.
///
/// The normal damping is the thesis' law `meff gamma_n sqrt(Reff delta) v_n`, plus, with
/// `alpha_n > 0`, LAMMPS' `damping tsuji` `alpha_n sqrt(meff k_n(delta)) v_n` (dimensionless
/// `alpha_n`; see `contact::damping`), whose restitution does not depend on the impact speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    pub kn: f64,
    pub kt: f64,
    pub gamma_n: f64,
    pub gamma_t: f64,
    pub mu: f64,
    pub alpha_n: f64,
    /// Clip the normal force at zero (no attraction from damping at the end of a
    /// contact). Off by default, as in LAMMPS' legacy styles (SEED-NOTES item 1).
    pub clip_attraction: bool,
}

/// The thesis' table A.1 contacts of the steel grain (d = 4 mm) with another and with the
/// container, for the kernel's unit tests.
#[cfg(test)]
pub(crate) const STEEL_STEEL: ContactParams =
    ContactParams { kn: 153e6, kt: 190e6, gamma_n: 3.1e4, gamma_t: 9.3e3, mu: 0.5, alpha_n: 0.0, clip_attraction: false };
#[cfg(test)]
pub(crate) const STEEL_WALL: ContactParams =
    ContactParams { kn: 617e5, kt: 725e5, gamma_n: 1.2e7, gamma_t: 1.0e5, mu: 0.5, alpha_n: 0.0, clip_attraction: false };

impl ContactParams {
    /// Parameters with the tangential part switched off.
    pub fn frictionless(kn: f64, gamma_n: f64) -> Self {
        Self { kn, kt: 0.0, gamma_n, gamma_t: 0.0, mu: 0.0, alpha_n: 0.0, clip_attraction: false }
    }

    /// Whether the contact has LAMMPS' `damping tsuji` term.
    pub fn has_tsuji(&self) -> bool {
        self.alpha_n > 0.0
    }

    /// Rate `c` (1/s) of the normal damping force `-meff c v_n` at `poly = sqrt(Reff delta)`:
    /// `gamma_n poly + alpha_n sqrt(kn poly / meff)` (the thesis' law plus the Tsuji term; a
    /// contact without the latter gets exactly `gamma_n poly`).
    #[inline(always)]
    pub fn damping_rate(&self, poly: f64, meff: f64) -> f64 {
        self.gamma_n * poly + self.alpha_n * (self.kn * poly / meff).sqrt()
    }

    /// Whether any tangential work is needed for this contact.
    pub fn has_friction(&self) -> bool {
        self.mu > 0.0 && (self.kt > 0.0 || self.gamma_t > 0.0)
    }

    /// Validate ranges; `name` prefixes the error (e.g. `contact[steel,steel]`).
    pub fn validate(&self, name: &str) -> Result<()> {
        require_positive(format!("{name}.kn"), self.kn)?;
        require_non_negative(format!("{name}.kt"), self.kt)?;
        require_non_negative(format!("{name}.gamma_n"), self.gamma_n)?;
        require_non_negative(format!("{name}.gamma_t"), self.gamma_t)?;
        require_non_negative(format!("{name}.mu"), self.mu)?;
        require_non_negative(format!("{name}.alpha_n"), self.alpha_n)
    }

    /// Lower bound of the normal force magnitude factor: 0 when clipping, -inf otherwise.
    /// Applied as `max`, so clipping costs no branch in the kernel.
    #[inline]
    pub fn normal_floor(&self) -> f64 {
        if self.clip_attraction { 0.0 } else { f64::NEG_INFINITY }
    }
}

/// Elastic material constants of one species (or wall material).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus, Pa.
    pub young: f64,
    /// Poisson ratio.
    pub poisson: f64,
}

impl Material {
    /// Shear modulus G = Y / (2 (1 + nu)).
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }
}

/// Hertz–Mindlin stiffnesses from the materials of the two bodies in contact, thesis eq. 2.5:
/// `kn = 4/3 [(1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j]^-1`, `kt = 8 [(2-nu_i)/G_i + (2-nu_j)/G_j]^-1`.
pub fn stiffness_from_materials(a: &Material, b: &Material) -> (f64, f64) {
    let kn = 4.0 / 3.0 / ((1.0 - a.poisson.powi(2)) / a.young + (1.0 - b.poisson.powi(2)) / b.young);
    let kt = 8.0 / ((2.0 - a.poisson) / a.shear_modulus() + (2.0 - b.poisson) / b.shear_modulus());
    (kn, kt)
}

/// Rayleigh time, thesis eq. 2.6: `pi R_min sqrt(2 (1 + nu) rho / Y) / (0.163 nu + 0.8766)`.
/// For the softened steel of appendix A (Y = 210 MPa, nu = 0.293, rho = 8000 kg/m^3,
/// R = 2 mm) it is 6.7467e-5 s (SEED-NOTES item 2).
pub fn rayleigh_time(radius_min: f64, density: f64, material: &Material) -> f64 {
    let nu = material.poisson;
    std::f64::consts::PI * radius_min * (2.0 * (1.0 + nu) * density / material.young).sqrt()
        / (0.163 * nu + 0.8766)
}

/// Largest overlap, as a fraction of the smaller radius, at which the stability bound is
/// evaluated. Hertz stiffness grows as sqrt(delta); 10 % is deeper than any overlap of the
/// thesis set-ups (a 5 m/s head-on steel impact reaches about 12 % only momentarily).
pub const STABILITY_OVERLAP_FRACTION: f64 = 0.1;

/// Coordination and overlap (fraction of the smaller radius) of the dense packs whose
/// normal damping limits the step of the default rules (see [`stable_time_step`]).
pub const DENSE_COORDINATION: f64 = 6.0;
pub const DENSE_OVERLAP_FRACTION: f64 = 0.01;

/// Stability bound of velocity Verlet for one contact, linearised at the overlap
/// `delta = STABILITY_OVERLAP_FRACTION * r_min`: the smallest of its normal, damping and
/// tangential bounds. Normal and tangential are those of the damped oscillator
/// `x'' + 2 z w x' + w^2 x = 0`, `dt < 2 (sqrt(1 + z^2) - z) / w` with explicit damping
/// (evaluated on the half-step velocity, LAMMPS), `dt < 2 / w` when the damping acts on
/// the end-of-step velocity solved with the contact (`implicit_normal`, the default rules).
/// Normal: `w^2 = 3/2 kn sqrt(Reff delta) / meff`, `2 z w = c`, the damping rate
/// ([`ContactParams::damping_rate`]: `gamma_n sqrt(Reff delta)` for the thesis' law).
/// Tangential: the contact point of two spheres responds to a tangential force with 7/2
/// of the translational inverse mass (rotation included), so `w^2 = 7/2 kt sqrt(Reff delta)
/// / meff` and `2 z w = 7/2 gamma_t sqrt(Reff delta)`.
///
/// The end-of-step damping is solved per contact: a grain with `Z` contacts receives all
/// of them at once, which over-corrects its velocity once `Z a / (1 + a) > 2`,
/// `a = c dt / 2` (`c` the damping rate), so `dt < 4 / ((Z - 2) c)`,
/// taken for the dense packs of the set-ups (`DENSE_COORDINATION` contacts at
/// `DENSE_OVERLAP_FRACTION`). Measured on a 512-grain bed with table A.3's contacts at
/// dt = 1.35e-5 s: gamma_n = 2.9e8 runs with an energy residual of 6e-4, 6e8 does not.
pub fn stable_time_step(params: &ContactParams, reff: f64, meff: f64, r_min: f64, implicit_normal: bool) -> f64 {
    let poly = (reff * STABILITY_OVERLAP_FRACTION * r_min).sqrt();
    let oscillator = |stiffness: f64, rate: f64, implicit: bool| {
        let w = (stiffness / meff).sqrt();
        let z = if implicit { 0.0 } else { rate / (2.0 * w) };
        2.0 * ((1.0 + z * z).sqrt() - z) / w
    };
    let mut bound = oscillator(1.5 * params.kn * poly, params.damping_rate(poly, meff), implicit_normal);
    if implicit_normal && (params.gamma_n > 0.0 || params.has_tsuji()) {
        let dense_rate = params.damping_rate((reff * DENSE_OVERLAP_FRACTION * r_min).sqrt(), meff);
        bound = bound.min(4.0 / ((DENSE_COORDINATION - 2.0) * dense_rate));
    }
    if params.kt > 0.0 {
        const TANGENTIAL_INVERSE_MASS: f64 = 3.5;
        let (k, rate) = (TANGENTIAL_INVERSE_MASS * params.kt * poly, TANGENTIAL_INVERSE_MASS * params.gamma_t * poly);
        bound = bound.min(oscillator(k, rate, false));
    }
    bound
}

/// Symmetric table of contact parameters for every pair of species.
#[derive(Debug, Clone)]
pub struct PairTable {
    n_species: usize,
    params: Vec<ContactParams>,
}

impl PairTable {
    /// `params` is row-major `n_species x n_species` and must be symmetric.
    pub fn new(n_species: usize, params: Vec<ContactParams>) -> Result<Self> {
        if params.len() != n_species * n_species {
            return Err(crate::DemError::LengthMismatch {
                name: "pair parameters".into(),
                got: params.len(),
                expected: n_species * n_species,
            });
        }
        for a in 0..n_species {
            for b in 0..n_species {
                let p = &params[a * n_species + b];
                p.validate(&format!("contact[{a},{b}]"))?;
                if p != &params[b * n_species + a] {
                    return Err(crate::DemError::InvalidParameter {
                        name: format!("contact[{a},{b}]"),
                        value: p.kn,
                        expected: format!("the same parameters as contact[{b},{a}] (the table must be symmetric)"),
                    });
                }
            }
        }
        Ok(Self { n_species, params })
    }

    pub fn n_species(&self) -> usize {
        self.n_species
    }

    #[inline]
    pub fn get(&self, a: usize, b: usize) -> &ContactParams {
        &self.params[a * self.n_species + b]
    }

    pub fn any_friction(&self) -> bool {
        self.params.iter().any(ContactParams::has_friction)
    }

    pub fn any_tsuji(&self) -> bool {
        self.params.iter().any(ContactParams::has_tsuji)
    }

    pub fn iter(&self) -> impl Iterator<Item = &ContactParams> {
        self.params.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEEL: Material = Material { young: 210e6, poisson: 0.293 };

    #[test]
    fn thesis_steel_stiffness_matches_appendix_a() {
        // Appendix A: kn = 153e6 Pa; the tabulated value agrees with eq. 2.5 to ~0.15 %.
        let (kn, kt) = stiffness_from_materials(&STEEL, &STEEL);
        assert!((kn / 153e6 - 1.0).abs() < 2e-3, "kn = {kn}");
        // kt of eq. 2.5 for the same material: 8 G / (2 (2 - nu)).
        let g = STEEL.shear_modulus();
        assert!((kt - 4.0 * g / (2.0 - 0.293)).abs() < 1e-6 * kt);
    }

    #[test]
    fn rayleigh_time_of_softened_steel() {
        let t = rayleigh_time(0.002, 8000.0, &STEEL);
        assert!((t - 6.7467e-5).abs() < 1e-8, "t_ray = {t}");
    }

    #[test]
    fn stability_bound_shrinks_with_stiffness() {
        let soft = ContactParams::frictionless(1e6, 0.0);
        let stiff = ContactParams::frictionless(4e6, 0.0);
        let a = stable_time_step(&soft, 1e-3, 1e-4, 2e-3, true);
        let b = stable_time_step(&stiff, 1e-3, 1e-4, 2e-3, true);
        assert!((a / b - 2.0).abs() < 1e-12);
    }
}

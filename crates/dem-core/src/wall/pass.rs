//! The pass over particles for one wall. Each wall is a separate pass, specialised on its
//! shape, tangential law and normal damping law, so a scene pays only for the walls it has.

use rayon::prelude::*;

use super::{Mesh, Shape, Surface, Wall};
use crate::contact::{
    add_edge, close_contact, shear_time, touching_contact, ContactGeometry, ContactHistory, ContactOutput, Edge, Kinematics, MindlinHistory,
    MindlinWallLegacy, NoFriction, NormalDamping, StepRule, Tangential, ThesisDamping, TsujiDamping,
};
use crate::state::{GrainView, Particles, Vec3};

const MIN_LEN: usize = 512;

/// Where a wall pass writes what the wall does to each grain, when asked to.
pub struct WallRecord<'a> {
    /// Normal and tangential force of the wall on each grain (internal slots).
    pub force: &'a mut [[Vec3; 2]],
    /// Power dissipated in each grain's contact at the end of the step, W (zero unless
    /// `energy`).
    pub dissipation: &'a mut [f64],
    /// Whether the energy balance is tracked: only then is the dissipation computed (it
    /// reads the end-of-step velocities, which only a tracked run predicts).
    pub energy: bool,
}

/// What a wall keeps per grain from the last neighbour build, so that its pass looks only
/// at the grains that can reach it. Grains move less than a skin between builds (the list
/// is rebuilt at half a skin), and the distance to a surface changes by at most as much as
/// the grain or the wall moves, so a grain whose gap then ([`Shape::gap`]) exceeded the skin
/// plus the wall's travel since and the edge correction's reach cannot be within reach of
/// the wall now, and the pass skips it. A mesh also keeps, for each grain that was near, the
/// triangles within `2 skin` of it, which hold every triangle it can touch while the wall
/// has moved less than a skin.
///
/// The travel and reach that bound the skip are the largest since the gaps were taken, so
/// a grain once near stays near until the next build: a skipped grain has been skipped at
/// every pass since the first one, which ended any history it had (as the full pass would
/// have, finding it out of reach). Every contact is thus evaluated exactly as without the
/// cache.
#[derive(Debug, Clone, Default)]
pub struct WallGaps {
    /// Distance from each grain to the wall when taken, minus its radius (internal slots).
    gap: Vec<f64>,
    /// The wall's displacement when the gaps were taken.
    offset: Vec3,
    /// The largest distance the wall has moved since, and the largest edge reach.
    travel: f64,
    reach: f64,
    /// Whether the next pass is the first since the gaps were taken (it ends the skipped
    /// grains' histories).
    first: bool,
    /// Candidate triangles of grain `i` of a mesh: `candidates[start[i]..start[i + 1]]`.
    start: Vec<u32>,
    candidates: Vec<u32>,
    /// How far beyond a grain's radius its candidates reach.
    range: f64,
    /// False until taken, and after grains were moved or re-sorted.
    valid: bool,
}

impl WallGaps {
    /// Forget the gaps (after a re-sort or a restore).
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Take the gaps (and a mesh's candidates) now, if they are not valid.
    fn refresh(&mut self, shape: &Shape, offset: Vec3, parts: &Particles, skin: f64) {
        if self.valid && self.gap.len() == parts.len() {
            return;
        }
        let range = 2.0 * skin;
        let grains = parts.position.par_iter().zip(parts.radius.par_iter()).map(|(x, r)| (x - offset, *r));
        if let Shape::Mesh(mesh) = shape {
            let near: Vec<(f64, Vec<u32>)> = grains
                .map(|(centre, r)| {
                    let gap = shape.gap(&centre, r);
                    (gap, if gap <= range { mesh.triangles_near(&centre, r + range) } else { Vec::new() })
                })
                .collect();
            self.gap = near.iter().map(|(g, _)| *g).collect();
            self.start = std::iter::once(0).chain(near.iter().scan(0u32, |end, (_, c)| {
                *end += c.len() as u32;
                Some(*end)
            })).collect();
            self.candidates = near.into_iter().flat_map(|(_, c)| c).collect();
        } else {
            self.gap = grains.map(|(centre, r)| shape.gap(&centre, r)).collect();
        }
        (self.offset, self.range, self.travel, self.reach, self.first, self.valid) = (offset, range, 0.0, 0.0, true, true);
    }

    /// Record the wall's displacement `offset` and the edge correction's `reach` at this
    /// pass; returns whether it is the first since the gaps were taken.
    fn advance(&mut self, offset: Vec3, reach: f64) -> bool {
        self.travel = self.travel.max((offset - self.offset).norm());
        self.reach = self.reach.max(reach);
        std::mem::take(&mut self.first)
    }

    /// The grains the pass skips (after [`WallGaps::advance`]).
    fn bound(&self, skin: f64, end_histories: bool) -> Reach<'_> {
        Reach { gap: &self.gap, slack: skin + self.travel + self.reach, end_histories }
    }
}

/// Which grains a pass skips: those whose cached gap exceeds `slack`; on the first pass
/// since the gaps were taken their histories end.
#[derive(Clone, Copy)]
struct Reach<'a> {
    gap: &'a [f64],
    slack: f64,
    end_histories: bool,
}

/// A mesh seen through the candidate triangles of each grain.
struct NearMesh<'a> {
    mesh: &'a Mesh,
    gaps: &'a WallGaps,
}

impl Surface for NearMesh<'_> {
    fn contact(&self, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        self.mesh.contact(centre, radius)
    }

    #[inline]
    fn contact_of(&self, i: usize, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
        let g = self.gaps;
        self.mesh.contact_among(&g.candidates[g.start[i] as usize..g.start[i + 1] as usize], centre, radius)
    }
}

/// Add the forces and torques of `wall` to every particle it touches, updating the
/// per-particle contact histories of this wall (`history[i]` for internal slot `i`).
/// `motion` is the wall's displacement from rest and velocity now. With `record`, the
/// force on each grain and the dissipated energy are written there. The pass uses (and
/// refreshes) the wall's per-grain cache `gaps` ([`WallGaps`]); `skin` bounds how far a
/// grain has moved since the cache was taken (the neighbour list is rebuilt at half a
/// skin).
pub fn wall_forces(
    wall: &Wall,
    motion: (Vec3, Vec3),
    parts: &mut Particles,
    history: &mut [ContactHistory],
    record: Option<WallRecord<'_>>,
    rule: &StepRule,
    (gaps, skin): (&mut WallGaps, f64),
) {
    let friction = wall.has_friction();
    // The wall's own speed adds to how far a grain and the surface can part in a step.
    let reach = rule.edge_reach.map(|r| r + motion.1.norm() * rule.dt);
    gaps.refresh(&wall.shape, motion.0, parts, skin);
    let first = gaps.advance(motion.0, reach.unwrap_or(0.0));
    let gaps = &*gaps;
    let far = gaps.bound(skin, first);
    // A mesh's candidates hold every triangle a grain can reach while the gap that can have
    // closed stays within their range (beyond it, the whole mesh is searched).
    let near = match &wall.shape {
        Shape::Mesh(mesh) => (far.slack <= gaps.range).then_some(NearMesh { mesh, gaps }),
        _ => None,
    };
    macro_rules! dispatch {
        (@damped $s:expr, $t:ty, $d:ty, $edge:literal) => {
            match record {
                None => pass::<_, $t, $d, $edge>(wall, $s, motion, parts, history, rule, reach.unwrap_or(0.0), far),
                Some(r) if r.energy => {
                    pass_recorded::<_, $t, $d, $edge, true>(wall, $s, motion, parts, history, r, rule, reach.unwrap_or(0.0), far)
                }
                Some(r) => pass_recorded::<_, $t, $d, $edge, false>(wall, $s, motion, parts, history, r, rule, reach.unwrap_or(0.0), far),
            }
        };
        ($s:expr, $t:ty, $edge:literal) => {
            if wall.params.has_tsuji() {
                dispatch!(@damped $s, $t, TsujiDamping, $edge)
            } else {
                dispatch!(@damped $s, $t, ThesisDamping, $edge)
            }
        };
        ($s:expr) => {
            match (friction, reach.is_some(), rule.legacy_walls) {
                (true, true, false) => dispatch!($s, MindlinHistory, true),
                (true, false, false) => dispatch!($s, MindlinHistory, false),
                (true, true, true) => dispatch!($s, MindlinWallLegacy, true),
                (true, false, true) => dispatch!($s, MindlinWallLegacy, false),
                (false, true, _) => dispatch!($s, NoFriction, true),
                (false, false, _) => dispatch!($s, NoFriction, false),
            }
        };
    }
    match &wall.shape {
        Shape::Plane(s) => dispatch!(s),
        Shape::Cylinder(s) => dispatch!(s),
        Shape::Cone(s) => dispatch!(s),
        Shape::Mesh(s) => match &near {
            Some(near) => dispatch!(near),
            None => dispatch!(s),
        },
    }
}

/// The contacts of grain `i` with the wall (`history` holds one entry per contact the
/// surface can make): each one's normal and the kernel's output go to `add`. A surface
/// with several contacts (the cone) first carries their histories from where the centre
/// was at the last step, `x - v dt` (the drift moved it with the half-step velocity the
/// pass sees).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn grain_contacts<S: Surface, T: Tangential, D: NormalDamping, const ENERGY: bool, const EDGE: bool>(
    wall: &Wall,
    surface: &S,
    i: usize,
    motion: (Vec3, Vec3),
    grains: &GrainView<'_>,
    history: &mut [ContactHistory],
    rule: &StepRule,
    reach: f64,
    mut add: impl FnMut(&Vec3, &ContactOutput),
) {
    let r = grains.radius[i];
    // Every surface's overlap is linear in the radius: asking with `r + reach` finds the
    // grains up to `reach` away, with the same normal.
    let probe = if EDGE { r + reach } else { r };
    let centre = grains.position[i] - motion.0;
    let at_radius = |(n, d): (Vec3, f64)| (n, d - (probe - r));
    let first = surface.contact_of(i, &centre, probe).map(at_radius);
    if S::CONTACTS > 1 && history.iter().any(ContactHistory::touched) {
        let before = centre - (grains.velocity[i] - motion.1) * rule.dt;
        surface.follow(&centre, &before, history);
    }
    if let Some((n, out)) = grain_contact::<T, D, ENERGY, EDGE>(wall, first, i, motion, grains, &mut history[0], rule) {
        add(&n, &out);
    }
    // Where the further contacts are out of reach only their histories, if any, have to end.
    let count = S::contacts_taken(T::ACTIVE);
    if count == 1 || (!surface.further_in_reach(&centre, probe) && !history[1..count].iter().any(ContactHistory::touched)) {
        return;
    }
    for (k, h) in history.iter_mut().enumerate().take(count).skip(1) {
        let found = surface.further_contact(k, &centre, probe).map(at_radius);
        if let Some((n, out)) = grain_contact::<T, D, ENERGY, EDGE>(wall, found, i, motion, grains, h, rule) {
            add(&n, &out);
        }
    }
}

/// One contact of grain `i` with the wall, `found` by the surface (normal and signed
/// overlap, looked up with the radius plus `reach` under the edge correction): its normal
/// and the kernel's output, or `None` (then the contact's history ends). With `EDGE`, a
/// grain that left the surface during the step (within `reach` of it) gets the release
/// correction. Only the grains that reach the surface read their velocities (most grains
/// are far from a wall).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn grain_contact<T: Tangential, D: NormalDamping, const ENERGY: bool, const EDGE: bool>(
    wall: &Wall,
    found: Option<(Vec3, f64)>,
    i: usize,
    (_, wall_velocity): (Vec3, Vec3),
    grains: &GrainView<'_>,
    history: &mut ContactHistory,
    rule: &StepRule,
) -> Option<(Vec3, ContactOutput)> {
    let r = grains.radius[i];
    let touching = matches!(found, Some((_, delta)) if delta > 0.0);
    let touched = history.touched();
    let Some((normal, delta)) = found else {
        if touched {
            *history = ContactHistory::default();
        }
        return None;
    };
    let (kin, end, free, mass) = grains.kinematics::<ENERGY>(i, wall_velocity, rule);
    let edge = Edge { delta, vn: if EDGE { (kin.v_i - wall_velocity).dot(&normal) } else { 0.0 }, touched, dt: rule.dt };
    let mut out = if touching {
        let arm_factor = if rule.legacy_walls { 0.0 } else { wall.arm.overlap_factor() };
        let arm_i = r - arm_factor * delta;
        let geometry = ContactGeometry { normal, delta, reff: r, meff: mass, arm_i, arm_j: 0.0 };
        let shear_dt = if EDGE { shear_time(edge) } else { rule.dt };
        let vn_free = (free - wall_velocity).dot(&normal);
        touching_contact::<T, D, ENERGY>(&wall.params, &geometry, &kin, &end, vn_free, history, shear_dt, rule.implicit_dt)
    } else {
        ContactOutput::default()
    };
    if EDGE {
        add_edge::<D>(&mut out, &wall.params, r, mass, &normal, edge);
    }
    close_contact::<ENERGY>(&mut out, history, &end, &normal, mass, rule.dt);
    if !touching {
        // Only the release correction acted: the contact has ended.
        *history = ContactHistory::default();
    }
    (touching || out.force != Vec3::zeros()).then_some((normal, out))
}

impl GrainView<'_> {
    /// The kinematics of grain `i` against a wall moving at `wall_velocity`: half-step,
    /// predicted end-of-step (read only for the energy tally) and damping-free (read only
    /// where the damping uses it) velocities, and the mass.
    #[inline(always)]
    fn kinematics<const ENERGY: bool>(&self, i: usize, wall_velocity: Vec3, rule: &StepRule) -> (Kinematics, Kinematics, Vec3, f64) {
        let kin = Kinematics { v_i: self.velocity[i], omega_i: self.omega[i], v_j: wall_velocity, omega_j: Vec3::zeros() };
        let end = if ENERGY { Kinematics { v_i: self.velocity_end[i], omega_i: self.omega_end[i], ..kin } } else { kin };
        let free = if rule.implicit_dt > 0.0 { self.velocity_free[i] } else { kin.v_i };
        (kin, end, free, self.mass[i])
    }
}

/// Whether grain `i` is certainly out of the wall's reach ([`WallGaps`]); on the first
/// pass since the gaps were taken its history with the wall, if any, then ends.
#[inline(always)]
fn out_of_reach(far: Reach<'_>, i: usize, history: &mut [ContactHistory]) -> bool {
    let out = far.gap[i] > far.slack;
    if out && far.end_histories {
        for h in history.iter_mut().filter(|h| h.touched()) {
            *h = ContactHistory::default();
        }
    }
    out
}

/// Add a wall contact's force and torque to its grain, and its normal damping force where
/// the default rules sum it.
#[inline(always)]
fn add_to_grain<T: Tangential>(out: &ContactOutput, normal: &Vec3, rule: &StepRule, (f, tq, d): (&mut Vec3, &mut Vec3, &mut Vec3)) {
    *f += out.force;
    if T::ACTIVE {
        *tq += out.torque_i;
    }
    if rule.split_damping {
        *d += normal * out.damping;
    }
}

#[allow(clippy::too_many_arguments)]
fn pass<S: Surface, T: Tangential, D: NormalDamping, const EDGE: bool>(
    wall: &Wall,
    surface: &S,
    motion: (Vec3, Vec3),
    parts: &mut Particles,
    history: &mut [ContactHistory],
    rule: &StepRule,
    reach: f64,
    far: Reach<'_>,
) {
    let (grains, (force, torque, damping)) = GrainView::split(parts);
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut().zip(damping.par_iter_mut()))
        .zip(history.par_chunks_mut(S::CONTACTS))
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, ((f, (tq, d)), h))| {
            if out_of_reach(far, i, h) {
                return;
            }
            grain_contacts::<S, T, D, false, EDGE>(wall, surface, i, motion, &grains, h, rule, reach, |normal, out| {
                add_to_grain::<T>(out, normal, rule, (&mut *f, &mut *tq, &mut *d));
            });
        });
}

/// The same pass, also writing each grain's normal and tangential force (for the lid and the
/// wall_force observable) and, with `ENERGY`, the power its contact dissipated (for the
/// energy balance).
#[allow(clippy::too_many_arguments)]
fn pass_recorded<S: Surface, T: Tangential, D: NormalDamping, const EDGE: bool, const ENERGY: bool>(
    wall: &Wall,
    surface: &S,
    motion: (Vec3, Vec3),
    parts: &mut Particles,
    history: &mut [ContactHistory],
    record: WallRecord<'_>,
    rule: &StepRule,
    reach: f64,
    far: Reach<'_>,
) {
    let (grains, (force, torque, damping)) = GrainView::split(parts);
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut().zip(damping.par_iter_mut()))
        .zip(history.par_chunks_mut(S::CONTACTS))
        .zip(record.force.par_iter_mut().zip(record.dissipation.par_iter_mut()))
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, (((f, (tq, d)), h), (rec, diss)))| {
            (*rec, *diss) = ([Vec3::zeros(); 2], 0.0);
            if out_of_reach(far, i, h) {
                return;
            }
            grain_contacts::<S, T, D, ENERGY, EDGE>(wall, surface, i, motion, &grains, h, rule, reach, |normal, out| {
                add_to_grain::<T>(out, normal, rule, (&mut *f, &mut *tq, &mut *d));
                let fn_part = normal * out.force.dot(normal);
                rec[0] += fn_part;
                rec[1] += out.force - fn_part;
                *diss += out.dissipation;
            });
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checkpoint::Snapshot;
    use crate::species::{PairTable, STEEL_STEEL, STEEL_WALL};
    use crate::system::{System, SystemConfig};
    use crate::wall::{Cone, Cylinder, LeverArm, Plane};
    use crate::{Domain, Drive};

    const R: f64 = 0.002;
    const DT: f64 = 1.35e-5;
    const STEPS: usize = 4000;
    const TOP: f64 = 0.029;

    impl WallGaps {
        /// Gaps that skip no grain: the pass then looks at every grain, as without a cache.
        fn skipping_none(n: usize) -> Self {
            Self { gap: vec![f64::NEG_INFINITY; n], valid: true, ..Self::default() }
        }
    }

    /// Grains on a jittered lattice in a small funnel (cone and cylinder, at rest) under a
    /// plane moved up and down by 3.5 mm at 40 Hz: the grains fall into the funnel, and the
    /// plane comes down on the top of the pile from afar, faster than the grains move (so
    /// that the wall travels far between neighbour builds).
    fn funnel_under_a_moving_plane() -> System {
        let (radius, slope) = (0.012, 0.5f64);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut jitter = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.1 * R
        };
        let (mut position, mut velocity) = (Vec::new(), Vec::new());
        let spacing = 2.2 * R;
        for iz in 0..6 {
            for ix in -5i32..=5 {
                for iy in -5i32..=5 {
                    let (x, y) = (ix as f64 * spacing, iy as f64 * spacing);
                    let rho = x.hypot(y);
                    let z = (rho * slope.tan() + R / slope.cos()) + 0.2 * R + iz as f64 * spacing;
                    if rho < radius - 1.3 * R {
                        position.push(Vec3::new(x + jitter(), y + jitter(), z));
                        velocity.push(Vec3::new(jitter(), jitter(), jitter()) * 100.0);
                    }
                }
            }
        }
        let n = position.len();
        let mass = vec![8000.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3); n];
        let wall_of = |shape, driven| Wall { shape, params: STEEL_WALL, tangential: true, arm: LeverArm::ContactPoint, driven };
        let domain = Domain { lo: Vec3::new(-0.02, -0.02, -0.005), hi: Vec3::new(0.02, 0.02, 0.05), periodic: [false; 3] };
        System::new(SystemConfig {
            walls: vec![
                wall_of(Shape::Cone(Cone::new(Vec3::zeros(), slope)), false),
                wall_of(Shape::Cylinder(Cylinder { axis: [0.0, 0.0], radius }), false),
                wall_of(Shape::Plane(Plane::new(Vec3::new(0.0, 0.0, TOP), -Vec3::z())), true),
            ],
            drive: Drive::Sine { amplitude: 0.0035, frequency: 40.0, phase: std::f64::consts::FRAC_PI_2, direction: Vec3::z() },
            gravity: Vec3::new(0.0, 0.0, -9.81),
            ..SystemConfig::grains(position, velocity, vec![R; n], mass, PairTable::new(1, vec![STEEL_STEEL]).unwrap(), domain, DT)
        })
        .unwrap()
    }

    /// The bits of the grains' state, forces and contact histories.
    fn bits(s: &Snapshot) -> Vec<u64> {
        let vectors = [&s.position, &s.velocity, &s.omega, &s.force, &s.torque, &s.damping];
        let mut out: Vec<u64> = vectors.iter().flat_map(|v| v.iter().flat_map(|x| x.iter().map(|c| c.to_bits()))).collect();
        let history = |h: &ContactHistory| h.shear.iter().copied().chain([h.normal_force, h.damping]).map(f64::to_bits).collect::<Vec<_>>();
        out.extend(s.wall_history.iter().flatten().flat_map(history));
        out.extend(s.history.iter().flat_map(history));
        out
    }

    /// The passes that skip the grains their cached gaps put out of reach give, bit for bit,
    /// the trajectory of passes that look at every grain, over many neighbour builds of a
    /// pile in a funnel struck by a plane from afar; the cache does skip most grains. Then
    /// the pile is lifted by a diameter (the histories of its wall contacts must end at the
    /// next pass, which skips those grains) and falls back.
    #[test]
    fn skipping_the_grains_out_of_reach_changes_nothing() {
        let (mut cached, mut full) = (funnel_under_a_moving_plane(), funnel_under_a_moving_plane());
        let n = cached.particles().len();
        let (mut skipped, mut looked, mut touching) = (0usize, 0usize, [0usize; 3]);
        let mut step = |cached: &mut System, full: &mut System| {
            for gaps in &mut full.wall_gaps {
                *gaps = WallGaps::skipping_none(n);
            }
            full.run(1).unwrap();
            cached.run(1).unwrap();
            for (w, (gaps, history)) in cached.wall_gaps.iter().zip(&cached.wall_history).enumerate() {
                let slack = gaps.bound(cached.skin, false).slack;
                skipped += gaps.gap.iter().filter(|&&g| g > slack).count();
                looked += n;
                touching[w] += history.iter().filter(|h| h.touched()).count();
            }
            (skipped, looked, touching)
        };
        let mut tally = (0, 0, [0; 3]);
        for _ in 0..STEPS {
            tally = step(&mut cached, &mut full);
        }
        let (skipped, looked, touching) = tally;
        let builds = cached.snapshot().builds;
        println!("{n} grains, {builds} builds, {:.2} of grain-wall pairs skipped, contacts with cone, cylinder, plane: {touching:?}",
                 skipped as f64 / looked as f64);
        assert!(builds > 50, "the cache must go stale over many builds: {builds}");
        assert!(touching.iter().all(|&c| c > 100), "the grains must touch every wall: {touching:?} contacts");
        assert!(skipped as f64 > 0.5 * looked as f64, "the cache must skip grains: {skipped} of {looked}");
        assert_eq!(bits(&cached.snapshot()), bits(&full.snapshot()), "the cached passes changed the trajectory");
        let lift = Vec3::new(0.0, 0.0, 2.0 * R);
        let resting = cached.wall_history.iter().flatten().filter(|h| h.touched()).count();
        cached.translate(lift).unwrap();
        full.translate(lift).unwrap();
        for _ in 0..STEPS / 4 {
            step(&mut cached, &mut full);
        }
        assert!(resting >= 3, "the pile must touch the walls when lifted: {resting} contacts");
        assert_eq!(bits(&cached.snapshot()), bits(&full.snapshot()), "the cached passes changed the trajectory after the lift");
    }
}

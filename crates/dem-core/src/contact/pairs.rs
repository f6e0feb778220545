//! The pass over particle pairs. Pairs are evaluated in parallel in fixed-size chunks,
//! each chunk collecting only its touching pairs; the contacts are then added to the
//! particles in pair order, whatever the chunks and the thread count, so that the sums are
//! bitwise identical for any number of threads, without atomics. The list is taken a
//! round of [`ROUND`] chunks at a time, so that the buffers hold at most two rounds'
//! contacts whatever the number of grains: one thread adds a round's contacts while the
//! others evaluate the next.
//!
//! On one thread, or for a list of one chunk, the contacts are added as they are evaluated,
//! in the same pair order: the same sums, bitwise, without writing each contact out and
//! reading it back.

use rayon::prelude::*;

use super::{
    add_edge, close_contact, hertz_mindlin, hertz_normal, shear_time, ContactGeometry, ContactHistory, ContactOutput, Edge, Kinematics,
    NormalDamping, NormalForce, StepRule, Tangential,
};
use crate::boundary::Domain;
use crate::neighbor::{PairList, PeriodicShifts};
use crate::species::PairTable;
use crate::state::{GrainView, Particles, Vec3};

/// Pairs per chunk of the parallel pass: the piece of work a thread takes at a time. Any
/// value gives the same sums (they are taken in pair order); on the 2600-grain settled bed
/// with two threads the pair pass took 10-15 % less time with 512 than with 2048, whose
/// pieces left a thread idle at the end of each round.
const CHUNK: usize = 512;

/// Chunks per round of the parallel pass. A round's buffers (about 2.5 MB on a dense bed)
/// stay in cache between its evaluation and its sums; buffering a whole list cost 260 bytes
/// per grain at 10^6 grains. Any value gives the same sums. Smaller rounds overlap more of
/// the additions with the evaluations (all but the last round's), but cost more than they
/// hide: on the 2600-grain settled bed (9000 listed pairs) with two threads, cutting its one
/// round into four or six made the pair pass 20 % and 45 % slower.
const ROUND: usize = 64;

/// One touching pair: force on `i` (the force on `j` is its opposite) and both torques.
#[derive(Debug, Clone, Copy)]
pub struct PairContact {
    pub i: u32,
    pub j: u32,
    pub force: Vec3,
    pub torque: [Vec3; 2],
    /// Normal damping force on `i` (summed per grain with the default rules).
    pub damping: Vec3,
    /// Power dissipated in the contact at the end of the step (only when tracked), W.
    pub dissipation: f64,
}

/// Scratch of the pair pass: the touching pairs of each chunk of two rounds (the one being
/// added and the one being evaluated), reused between rounds and steps, and the power the
/// last pass's contacts dissipated.
#[derive(Debug, Clone, Default)]
pub struct PairBuffers {
    rounds: [Vec<Vec<PairContact>>; 2],
    dissipation: f64,
}

impl PairBuffers {
    /// Power dissipated by the pairs in the last pass (zero unless it was tracked), W.
    pub fn dissipation(&self) -> f64 {
        self.dissipation
    }
}

/// What the pair pass adds to: the grains' forces, torques and (default rules) normal
/// damping forces, taken out of `Particles` while a one-thread pass reads the grains.
struct Sums {
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    damping: Vec<Vec3>,
}

impl Sums {
    fn take_from(parts: &mut Particles) -> Self {
        let take = std::mem::take;
        Self { force: take(&mut parts.force), torque: take(&mut parts.torque), damping: take(&mut parts.damping) }
    }

    fn put_back(self, parts: &mut Particles) {
        (parts.force, parts.torque, parts.damping) = (self.force, self.torque, self.damping);
    }

    /// Add one contact.
    #[inline(always)]
    fn add<T: Tangential, const DAMPING: bool>(&mut self, c: &PairContact) {
        let (i, j) = (c.i as usize, c.j as usize);
        self.force[i] += c.force;
        self.force[j] -= c.force;
        if T::ACTIVE {
            self.torque[i] += c.torque[0];
            self.torque[j] += c.torque[1];
        }
        if DAMPING {
            self.damping[i] += c.damping;
            self.damping[j] -= c.damping;
        }
    }
}

/// Contact forces of all pairs in `list` added to `parts.force`/`parts.torque` (which the
/// integrator leaves at zero). `arm_factor` places the contact point at
/// `R - arm_factor delta` (0.5: the middle of the overlap; 0: LAMMPS' legacy surface rule).
/// Periodic systems add each pair's stored image shift, and the edge correction looks at
/// pairs that just parted; others skip that work at compile time. `D` is the normal
/// damping law of the table (`ThesisDamping` unless a pair has a Tsuji term).
pub fn pair_forces<T: Tangential, D: NormalDamping, const ENERGY: bool>(
    parts: &mut Particles,
    domain: &Domain,
    table: &PairTable,
    list: &mut PairList,
    buffers: &mut PairBuffers,
    arm_factor: f64,
    rule: &StepRule,
) {
    let reach = rule.edge_reach.unwrap_or(0.0);
    let rules = (arm_factor, rule, reach);
    let mut sums = Sums::take_from(parts);
    // A list of one chunk has nothing to share out: the one-thread pass gives the same sums.
    buffers.dissipation = if rayon::current_num_threads() == 1 || list.pairs.len() <= CHUNK {
        match (domain.any_periodic(), rule.edge_reach.is_some(), rule.split_damping) {
            (true, true, true) => serial::<T, D, ENERGY, true, true, true>(parts, table, list, &mut sums, rules),
            (true, true, false) => serial::<T, D, ENERGY, true, true, false>(parts, table, list, &mut sums, rules),
            (true, false, true) => serial::<T, D, ENERGY, true, false, true>(parts, table, list, &mut sums, rules),
            (true, false, false) => serial::<T, D, ENERGY, true, false, false>(parts, table, list, &mut sums, rules),
            (false, true, true) => serial::<T, D, ENERGY, false, true, true>(parts, table, list, &mut sums, rules),
            (false, true, false) => serial::<T, D, ENERGY, false, true, false>(parts, table, list, &mut sums, rules),
            (false, false, true) => serial::<T, D, ENERGY, false, false, true>(parts, table, list, &mut sums, rules),
            (false, false, false) => serial::<T, D, ENERGY, false, false, false>(parts, table, list, &mut sums, rules),
        }
    } else {
        match (domain.any_periodic(), rule.edge_reach.is_some(), rule.split_damping) {
            (true, true, true) => pass::<T, D, ENERGY, true, true, true>(parts, table, list, buffers, &mut sums, rules),
            (true, true, false) => pass::<T, D, ENERGY, true, true, false>(parts, table, list, buffers, &mut sums, rules),
            (true, false, true) => pass::<T, D, ENERGY, true, false, true>(parts, table, list, buffers, &mut sums, rules),
            (true, false, false) => pass::<T, D, ENERGY, true, false, false>(parts, table, list, buffers, &mut sums, rules),
            (false, true, true) => pass::<T, D, ENERGY, false, true, true>(parts, table, list, buffers, &mut sums, rules),
            (false, true, false) => pass::<T, D, ENERGY, false, true, false>(parts, table, list, buffers, &mut sums, rules),
            (false, false, true) => pass::<T, D, ENERGY, false, false, true>(parts, table, list, buffers, &mut sums, rules),
            (false, false, false) => pass::<T, D, ENERGY, false, false, false>(parts, table, list, buffers, &mut sums, rules),
        }
    };
    sums.put_back(parts);
}

/// The one-thread pass: each contact added as it is evaluated (in pair order, as the
/// parallel pass adds them); returns the power the contacts dissipate.
fn serial<T: Tangential, D: NormalDamping, const ENERGY: bool, const PERIODIC: bool, const EDGE: bool, const DAMPING: bool>(
    parts: &Particles,
    table: &PairTable,
    list: &mut PairList,
    sums: &mut Sums,
    rules: Rules<'_>,
) -> f64 {
    let PairList { pairs, history, image, shifts } = list;
    let parts = GrainView::of(parts);
    // -0.0 starts the sum as `Iterator::sum` does, so that both passes give the same bits.
    let mut dissipation = -0.0;
    let listed = Listed { pairs, codes: image, shifts };
    evaluate::<T, D, ENERGY, PERIODIC, EDGE>(&parts, table, listed, history, rules, |c| {
        sums.add::<T, DAMPING>(&c);
        dissipation += c.dissipation;
    });
    dissipation
}

/// The contact-point arm factor, the step's rules and the edge correction's reach.
type Rules<'a> = (f64, &'a StepRule, f64);

/// A run of listed pairs and their periodic shift codes (empty when nothing is periodic).
#[derive(Clone, Copy)]
struct Listed<'a> {
    pairs: &'a [[u32; 2]],
    codes: &'a [u8],
    shifts: &'a PeriodicShifts,
}

/// The parallel pass, round by round: each round's chunks are evaluated in parallel, and
/// their contacts added in pair order (as [`serial`] adds them) while the next round is
/// evaluated, so that one thread's additions overlap the others' evaluations; returns the
/// power the contacts dissipate.
fn pass<T: Tangential, D: NormalDamping, const ENERGY: bool, const PERIODIC: bool, const EDGE: bool, const DAMPING: bool>(
    parts: &Particles,
    table: &PairTable,
    list: &mut PairList,
    buffers: &mut PairBuffers,
    sums: &mut Sums,
    rules: Rules<'_>,
) -> f64 {
    let chunks_per_round = list.pairs.len().div_ceil(CHUNK).min(ROUND);
    for buffer in &mut buffers.rounds {
        buffer.resize_with(chunks_per_round, Vec::new);
    }
    let round = CHUNK * ROUND;
    let PairList { pairs, history, image, shifts } = list;
    let parts = &GrainView::of(parts);
    let evaluate_round = |start: usize, pairs: &[[u32; 2]], history: &mut [ContactHistory], out: &mut [Vec<PairContact>]| {
        let codes: &[u8] = if PERIODIC { &image[start..start + pairs.len()] } else { &[] };
        let work = pairs.par_chunks(CHUNK).zip(history.par_chunks_mut(CHUNK)).zip(out.par_iter_mut()).enumerate();
        work.for_each(|(c, ((pairs, histories), out))| {
            out.clear();
            let codes = if PERIODIC { &codes[c * CHUNK..c * CHUNK + pairs.len()] } else { codes };
            let listed = Listed { pairs, codes, shifts };
            evaluate::<T, D, ENERGY, PERIODIC, EDGE>(parts, table, listed, histories, rules, |contact| out.push(contact));
        });
        pairs.len().div_ceil(CHUNK)
    };
    let mut dissipation = -0.0;
    let mut add_round = |out: &[Vec<PairContact>]| {
        for c in out.iter().flatten() {
            sums.add::<T, DAMPING>(c);
            dissipation += c.dissipation;
        }
    };
    let [ready, next] = &mut buffers.rounds;
    let mut rounds = pairs.chunks(round).zip(history.chunks_mut(round)).enumerate();
    let Some((_, (first_pairs, first_history))) = rounds.next() else {
        return dissipation;
    };
    let mut ready_chunks = evaluate_round(0, first_pairs, first_history, ready);
    for (r, (pairs, history)) in rounds {
        let (_, chunks) = rayon::join(|| add_round(&ready[..ready_chunks]), || evaluate_round(r * round, pairs, history, next));
        std::mem::swap(ready, next);
        ready_chunks = chunks;
    }
    add_round(&ready[..ready_chunks]);
    dissipation
}

/// Listed pairs screened at a time before their contacts are evaluated (at most 32: the
/// screen marks the batch's ended contacts in the bits of a `u32`).
const BATCH: usize = 32;
const _: () = assert!(BATCH <= u32::BITS as usize);

/// A listed pair within reach of a contact (touching, or with `EDGE` near enough to have
/// parted in the step): its index in the run, the vector between the centres and their
/// distance squared, the radii, and whether it touches now and touched at the last step.
#[derive(Debug, Clone, Copy, Default)]
struct Candidate {
    k: u32,
    d: Vec3,
    dist2: f64,
    radii: [f64; 2],
    touching: bool,
    touched: bool,
}

/// The contacts of a run of listed pairs, handed to `emit` in pair order. The pairs are
/// taken a batch at a time: screened first (the separated ones only have their history
/// cleared, if they touched), then the geometry of the batch's candidates, then the normal
/// forces of those that touch (with their shear histories turned), then the rest of each
/// contact. The
/// square roots and divisions of the first stages do not depend on each other from pair to
/// pair, so the processor overlaps them instead of waiting for each in turn, as it must
/// within one contact (measured: see benches/README.md). Every contact's arithmetic is the
/// same as in one pass, in the same order.
#[inline(always)]
fn evaluate<T: Tangential, D: NormalDamping, const ENERGY: bool, const PERIODIC: bool, const EDGE: bool>(
    p: &GrainView<'_>,
    table: &PairTable,
    listed: Listed<'_>,
    histories: &mut [ContactHistory],
    rules: Rules<'_>,
    mut emit: impl FnMut(PairContact),
) {
    let mut kept = [0u32; BATCH];
    let mut candidates = [Candidate::default(); BATCH];
    let mut geometry = [ContactGeometry::default(); BATCH];
    let mut normals = [NormalForce::default(); BATCH];
    for (start, pairs) in listed.pairs.chunks(BATCH).enumerate() {
        let first = start * BATCH;
        let histories = &mut histories[first..first + pairs.len()];
        let shift = |k: usize| if PERIODIC { *listed.shifts.get(listed.codes[first + k]) } else { Vec3::zeros() };
        // Whether a listed pair is within reach goes either way from pair to pair, and a
        // branch on it was mispredicted about once in three pairs on the vibrated cylinder.
        // So the screen takes none: each pair's index is written and the count moves on only
        // if it is kept; the contacts that ended (touched, not kept) are found from bits.
        let (mut found, mut ended) = (0, 0u32);
        for (k, (pair, history)) in pairs.iter().zip(histories.iter()).enumerate() {
            let keep = within_reach::<PERIODIC, EDGE>(p, pair, &shift(k), rules.2);
            kept[found] = k as u32;
            found += usize::from(keep);
            ended |= u32::from(history.touched() & !keep) << k;
        }
        while ended != 0 {
            histories[ended.trailing_zeros() as usize] = ContactHistory::default();
            ended &= ended - 1;
        }
        for ((&k, c), g) in kept[..found].iter().zip(candidates.iter_mut()).zip(geometry.iter_mut()) {
            let k = k as usize;
            *c = candidate::<PERIODIC>(p, k, &pairs[k], &shift(k), &histories[k]);
            *g = contact_geometry(p, &pairs[k], c, rules.0);
        }
        for ((c, g), normal) in candidates[..found].iter().zip(&geometry).zip(normals.iter_mut()) {
            if c.touching {
                let history = &mut histories[c.k as usize];
                *normal = normal_force::<T, D>(p, table, &pairs[c.k as usize], g, history, rules.1);
            }
        }
        for ((c, g), normal) in candidates[..found].iter().zip(&geometry).zip(&normals) {
            let pair = &pairs[c.k as usize];
            emit_contact::<T, D, ENERGY, EDGE>(p, table, pair, c, g, *normal, &mut histories[c.k as usize], rules, &mut emit);
        }
    }
}

/// Whether a listed pair is within reach of a contact: touching, or with `EDGE` near enough
/// to have parted in the step. No branch on the distance (see `evaluate`).
#[inline(always)]
fn within_reach<const PERIODIC: bool, const EDGE: bool>(p: &GrainView<'_>, pair: &[u32; 2], shift: &Vec3, reach: f64) -> bool {
    let (i, j) = (pair[0] as usize, pair[1] as usize);
    let dist2 = separation::<PERIODIC>(p, i, j, shift).norm_squared();
    let sum = p.radius[i] + p.radius[j];
    let near = sum + reach;
    (dist2 < sum * sum) | (EDGE & (dist2 < near * near))
}

/// The vector from grain j's centre to grain i's, `shift` its periodic image.
#[inline(always)]
fn separation<const PERIODIC: bool>(p: &GrainView<'_>, i: usize, j: usize, shift: &Vec3) -> Vec3 {
    if PERIODIC { p.position[i] - p.position[j] + shift } else { p.position[i] - p.position[j] }
}

/// The `k`-th pair of a batch, found [`within_reach`], as a candidate.
#[inline(always)]
fn candidate<const PERIODIC: bool>(p: &GrainView<'_>, k: usize, pair: &[u32; 2], shift: &Vec3, history: &ContactHistory) -> Candidate {
    let (i, j) = (pair[0] as usize, pair[1] as usize);
    let d = separation::<PERIODIC>(p, i, j, shift);
    let dist2 = d.norm_squared();
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let sum = ri + rj;
    Candidate { k: k as u32, d, dist2, radii: [ri, rj], touching: dist2 < sum * sum, touched: history.touched() }
}

/// The contact geometry of a candidate pair.
#[inline(always)]
fn contact_geometry(p: &GrainView<'_>, pair: &[u32; 2], c: &Candidate, arm_factor: f64) -> ContactGeometry {
    let (i, j) = (pair[0] as usize, pair[1] as usize);
    let [ri, rj] = c.radii;
    let sum = ri + rj;
    let dist = c.dist2.sqrt();
    let delta = sum - dist;
    let (mi, mj) = (p.mass[i], p.mass[j]);
    ContactGeometry {
        normal: c.d / dist,
        delta,
        reff: ri * rj / sum,
        meff: mi * mj / (mi + mj),
        arm_i: ri - arm_factor * delta,
        arm_j: rj - arm_factor * delta,
    }
}

/// The normal force of a touching candidate pair, its shear history turned by `T` first.
#[inline(always)]
fn normal_force<T: Tangential, D: NormalDamping>(
    p: &GrainView<'_>,
    table: &PairTable,
    pair: &[u32; 2],
    geometry: &ContactGeometry,
    history: &mut ContactHistory,
    rule: &StepRule,
) -> NormalForce {
    let (i, j) = (pair[0] as usize, pair[1] as usize);
    T::turn(&mut history.shear, &geometry.normal);
    let kin = pair_kinematics(p, i, j);
    let params = table.get(p.species[i] as usize, p.species[j] as usize);
    let vn_free = if rule.implicit_dt > 0.0 { (p.velocity_free[i] - p.velocity_free[j]).dot(&geometry.normal) } else { 0.0 };
    hertz_normal::<D>(params, geometry, &kin, vn_free, history, rule.implicit_dt)
}

/// The contact of a candidate pair, if it exerts a force, handed to `emit`; `normal` is
/// its normal force if it touches ([`normal_force`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn emit_contact<T: Tangential, D: NormalDamping, const ENERGY: bool, const EDGE: bool>(
    p: &GrainView<'_>,
    table: &PairTable,
    pair: &[u32; 2],
    c: &Candidate,
    geometry: &ContactGeometry,
    normal: NormalForce,
    history: &mut ContactHistory,
    (_, rule, _): Rules<'_>,
    emit: &mut impl FnMut(PairContact),
) {
    let (i, j) = (pair[0] as usize, pair[1] as usize);
    let (touching, delta) = (c.touching, geometry.delta);
    let kin = pair_kinematics(p, i, j);
    let end = end_kinematics::<ENERGY>(p, i, j, &kin);
    let params = table.get(p.species[i] as usize, p.species[j] as usize);
    let edge = Edge { delta, vn: if EDGE { (kin.v_i - kin.v_j).dot(&geometry.normal) } else { 0.0 }, touched: c.touched, dt: rule.dt };
    let mut out = if touching {
        let shear_dt = if EDGE { shear_time(edge) } else { rule.dt };
        hertz_mindlin::<T, ENERGY>(params, geometry, &kin, &end, normal, history, shear_dt)
    } else {
        ContactOutput::default()
    };
    if EDGE {
        add_edge::<D>(&mut out, params, geometry.reff, geometry.meff, &geometry.normal, edge);
    }
    close_contact::<ENERGY>(&mut out, history, &end, &geometry.normal, geometry.meff, rule.dt);
    if !touching {
        // Only the release correction acted: the contact has ended.
        *history = ContactHistory::default();
        if out.force == Vec3::zeros() {
            return;
        }
    }
    emit(PairContact {
        i: pair[0],
        j: pair[1],
        force: out.force,
        torque: [out.torque_i, out.torque_j],
        damping: geometry.normal * out.damping,
        dissipation: out.dissipation,
    });
}

/// The half-step velocities of a pair, as the force pass sees them.
#[inline(always)]
fn pair_kinematics(p: &GrainView<'_>, i: usize, j: usize) -> Kinematics {
    Kinematics { v_i: p.velocity[i], omega_i: p.omega[i], v_j: p.velocity[j], omega_j: p.omega[j] }
}

/// The end-of-step velocities of a pair predicted by the kick, read only for the energy
/// tally.
#[inline(always)]
fn end_kinematics<const ENERGY: bool>(p: &GrainView<'_>, i: usize, j: usize, kin: &Kinematics) -> Kinematics {
    if !ENERGY {
        return *kin;
    }
    Kinematics { v_i: p.velocity_end[i], omega_i: p.omega_end[i], v_j: p.velocity_end[j], omega_j: p.omega_end[j] }
}


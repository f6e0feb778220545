//! Verlet pair list in compressed rows, with per-pair shear history.

use std::collections::HashMap;

use rayon::prelude::*;

use super::cell_list::CellGrid;
use crate::boundary::Domain;
use crate::contact::ContactHistory;
use crate::state::{Particles, Vec3, NO_BODY};

/// Add the pairs (i, j > i) within the cut-off of grain `i` from the slot ranges `runs` of
/// the cells around its cell (ascending, so that the pairs come out in `j` order); `WRAP`
/// when those cells reach across a periodic boundary.
#[inline(always)]
fn pairs_of<const WRAP: bool>(i: usize, runs: &[[u32; 2]], parts: &Particles, domain: &Domain, skin: f64, pairs: &mut Vec<[u32; 2]>) {
    let xi = parts.position[i];
    let reach_i = parts.radius[i] + skin;
    let body_i = parts.body[i];
    for run in runs {
        // Grains are sorted by cell, so the slots up to i hold no partner.
        for j in (run[0] as usize).max(i + 1)..run[1] as usize {
            if body_i != NO_BODY && body_i == parts.body[j] {
                continue;
            }
            let d = if WRAP { domain.minimum_image(xi - parts.position[j]) } else { xi - parts.position[j] };
            let cut = reach_i + parts.radius[j];
            if d.norm_squared() < cut * cut {
                pairs.push([i as u32, j as u32]);
            }
        }
    }
}

/// The slot ranges of the grains in `cells` (ascending), neighbouring cells merged into
/// one range: a cell's neighbours along x are consecutive cells, so a neighbourhood is
/// about nine ranges instead of 27 (each range ends a loop, a branch the processor
/// mispredicts). At most 27 ranges, in `runs`; returns how many.
fn slot_runs(cells: &[u32], cell_start: &[u32], runs: &mut [[u32; 2]; 27]) -> usize {
    let mut len = 0;
    let mut last_cell = u32::MAX;
    for &cell in cells {
        let range = [cell_start[cell as usize], cell_start[cell as usize + 1]];
        if len > 0 && last_cell.wrapping_add(1) == cell {
            runs[len - 1][1] = range[1];
        } else {
            runs[len] = range;
            len += 1;
        }
        last_cell = cell;
    }
    len
}

/// The periodic shifts a pair can need: `shift[code]` with `code = 9 k_z + 3 k_y + k_x`,
/// each `k` 0, 1 or 2 for a shift of -L, 0 or +L along its axis.
#[derive(Debug, Clone, Default)]
pub struct PeriodicShifts {
    shift: Vec<Vec3>,
}

impl PeriodicShifts {
    fn of(domain: &Domain) -> Self {
        let l = domain.hi - domain.lo;
        let along = |a: usize, k: usize| [-l[a], 0.0, l[a]][k];
        let shift = (0..27).map(|code| Vec3::new(along(0, code % 3), along(1, (code / 3) % 3), along(2, code / 9))).collect();
        Self { shift }
    }

    #[inline(always)]
    pub fn get(&self, code: u8) -> &Vec3 {
        &self.shift[code as usize]
    }
}

/// Minimum-image shift code of each pair at positions `x` (empty without periodic axes).
/// The shift of a pair is exactly -L, 0 or +L along each axis: `minimum_image(d) - d`
/// subtracts L from an `L/2 < d < 2L`, which is exact (Sterbenz), so the codes give the
/// same bits as the shifts themselves at a twenty-fourth of their memory.
fn periodic_images(pairs: &[[u32; 2]], x: &[Vec3], domain: &Domain) -> Vec<u8> {
    if !domain.any_periodic() {
        return Vec::new();
    }
    pairs.par_iter().map(|p| shift_code(domain, x[p[0] as usize] - x[p[1] as usize])).collect()
}

/// The code of the minimum-image shift of a pair separated by `d` (see [`PeriodicShifts`]).
fn shift_code(domain: &Domain, d: Vec3) -> u8 {
    let shift = domain.minimum_image(d) - d;
    let k = |a: usize| -> u8 {
        if shift[a] == 0.0 {
            1
        } else if shift[a] < 0.0 {
            0
        } else {
            2
        }
    };
    let l = domain.hi - domain.lo;
    debug_assert!((0..3).all(|a| shift[a] == 0.0 || shift[a].abs() == l[a]), "inexact shift {shift:?}");
    k(0) + 3 * k(1) + 9 * k(2)
}

/// Contact histories keyed by the tags of the two grains, so that they survive rebuilds
/// and re-sorting.
pub type HistoryMemory = HashMap<(u32, u32), ContactHistory>;

#[inline]
fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b { (a, b) } else { (b, a) }
}

/// Half pair list: every candidate pair once, `pairs[k] = [i, j]` with `i < j`
/// (internal slots), sorted by `i` then `j`.
#[derive(Debug, Clone, Default)]
pub struct PairList {
    pub pairs: Vec<[u32; 2]>,
    /// History of each pair: shear displacement and last normal force (zero when not in
    /// contact).
    pub history: Vec<ContactHistory>,
    /// Periodic shift of each pair, `x_i - x_j + shifts.get(image[k])` being the minimum
    /// image: fixed between builds (positions are wrapped at a build and move less than half
    /// a skin until the next), so the pair pass needs no minimum-image arithmetic. Empty
    /// when no axis is periodic.
    pub image: Vec<u8>,
    pub shifts: PeriodicShifts,
}

impl PairList {
    /// Find all pairs closer than `R_i + R_j + skin`, excluding grains of the same rigid body.
    /// Particles must be sorted by cell (`cell_start` is the CSR of the sorted cells).
    pub fn build(parts: &Particles, domain: &Domain, grid: &CellGrid, cell_start: &[u32], skin: f64) -> Self {
        // Work in blocks of cells: the neighbourhood of a cell is found once for all its grains.
        const CELLS_PER_TASK: usize = 64;
        let n_cells = grid.n_cells();
        let rows: Vec<Vec<[u32; 2]>> = (0..n_cells.div_ceil(CELLS_PER_TASK))
            .into_par_iter()
            .map(|block| {
                let (mut pairs, mut ranges) = (Vec::new(), [[0u32; 2]; 27]);
                for cell in block * CELLS_PER_TASK..((block + 1) * CELLS_PER_TASK).min(n_cells) {
                    let (first, last) = (cell_start[cell] as usize, cell_start[cell + 1] as usize);
                    if first == last {
                        continue;
                    }
                    let count = slot_runs(&grid.around(cell), cell_start, &mut ranges);
                    let runs = &ranges[..count];
                    let wraps = grid.wraps(cell);
                    for i in first..last {
                        if wraps {
                            pairs_of::<true>(i, runs, parts, domain, skin, &mut pairs);
                        } else {
                            pairs_of::<false>(i, runs, parts, domain, skin, &mut pairs);
                        }
                    }
                }
                pairs
            })
            .collect();
        let pairs: Vec<[u32; 2]> = rows.concat();
        let history = vec![ContactHistory::default(); pairs.len()];
        let image = periodic_images(&pairs, &parts.position, domain);
        Self { pairs, history, image, shifts: PeriodicShifts::of(domain) }
    }

    /// The list of a checkpoint: its pairs and histories, with the periodic shifts
    /// recomputed from the positions of the last build (`reference`).
    pub fn from_parts(pairs: Vec<[u32; 2]>, history: Vec<ContactHistory>, reference: &[Vec3], domain: &Domain) -> Self {
        let image = periodic_images(&pairs, reference, domain);
        Self { pairs, history, image, shifts: PeriodicShifts::of(domain) }
    }

    /// Remember the non-zero histories by tag, oriented from the lower tag to the higher.
    pub fn remember(&self, parts: &Particles) -> HistoryMemory {
        self.pairs
            .iter()
            .zip(&self.history)
            .filter(|(_, h)| **h != ContactHistory::default())
            .map(|(p, h)| {
                let (ti, tj) = (parts.tag[p[0] as usize], parts.tag[p[1] as usize]);
                (key(ti, tj), if ti < tj { *h } else { h.flipped() })
            })
            .collect()
    }

    /// Restore histories remembered by [`PairList::remember`]. The shear vector is
    /// attached to the ordered pair (lower internal slot first); a pair whose order flipped
    /// in the re-sort gets the vector negated, since the history is the displacement of i
    /// relative to j.
    /// Only pairs closer than `slack` beyond touching are looked up: a pair that touched at
    /// the last force evaluation has parted by at most the step's travel since.
    pub fn restore(&mut self, parts: &Particles, memory: &HistoryMemory, slack: f64) {
        if memory.is_empty() {
            return;
        }
        let (image, shifts) = (&self.image, &self.shifts);
        self.pairs.par_iter().zip(self.history.par_iter_mut()).enumerate().for_each(|(k, (p, h))| {
            // Only pairs touching or just parted can carry a history (the edge correction
            // of a release needs to know the pair touched), so farther ones skip the look-up.
            let (i, j) = (p[0] as usize, p[1] as usize);
            let d = parts.position[i] - parts.position[j] + image.get(k).map_or_else(Vec3::zeros, |&c| *shifts.get(c));
            let reach = parts.radius[i] + parts.radius[j] + slack;
            if d.norm_squared() >= reach * reach {
                return;
            }
            let (ti, tj) = (parts.tag[i], parts.tag[j]);
            if let Some(v) = memory.get(&key(ti, tj)) {
                *h = if ti < tj { *v } else { v.flipped() };
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stored codes give the shifts `minimum_image(d) - d` bit for bit, for boxes whose
    /// lengths are not round numbers and grains anywhere in them, the faces included.
    #[test]
    fn shift_codes_are_the_exact_minimum_image_shifts() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (lo, hi) in [(-0.0131, 0.0849), (0.1, 0.1 + 1.0 / 3.0), (-7.3e-3, 2.1e-2)] {
            let domain = Domain { lo: Vec3::new(lo, 2.0 * lo, -lo), hi: Vec3::new(hi, 3.0 * hi, 0.7 * hi), periodic: [true, true, true] };
            let shifts = PeriodicShifts::of(&domain);
            let span = domain.hi - domain.lo;
            let mut shifted = 0;
            for trial in 0..20_000 {
                let at = |u: f64, a: usize| match trial % 5 {
                    0 => domain.lo[a],
                    1 => domain.hi[a],
                    _ => domain.lo[a] + u * span[a],
                };
                let (xi, xj) = (Vec3::new(at(uniform(), 0), at(uniform(), 1), at(uniform(), 2)), Vec3::new(uniform(), uniform(), uniform()));
                let xj = domain.lo + xj.component_mul(&span);
                let d = xi - xj;
                let exact = domain.minimum_image(d) - d;
                let code = shift_code(&domain, d);
                assert_eq!(shifts.get(code).map(f64::to_bits), exact.map(f64::to_bits), "d = {d:?}");
                shifted += usize::from(exact != Vec3::zeros());
            }
            assert!(shifted > 5000, "the trials must cross the faces: {shifted}");
        }
    }
}

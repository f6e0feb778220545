//! Verlet pair list in compressed rows, with per-pair shear history.

use std::collections::HashMap;

use rayon::prelude::*;

use super::cell_list::CellGrid;
use crate::boundary::Domain;
use crate::contact::ContactHistory;
use crate::state::{Particles, Vec3, NO_BODY};

/// Add the pairs (i, j > i) within the cut-off of grain `i` from the cells around its
/// cell; `WRAP` when those cells reach across a periodic boundary.
#[inline(always)]
fn pairs_of<const WRAP: bool>(
    i: usize,
    cells: &[u32],
    parts: &Particles,
    domain: &Domain,
    cell_start: &[u32],
    skin: f64,
    pairs: &mut Vec<[u32; 2]>,
) {
    let xi = parts.position[i];
    let reach_i = parts.radius[i] + skin;
    let body_i = parts.body[i];
    for &other in cells {
        let other = other as usize;
        // Grains are sorted by cell, so cells wholly before i hold only j < i.
        let from = (cell_start[other] as usize).max(i + 1);
        for j in from..cell_start[other + 1] as usize {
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

/// Minimum-image shift of each pair at positions `x` (empty without periodic axes).
fn periodic_images(pairs: &[[u32; 2]], x: &[Vec3], domain: &Domain) -> Vec<Vec3> {
    if !domain.any_periodic() {
        return Vec::new();
    }
    pairs
        .par_iter()
        .map(|p| {
            let d = x[p[0] as usize] - x[p[1] as usize];
            domain.minimum_image(d) - d
        })
        .collect()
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
    /// Periodic shift of each pair, `x_i - x_j + image[k]` being the minimum image: fixed
    /// between builds (positions are wrapped at a build and move less than half a skin
    /// until the next), so the pair pass needs no minimum-image arithmetic. Empty when no
    /// axis is periodic.
    pub image: Vec<Vec3>,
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
                let mut pairs = Vec::new();
                for cell in block * CELLS_PER_TASK..((block + 1) * CELLS_PER_TASK).min(n_cells) {
                    let (first, last) = (cell_start[cell] as usize, cell_start[cell + 1] as usize);
                    if first == last {
                        continue;
                    }
                    let cells = grid.around(cell);
                    for i in first..last {
                        if grid.wraps(cell) {
                            pairs_of::<true>(i, cells, parts, domain, cell_start, skin, &mut pairs);
                        } else {
                            pairs_of::<false>(i, cells, parts, domain, cell_start, skin, &mut pairs);
                        }
                    }
                }
                pairs
            })
            .collect();
        let pairs: Vec<[u32; 2]> = rows.concat();
        let history = vec![ContactHistory::default(); pairs.len()];
        let image = periodic_images(&pairs, &parts.position, domain);
        Self { pairs, history, image }
    }

    /// The list of a checkpoint: its pairs and histories, with the periodic shifts
    /// recomputed from the positions of the last build (`reference`).
    pub fn from_parts(pairs: Vec<[u32; 2]>, history: Vec<ContactHistory>, reference: &[Vec3], domain: &Domain) -> Self {
        let image = periodic_images(&pairs, reference, domain);
        Self { pairs, history, image }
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
        let image = &self.image;
        self.pairs.par_iter().zip(self.history.par_iter_mut()).enumerate().for_each(|(k, (p, h))| {
            // Only pairs touching or just parted can carry a history (the edge correction
            // of a release needs to know the pair touched), so farther ones skip the look-up.
            let (i, j) = (p[0] as usize, p[1] as usize);
            let d = parts.position[i] - parts.position[j] + image.get(k).copied().unwrap_or_else(Vec3::zeros);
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

//! Verlet pair list in compressed rows, with per-pair shear history.

use std::collections::HashMap;

use rayon::prelude::*;

use super::cell_list::CellGrid;
use crate::boundary::Domain;
use crate::state::{Particles, Vec3, NO_BODY};

/// Tangential histories keyed by the tags of the two grains, so that they survive
/// rebuilds and re-sorting.
pub type ShearMemory = HashMap<(u32, u32), Vec3>;

#[inline]
fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b { (a, b) } else { (b, a) }
}

/// Half pair list: every candidate pair once, `pairs[k] = [i, j]` with `i < j`
/// (internal slots), grouped by `i`.
#[derive(Debug, Clone, Default)]
pub struct PairList {
    pub pairs: Vec<[u32; 2]>,
    /// Shear displacement of each pair (zero when not in contact).
    pub shear: Vec<Vec3>,
    /// `first[i]..first[i+1]` are the pairs whose first member is `i`.
    pub first: Vec<u32>,
    /// `second_start[j]..second_start[j+1]` index `second_pairs`, the pairs whose second member is `j`.
    pub second_start: Vec<u32>,
    pub second_pairs: Vec<u32>,
}

impl PairList {
    /// Find all pairs closer than `R_i + R_j + skin`, excluding grains of the same rigid body.
    /// Particles must be sorted by cell (`cell_start` is the CSR of the sorted cells).
    pub fn build(parts: &Particles, domain: &Domain, grid: &CellGrid, cell_start: &[u32], skin: f64) -> Self {
        let n = parts.len();
        let chunk = 256;
        let rows: Vec<(Vec<u32>, Vec<[u32; 2]>)> = (0..n.div_ceil(chunk))
            .into_par_iter()
            .map(|c| {
                let mut counts = Vec::with_capacity(chunk);
                let mut pairs = Vec::new();
                let mut cells = Vec::with_capacity(27);
                for i in c * chunk..((c + 1) * chunk).min(n) {
                    let before = pairs.len();
                    let xi = parts.position[i];
                    grid.neighbourhood(grid.coords(&xi), &mut cells);
                    let start = pairs.len();
                    for &cell in &cells {
                        for j in cell_start[cell] as usize..cell_start[cell + 1] as usize {
                            if j <= i || (parts.body[i] != NO_BODY && parts.body[i] == parts.body[j]) {
                                continue;
                            }
                            let d = domain.minimum_image(xi - parts.position[j]);
                            let cut = parts.radius[i] + parts.radius[j] + skin;
                            if d.norm_squared() < cut * cut {
                                pairs.push([i as u32, j as u32]);
                            }
                        }
                    }
                    // A fixed order within a row, independent of how cells were visited.
                    pairs[start..].sort_unstable_by_key(|p| p[1]);
                    counts.push((pairs.len() - before) as u32);
                }
                (counts, pairs)
            })
            .collect();
        let mut first = Vec::with_capacity(n + 1);
        first.push(0u32);
        let mut pairs = Vec::new();
        for (counts, p) in rows {
            for c in counts {
                first.push(first.last().unwrap() + c);
            }
            pairs.extend(p);
        }
        let (second_start, second_pairs) = reverse_index(&pairs, n);
        let shear = vec![Vec3::zeros(); pairs.len()];
        Self { pairs, shear, first, second_start, second_pairs }
    }

    /// Remember the non-zero histories by tag, oriented from the lower tag to the higher.
    pub fn remember(&self, parts: &Particles) -> ShearMemory {
        self.pairs
            .iter()
            .zip(&self.shear)
            .filter(|(_, s)| **s != Vec3::zeros())
            .map(|(p, s)| {
                let (ti, tj) = (parts.tag[p[0] as usize], parts.tag[p[1] as usize]);
                (key(ti, tj), if ti < tj { *s } else { -*s })
            })
            .collect()
    }

    /// Restore histories remembered by [`PairList::remember`]. The shear vector is
    /// attached to the ordered pair (lower internal slot first); a pair whose order flipped
    /// in the re-sort gets the vector negated, since the history is the displacement of i
    /// relative to j.
    pub fn restore(&mut self, parts: &Particles, memory: &ShearMemory) {
        if memory.is_empty() {
            return;
        }
        for (p, s) in self.pairs.iter().zip(self.shear.iter_mut()) {
            let (ti, tj) = (parts.tag[p[0] as usize], parts.tag[p[1] as usize]);
            if let Some(v) = memory.get(&key(ti, tj)) {
                *s = if ti < tj { *v } else { -*v };
            }
        }
    }

    /// Rebuild the compressed rows from `pairs` alone (used when loading a checkpoint).
    pub fn from_pairs(pairs: Vec<[u32; 2]>, shear: Vec<Vec3>, n: usize) -> Self {
        let mut first = vec![0u32; n + 1];
        for p in &pairs {
            first[p[0] as usize + 1] += 1;
        }
        for i in 0..n {
            first[i + 1] += first[i];
        }
        let (second_start, second_pairs) = reverse_index(&pairs, n);
        Self { pairs, shear, first, second_start, second_pairs }
    }
}

/// Compressed rows of the pairs in which each particle is the second member, in pair order.
fn reverse_index(pairs: &[[u32; 2]], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for p in pairs {
        start[p[1] as usize + 1] += 1;
    }
    for j in 0..n {
        start[j + 1] += start[j];
    }
    let mut fill = start.clone();
    let mut index = vec![0u32; pairs.len()];
    for (k, p) in pairs.iter().enumerate() {
        let j = p[1] as usize;
        index[fill[j] as usize] = k as u32;
        fill[j] += 1;
    }
    (start, index)
}

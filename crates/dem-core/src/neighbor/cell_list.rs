//! A uniform grid of cells covering the domain, with cells at least as large as the
//! interaction range, used both to sort particles spatially and to find pair candidates.

use crate::boundary::Domain;
use crate::state::Vec3;

/// Upper bound of cells per particle: more cells than this only cost memory and time.
const MAX_CELLS_PER_PARTICLE: usize = 4;

#[derive(Debug, Clone)]
pub struct CellGrid {
    lo: Vec3,
    inv_size: Vec3,
    pub dims: [usize; 3],
    periodic: [bool; 3],
    /// Compressed rows of the distinct cells around each cell (itself included), in
    /// increasing order: visiting them in that order visits particles in slot order.
    around_start: Vec<u32>,
    around: Vec<u32>,
    /// Whether a cell's neighbourhood reaches across a periodic boundary (only those
    /// cells need minimum-image distances).
    wraps: Vec<bool>,
}

impl CellGrid {
    /// A grid over `domain` whose cells are no smaller than `range` along any axis.
    pub fn new(domain: &Domain, range: f64, n_particles: usize) -> Self {
        let len = domain.length();
        let mut size = range;
        loop {
            let dims = Self::dims_for(&len, size);
            if dims.iter().product::<usize>() <= MAX_CELLS_PER_PARTICLE * n_particles.max(16) {
                let mut grid = Self {
                    lo: domain.lo,
                    inv_size: Vec3::new(dims[0] as f64 / len[0], dims[1] as f64 / len[1], dims[2] as f64 / len[2]),
                    dims,
                    periodic: domain.periodic,
                    around_start: vec![0],
                    around: Vec::new(),
                    wraps: Vec::new(),
                };
                grid.tabulate_neighbourhoods();
                return grid;
            }
            size *= 1.25;
        }
    }

    fn dims_for(len: &Vec3, size: f64) -> [usize; 3] {
        [0, 1, 2].map(|a| ((len[a] / size).floor() as usize).clamp(1, 1 << 20))
    }

    pub fn n_cells(&self) -> usize {
        self.dims.iter().product()
    }

    /// Cell coordinates of a position, clamped into the grid.
    #[inline]
    pub fn coords(&self, x: &Vec3) -> [usize; 3] {
        [0, 1, 2].map(|a| {
            let c = ((x[a] - self.lo[a]) * self.inv_size[a]).floor();
            (c.max(0.0) as usize).min(self.dims[a] - 1)
        })
    }

    #[inline]
    pub fn linear(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    #[inline]
    pub fn cell_of(&self, x: &Vec3) -> usize {
        self.linear(self.coords(x))
    }

    /// The distinct cells adjacent to (and including) cell `cell`, in increasing order.
    #[inline]
    pub fn around(&self, cell: usize) -> &[u32] {
        &self.around[self.around_start[cell] as usize..self.around_start[cell + 1] as usize]
    }

    /// Whether the neighbourhood of `cell` reaches across a periodic boundary.
    pub fn wraps(&self, cell: usize) -> bool {
        self.wraps[cell]
    }

    fn tabulate_neighbourhoods(&mut self) {
        let mut cells = Vec::with_capacity(27);
        for z in 0..self.dims[2] {
            for y in 0..self.dims[1] {
                for x in 0..self.dims[0] {
                    let c = [x, y, z];
                    // A neighbour index outside the grid on a periodic axis is an image.
                    let wraps = (0..3).any(|a| self.periodic[a] && (c[a] == 0 || c[a] + 1 == self.dims[a]));
                    self.wraps.push(wraps);
                    self.neighbourhood(c, &mut cells);
                    cells.sort_unstable();
                    self.around.extend(cells.iter().map(|&c| c as u32));
                    self.around_start.push(self.around.len() as u32);
                }
            }
        }
    }

    /// The distinct cells adjacent to (and including) `c`, periodic images folded in.
    fn neighbourhood(&self, c: [usize; 3], out: &mut Vec<usize>) {
        out.clear();
        let axis = |a: usize| -> Vec<usize> {
            let d = self.dims[a] as isize;
            let mut v: Vec<usize> = (-1isize..=1)
                .filter_map(|o| {
                    let k = c[a] as isize + o;
                    if (0..d).contains(&k) {
                        Some(k as usize)
                    } else if self.periodic[a] {
                        Some(k.rem_euclid(d) as usize)
                    } else {
                        None
                    }
                })
                .collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        let (xs, ys, zs) = (axis(0), axis(1), axis(2));
        for &z in &zs {
            for &y in &ys {
                for &x in &xs {
                    out.push(self.linear([x, y, z]));
                }
            }
        }
    }
}

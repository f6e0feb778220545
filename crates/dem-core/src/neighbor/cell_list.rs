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
}

impl CellGrid {
    /// A grid over `domain` whose cells are no smaller than `range` along any axis.
    pub fn new(domain: &Domain, range: f64, n_particles: usize) -> Self {
        let len = domain.length();
        let mut size = range;
        loop {
            let dims = Self::dims_for(&len, size);
            if dims.iter().product::<usize>() <= MAX_CELLS_PER_PARTICLE * n_particles.max(16) {
                return Self {
                    lo: domain.lo,
                    inv_size: Vec3::new(dims[0] as f64 / len[0], dims[1] as f64 / len[1], dims[2] as f64 / len[2]),
                    dims,
                    periodic: domain.periodic,
                };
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

    /// The distinct cells adjacent to (and including) cell `cell`, periodic images folded
    /// in, in increasing order: visiting them in that order visits grains in slot order.
    /// Found when asked rather than tabulated: a table of 27 neighbours per cell cost more
    /// memory than the grains' own state in a tall, sparsely filled box.
    pub fn around(&self, cell: usize) -> Neighbourhood {
        let c = self.unlinear(cell);
        let axis = |a: usize| -> ([usize; 3], usize) {
            let d = self.dims[a] as isize;
            let mut v = [0usize; 3];
            let mut len = 0;
            for o in -1isize..=1 {
                let k = c[a] as isize + o;
                let k = if (0..d).contains(&k) {
                    k
                } else if self.periodic[a] {
                    k.rem_euclid(d)
                } else {
                    continue;
                };
                v[len] = k as usize;
                len += 1;
            }
            // A periodic axis of one or two cells meets the same cell twice.
            v[..len].sort_unstable();
            let mut distinct = 0;
            for k in 0..len {
                if distinct == 0 || v[k] != v[distinct - 1] {
                    v[distinct] = v[k];
                    distinct += 1;
                }
            }
            (v, distinct)
        };
        let ((xs, nx), (ys, ny), (zs, nz)) = (axis(0), axis(1), axis(2));
        let mut out = Neighbourhood { cells: [0; 27], len: 0 };
        // z, y and x each ascending: the linear indices come out ascending.
        for &z in &zs[..nz] {
            for &y in &ys[..ny] {
                for &x in &xs[..nx] {
                    out.cells[out.len] = self.linear([x, y, z]) as u32;
                    out.len += 1;
                }
            }
        }
        out
    }

    /// Whether the neighbourhood of `cell` reaches across a periodic boundary (only those
    /// cells need minimum-image distances).
    pub fn wraps(&self, cell: usize) -> bool {
        let c = self.unlinear(cell);
        (0..3).any(|a| self.periodic[a] && (c[a] == 0 || c[a] + 1 == self.dims[a]))
    }

    fn unlinear(&self, cell: usize) -> [usize; 3] {
        let [dx, dy, _] = self.dims;
        [cell % dx, (cell / dx) % dy, cell / (dx * dy)]
    }
}

/// The cells around a cell (at most 27), see [`CellGrid::around`].
#[derive(Debug, Clone, Copy)]
pub struct Neighbourhood {
    cells: [u32; 27],
    len: usize,
}

impl std::ops::Deref for Neighbourhood {
    type Target = [u32];

    fn deref(&self) -> &[u32] {
        &self.cells[..self.len]
    }
}

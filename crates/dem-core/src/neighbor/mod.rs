//! Neighbour search: a cell list that also sorts particles spatially, and a Verlet pair
//! list with a skin whose tangential histories survive rebuilds and re-sorting.

mod cell_list;
mod verlet;

pub use cell_list::CellGrid;
pub use verlet::{HistoryMemory, PairList, PeriodicShifts};

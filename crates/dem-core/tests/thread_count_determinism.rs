//! Results are bitwise identical for any thread count (README): a vibrated frictional heap
//! run with 1, 2, 3, 4 and 7 threads. The heap is sized so that every parallel pass splits
//! unevenly: 2600 grains (not a multiple of the particle passes' minimum piece, 1024), and
//! more than two pair chunks of 512 (contact/pairs.rs), the last one partial; and a
//! larger heap whose pair list spans more than two of the parallel pass's rounds of 64 chunks.

mod common;

use common::{assert_bitwise, heap};
use dem_core::System;

const PAIR_CHUNK: usize = 512;
const PARTICLE_MIN_LEN: usize = 1024;
const PAIR_ROUND: usize = 64 * PAIR_CHUNK;

fn run(threads: usize) -> System {
    run_heap((13, 10, 20), 300, threads)
}

fn run_heap((nx, ny, nz): (usize, usize, usize), steps: u64, threads: usize) -> System {
    let mut s = System::new(heap(nx, ny, nz, threads)).unwrap();
    s.run(steps).unwrap();
    s
}

#[test]
fn any_thread_count_gives_the_same_bits() {
    let one = run(1);
    let reference = one.snapshot();
    assert!(!one.len().is_multiple_of(PARTICLE_MIN_LEN) && one.len() > 2 * PARTICLE_MIN_LEN);
    let pairs = reference.pairs.len();
    assert!(pairs > 2 * PAIR_CHUNK && !pairs.is_multiple_of(PAIR_CHUNK), "{pairs} listed pairs");
    assert!(one.contact_count() > 100 && one.neighbour_builds() > 1);
    assert!(reference.torque.iter().any(|t| t.norm() > 0.0), "friction must act");
    for threads in [2, 3, 4, 7] {
        let other = run(threads);
        assert_eq!(other.threads(), threads);
        assert_bitwise(&reference, &other.snapshot(), &format!("{threads} threads against 1"));
    }
}

#[test]
fn pair_lists_of_several_rounds_give_the_same_bits() {
    let size = (40, 32, 28);
    let one = run_heap(size, 40, 1);
    let reference = one.snapshot();
    let pairs = reference.pairs.len();
    assert!(pairs > 2 * PAIR_ROUND && !pairs.is_multiple_of(PAIR_ROUND), "{pairs} listed pairs");
    assert!(one.contact_count() > 1000, "{} contacts", one.contact_count());
    for threads in [2, 3] {
        let other = run_heap(size, 40, threads);
        assert_bitwise(&reference, &other.snapshot(), &format!("{threads} threads against 1"));
    }
}

//! Checkpoints continue bitwise (README): a run split in pieces, and a run restored from a
//! snapshot into a freshly built system (with another thread count), equal the
//! uninterrupted run bit for bit.

mod common;

use common::{assert_bitwise, heap};
use dem_core::System;

#[test]
fn split_and_restored_runs_equal_the_uninterrupted_run() {
    let mut whole = System::new(heap(10, 8, 10, 1)).unwrap();
    whole.run(400).unwrap();

    let mut split = System::new(heap(10, 8, 10, 1)).unwrap();
    for piece in [1, 119, 80, 200] {
        split.run(piece).unwrap();
    }
    assert_bitwise(&whole.snapshot(), &split.snapshot(), "run in pieces");

    let mut first = System::new(heap(10, 8, 10, 2)).unwrap();
    first.run(150).unwrap();
    let snap = first.snapshot();
    let mut restored = System::new(heap(10, 8, 10, 3)).unwrap();
    restored.restore(&snap).unwrap();
    assert_bitwise(&snap, &restored.snapshot(), "restored state");
    restored.run(250).unwrap();
    assert_bitwise(&whole.snapshot(), &restored.snapshot(), "restored run");
}

"""Determinism and history bookkeeping (issue 2).

* 1, 2, 3, 4 and 7 threads, and one run against the same run split in two, give bitwise
  equal states. N = 2600 grains and about 4800 listed pairs, so that every parallel pass
  really splits, and unevenly: the particle passes in pieces of at least 1024 grains
  (integrate.rs, wall/pass.rs MIN_LEN; 2600 is not a multiple), the pair pass in fixed
  chunks of 2048 pairs (contact/pairs.rs CHUNK), three here, the last one partial, shared
  among 2, 4 or 7 threads unevenly;
* tangential history survives neighbour rebuilds and re-sorting: a frictional packing under
  slow shear gives the same forces and trajectories over 200 steps, within 1e-10 relative,
  with ``rebuild="always"`` (rebuilt and re-sorted every step) and ``rebuild="auto"``;
* snapshot() -> restore() into a freshly built system continues bitwise identically.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granrust import PlaneWall, SineMotion, System
from granrust.system import STEEL_STEEL, STEEL_WALL
from helpers_core import R, RHO, fcc_lattice

FIELDS = ("position", "unwrapped_position", "velocity", "omega", "force", "torque")


def state(s: System) -> dict:
    return {k: np.array(getattr(s, k)) for k in FIELDS}


def assert_bitwise(a: dict, b: dict):
    for k in FIELDS:
        assert np.array_equal(a[k], b[k]), f"{k} differs: max {np.abs(a[k] - b[k]).max():.3e}"


def heap(threads: int = 0) -> System:
    """2600 frictional grains on a jittered cubic lattice (spacing 2.05 R, so that most
    lattice neighbours are within the list's reach) over a vibrated floor, under gravity."""
    rng = np.random.default_rng(3)
    n_side = (13, 10, 20)
    spacing = 2.05 * R
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in n_side], indexing="ij"), -1).reshape(-1, 3)
    pos = (grid + 0.5) * spacing + rng.uniform(-0.02, 0.02, grid.shape) * R
    vel = rng.normal(0, 0.3, pos.shape)
    lx, ly = n_side[0] * spacing, n_side[1] * spacing
    floor = PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), params=STEEL_WALL, driven=True)
    return System(pos, R * rng.uniform(0.9, 1.0, len(pos)), contacts=STEEL_STEEL, velocities=vel,
                  densities=RHO, walls=[floor], drive=SineMotion.from_gamma(30.0, 200.0), domain=((0, 0, -0.001), (lx, ly, 0.2)),
                  periodic=(True, True, False), threads=threads)


THREADS = (1, 2, 3, 4, 7)
HEAP_STEPS = 300
PAIR_CHUNK = 2048       # contact/pairs.rs CHUNK
PARTICLE_MIN_LEN = 1024  # integrate.rs MIN_LEN


@pytest.fixture(scope="module")
def heap_runs() -> dict:
    runs = {}
    for threads in THREADS:
        runs[threads] = heap(threads=threads)
        runs[threads].run(HEAP_STEPS)
    split = heap(threads=2)
    split.run(120)
    split.run(HEAP_STEPS - 120)
    runs["split"] = split
    return runs


def test_the_heap_splits_every_parallel_pass_unevenly(heap_runs):
    one = heap_runs[1]
    pairs = len(one.snapshot().pairs)
    print(f"\nheap N={one.n}: listed pairs {pairs} ({pairs / PAIR_CHUNK:.2f} chunks), contacts "
          f"{one.contact_count()}, neighbour builds {one.neighbour_builds}")
    assert one.n > 2 * PARTICLE_MIN_LEN and one.n % PARTICLE_MIN_LEN != 0
    assert pairs > 2 * PAIR_CHUNK and pairs % PAIR_CHUNK != 0
    assert one.contact_count() > 100 and one.neighbour_builds > 1
    assert np.any(one.torque != 0)


@pytest.mark.parametrize("threads", THREADS[1:])
def test_thread_count_does_not_change_results(heap_runs, threads):
    assert heap_runs[threads].step == HEAP_STEPS
    assert_bitwise(state(heap_runs[1]), state(heap_runs[threads]))


def test_split_run_equals_single_run(heap_runs):
    split = heap_runs["split"]
    assert split.step == HEAP_STEPS
    assert_bitwise(state(heap_runs[2]), state(split))


def test_steps_taken_one_call_at_a_time_equal_one_call():
    """Within one call to run(), a step's second half kick and the next step's first are one
    sweep over the grains (system.rs `steps`); a call of one step does both sweeps. The heap
    and the vane in its vibrated cylinder (a rigid body among the grains), 40 steps in one
    call against 40 calls of one step: bitwise equal."""
    from granrust.scenefile import build, load

    vane = Path(__file__).resolve().parents[1] / "examples" / "vane.toml"
    for make in (lambda: heap(threads=1), lambda: build(load(vane), threads=1).system):
        whole, stepped = make(), make()
        start = whole.velocity.copy()
        whole.run(40)
        for _ in range(40):
            stepped.run(1)
        assert stepped.step == whole.step == 40
        assert np.any(whole.velocity != start)
        assert_bitwise(state(whole), state(stepped))


def sheared_packing(rebuild: str) -> System:
    """A compressed frictional FCC packing (overlaps 0.6 % of R, 12 contacts per grain),
    periodic on all axes, with a shear flow v_x = gdot (z - L/2) (0.3 m/s at the faces)."""
    rng = np.random.default_rng(5)
    nc = (3, 3, 3)
    a = np.sqrt(2) * 2 * R * (1 - 0.003)  # nearest-neighbour distance 2R(1 - 0.003)
    pos = fcc_lattice(nc, a)
    box = np.array(nc) * a
    vel = np.zeros_like(pos)
    vel[:, 0] = 0.6 * (pos[:, 2] / box[2] - 0.5)
    vel += rng.normal(0, 0.01, pos.shape)
    return System(pos, R, contacts=STEEL_STEEL, velocities=vel, densities=RHO, gravity=(0.0, 0.0, 0.0),
                  domain=((0, 0, 0), tuple(box)), periodic=(True,) * 3, rebuild=rebuild,
                  skin=0.01 * R)  # a thin skin, so that "auto" rebuilds (and re-sorts) often


def test_history_survives_rebuilds_and_resorting():
    auto, always = sheared_packing("auto"), sheared_packing("always")
    worst_f = worst_x = 0.0
    for _ in range(200):
        auto.run(1)
        always.run(1)
        fa, fb = auto.force, always.force
        ta, tb = auto.torque, always.torque
        xa, xb = auto.unwrapped_position, always.unwrapped_position
        scale_f = np.abs(fb).max()
        worst_f = max(worst_f, np.abs(fa - fb).max() / scale_f, np.abs(ta - tb).max() / np.abs(tb).max())
        worst_x = max(worst_x, np.abs(xa - xb).max() / R)
    e_t = always.elastic_energy()[1]
    print(f"\nsheared packing N={auto.n}: builds auto {auto.neighbour_builds}, always {always.neighbour_builds}; "
          f"contacts {always.contact_count()}, tangential spring energy {e_t:.2e} J; "
          f"max rel. difference: forces/torques {worst_f:.2e}, positions {worst_x:.2e}")
    assert always.neighbour_builds >= 200
    assert 2 < auto.neighbour_builds < 150       # auto did rebuild (and re-sort) in between
    assert always.contact_count() > 100 and e_t > 0 and np.abs(always.torque).max() > 0
    assert worst_f < 1e-10
    assert worst_x < 1e-10


def test_snapshot_restore_into_fresh_system_is_bitwise():
    a = sheared_packing("auto")
    a.run(100)
    snap = a.snapshot()
    a.run(100)
    b = sheared_packing("auto")
    b.restore(snap)
    assert b.step == 100
    b.run(100)
    assert b.step == a.step == 200
    assert_bitwise(state(a), state(b))
    assert a.elastic_energy() == b.elastic_energy()


def test_a_pickled_or_rebuilt_snapshot_restores_bitwise():
    """A snapshot travels as its arrays (pickle, for dask workers; ``from_arrays``, for run
    files): restored from either, the run continues as from the snapshot itself."""
    import pickle

    from granrust import _core

    a = sheared_packing("auto")
    a.run(100)
    snap = a.snapshot()
    a.run(100)
    for copy in (pickle.loads(pickle.dumps(snap)), _core.Snapshot.from_arrays(snap.to_arrays())):
        assert np.array_equal(copy.shear, snap.shear) and len(copy.pairs) == len(snap.pairs) > 0
        b = sheared_packing("auto")
        b.restore(copy)
        b.run(100)
        assert_bitwise(state(a), state(b))


def test_snapshot_from_bad_arrays_names_the_field():
    from granrust import SceneError, _core

    a = sheared_packing("auto")
    arrays = a.snapshot().to_arrays()
    for key, value, message in [("pairs", np.zeros((3, 3), dtype=np.uint32), r"pairs must be a uint32 \(P, 2\) array"),
                                ("tag", np.zeros(3), r"tag must be a uint32 array"),
                                ("lid", [1.0], r"lid must be None or 3 floats"),
                                ("normal_force", np.zeros(1), r"1 normal forces .* shear vectors")]:
        with pytest.raises(SceneError, match=message):
            _core.Snapshot.from_arrays({**arrays, key: value})
    del arrays["step"]
    with pytest.raises(SceneError, match="checkpoint is missing 'step'"):
        _core.Snapshot.from_arrays(arrays)
    # the kernel checks that a snapshot fits the system it is loaded into
    small = System(np.zeros((1, 3)), R, gravity=(0.0, 0.0, 0.0))
    with pytest.raises(SceneError, match=r"checkpoint does not match the system: tag has \d+ entries for 1 particles"):
        small.restore(a.snapshot())

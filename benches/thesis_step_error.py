"""Step error of the thesis' own scene: the mean kinetic energy of the vibrated cone-based
cylinder at the thesis' step and at a quarter of it.

2600 grains (table A.1) poured into the cone-based cylinder, then vibrated at 200 Hz,
Gamma = 39.8 (the dense series of sec. 2.1.1). The mean translational kinetic energy over
0.2-1.0 s is measured in four 0.2-s blocks (their spread is the statistical error) at
dt = 1.35e-5 s and dt/4, with granrust's rules and with LAMMPS' (``convention="lammps"``).
Every run starts from the same poured packing.

    python benches/thesis_step_error.py [--duration 1.0] [--grains 2600] [--threads 1]

Prints one line per run and the change of the mean between the two steps, against the
block-to-block standard error.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from granrust.scenes import vibrated_cylinder

THESIS_DT = 1.35e-5


def mean_kinetic_energy(positions: np.ndarray, dt: float, convention: str, args) -> tuple[float, float, float]:
    """Mean translational KE over [0.2 s, duration] in four blocks: (mean, standard error,
    wall seconds)."""
    s = vibrated_cylinder(args.grains, 39.8, 200.0, positions=positions, dt=dt, convention=convention,
                          threads=args.threads, seed=args.seed).system
    sample = max(int(round(1e-3 / dt)), 1)  # every millisecond
    start = time.perf_counter()
    s.run(int(round(0.2 / dt)))
    energies = []
    while s.time < args.duration - 0.5 * sample * dt:
        s.run(sample)
        energies.append(s.kinetic_energy()[0])
    seconds = time.perf_counter() - start
    blocks = np.array([b.mean() for b in np.array_split(np.array(energies), 4)])
    return float(blocks.mean()), float(blocks.std(ddof=1) / 2.0), seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grains", type=int, default=2600)
    parser.add_argument("--duration", type=float, default=1.0, help="seconds of vibration (the mean is over 0.2 s to this)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--conventions", default="granrust,lammps")
    args = parser.parse_args(argv)
    positions = vibrated_cylinder(args.grains, 39.8, 200.0, drive="static", seed=args.seed, threads=args.threads).system.position
    print(f"{args.grains} grains poured; vibrated at 200 Hz, Gamma = 39.8; mean KE over 0.2-{args.duration} s")
    for convention in args.conventions.split(","):
        results = {}
        for dt in (THESIS_DT, THESIS_DT / 4):
            mean, error, seconds = mean_kinetic_energy(positions, dt, convention, args)
            results[dt] = (mean, error)
            print(f"{convention:9s} dt = {dt:.4e} s: <KE> = {mean:.5e} J +- {error:.1e} ({seconds:.0f} s)", flush=True)
        (coarse, e1), (fine, e2) = results[THESIS_DT], results[THESIS_DT / 4]
        print(f"{convention:9s} change dt -> dt/4: {fine / coarse - 1:+.2%} (statistical error {np.hypot(e1, e2) / coarse:.2%})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

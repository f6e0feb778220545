"""Run the periodic box of `lammps_box.py` (granrust only) for a given number of steps: the
workload of the instruction counts in benches/README.md.

    valgrind --tool=callgrind python benches/gas_steps.py --convention lammps --steps 1000

It runs 500 steps of melting, then ``--steps`` more, on one thread.
"""
from __future__ import annotations

import argparse

import granrust as gr
from granrust.scenes import fcc_box, gaussian_velocities
from granrust.system import STEEL_STEEL


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--convention", choices=["lammps", "granrust"], default="granrust")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--cells", type=int, default=9, help="FCC cells per side (4 cells^3 grains)")
    parser.add_argument("--phi", type=float, default=0.6)
    args = parser.parse_args(argv)
    packing = fcc_box(args.cells, 0.002, args.phi)
    system = gr.System(positions=packing.positions, radii=0.002, densities=8000.0, contacts=STEEL_STEEL,
                       velocities=gaussian_velocities(len(packing.positions), 0.5, seed=1), gravity=(0.0, 0.0, 0.0),
                       domain=((0.0, 0.0, 0.0), tuple(packing.box)), periodic=(True, True, True), dt=1.35e-5,
                       skin=0.0004, threads=1, convention=args.convention)
    system.run(500 + args.steps)


if __name__ == "__main__":
    main()

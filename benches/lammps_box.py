"""Dense periodic box of steel spheres in granrust and in LAMMPS, side by side.

Both codes start from the same FCC positions (volume fraction 0.6, d = 4 mm) and the same
Gaussian velocities, with the thesis' steel–steel parameters (table A.1) and the same time
step and neighbour skin, on one core each. The script checks that both give the same mean
contact number and kinetic energy after the run and prints particle-steps per second.

    LD_LIBRARY_PATH=$VIRTUAL_ENV/lib python benches/lammps_box.py --cells 9 --steps 2000

LAMMPS comes from PyPI (`pip install 'lammps[mpi]'`); its library finds the MPI library
that comes with it through LD_LIBRARY_PATH=<venv>/lib.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from dataclasses import dataclass

import numpy as np

import granrust as gr
from granrust.scenes import fcc_box, gaussian_velocities
import dataclasses

from granrust.system import STEEL_STEEL

RADIUS = 0.002
DENSITY = 8000.0
DT = 1.35e-5  # table A.1
SKIN = 0.2 * RADIUS
PARAMS = STEEL_STEEL
CONVENTION = "lammps"
#: Steps of the same-physics check (trajectories still agree to round-off).
CHECK_STEPS = 200


@dataclass
class Result:
    code: str
    seconds: float
    particle_steps_per_s: float
    kinetic_energy: float
    mean_contacts: float


def granrust_run(pos, vel, box, steps, threads) -> Result:
    system = gr.System(
        positions=pos, radii=RADIUS, velocities=vel, densities=DENSITY, contacts=PARAMS,
        gravity=(0.0, 0.0, 0.0), domain=((0, 0, 0), tuple(box)), periodic=(True, True, True),
        dt=DT, skin=SKIN, threads=threads, convention=CONVENTION,
    )
    start = time.perf_counter()
    system.run(steps)
    seconds = time.perf_counter() - start
    n = len(pos)
    return Result("granrust", seconds, n * steps / seconds, system.kinetic_energy()[0],
                  2.0 * system.contact_count() / n)


def lammps_run(pos, vel, box, steps) -> Result:
    from lammps import lammps

    n = len(pos)
    p = PARAMS
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "box.data")
        with open(data, "w") as f:
            f.write(f"granrust box\n\n{n} atoms\n1 atom types\n\n")
            for a, name in enumerate("xyz"):
                f.write(f"0 {float(box[a])!r} {name}lo {name}hi\n")
            f.write("\nAtoms # sphere\n\n")
            for i, x in enumerate(pos):
                f.write(f"{i + 1} 1 {2 * RADIUS!r} {DENSITY!r} {float(x[0])!r} {float(x[1])!r} {float(x[2])!r}\n")
            f.write("\nVelocities\n\n")
            for i, v in enumerate(vel):
                f.write(f"{i + 1} {float(v[0])!r} {float(v[1])!r} {float(v[2])!r} 0 0 0\n")
        lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        for line in [
            "units si", "atom_style sphere", "boundary p p p", "comm_modify vel yes",
            f"read_data {data}",
            f"pair_style gran/hertz/history {p.kn} {p.kt} {p.gamma_n} {p.gamma_t} {p.mu} 1",
            "pair_coeff * *",
            f"neighbor {SKIN} bin", "neigh_modify delay 0 every 1 check yes",
            "fix integrate all nve/sphere", f"timestep {DT}",
            "compute contacts all contact/atom", "compute total all reduce sum c_contacts",
            "compute ke all ke", "thermo_style custom step c_ke c_total",
            "run 0",
        ]:
            lmp.command(line)
        start = time.perf_counter()
        lmp.command(f"run {steps}")
        seconds = time.perf_counter() - start
        ke = lmp.extract_compute("ke", 0, 0)
        contacts = lmp.extract_compute("total", 0, 0) / n
        lmp.close()
    return Result("LAMMPS", seconds, n * steps / seconds, ke, contacts)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cells", type=int, default=9, help="FCC cells per side (4 cells^3 grains; 9 -> 2916)")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--threads", type=int, default=1, help="granrust threads (LAMMPS runs on one MPI rank)")
    parser.add_argument("--sigma", type=float, default=0.5, help="initial velocity spread, m/s")
    parser.add_argument("--phi", type=float, default=0.6, help="volume fraction of the FCC start (0.6; up to 0.74)")
    parser.add_argument("--mu", type=float, default=STEEL_STEEL.mu, help="friction coefficient (table A.1: 0.5)")
    parser.add_argument("--convention", choices=["lammps", "granrust"], default="lammps",
                        help="granrust's contact convention: 'lammps' runs LAMMPS' legacy rules (same physics)")
    args = parser.parse_args(argv)
    global PARAMS, CONVENTION
    PARAMS = dataclasses.replace(STEEL_STEEL, mu=args.mu)
    CONVENTION = args.convention

    packing = fcc_box(args.cells, RADIUS, args.phi)
    vel = gaussian_velocities(len(packing.positions), args.sigma, seed=1)
    print(f"box: {len(packing.positions)} grains, phi = {packing.volume_fraction:.3f}, "
          f"L = {packing.box[0] * 1e3:.2f} mm, {args.steps} steps of {DT} s")
    try:
        import lammps  # noqa: F401
    except ImportError:
        print("LAMMPS not installed (pip install 'lammps[mpi]'): granrust only")
        r = granrust_run(packing.positions, vel, packing.box, args.steps, args.threads)
        print(f"granrust: {r.particle_steps_per_s:.4e} particle-steps/s on {args.threads} thread(s)")
        return 0

    # Same physics: a short run, before round-off differences grow chaotically, must give
    # the same kinetic energy and the same number of contacts.
    check = [f(packing.positions, vel, packing.box, CHECK_STEPS, args.threads) if f is granrust_run
             else f(packing.positions, vel, packing.box, CHECK_STEPS) for f in (granrust_run, lammps_run)]
    ke_diff = abs(check[0].kinetic_energy / check[1].kinetic_energy - 1)
    z_diff = abs(check[0].mean_contacts - check[1].mean_contacts)
    print(f"after {CHECK_STEPS} steps: |KE_g/KE_l - 1| = {ke_diff:.2e}, "
          f"Z_g = {check[0].mean_contacts:.4f}, Z_l = {check[1].mean_contacts:.4f} (convention {CONVENTION})")

    results = [granrust_run(packing.positions, vel, packing.box, args.steps, args.threads),
               lammps_run(packing.positions, vel, packing.box, args.steps)]
    print(f"{'code':10s} {'seconds':>9s} {'particle-steps/s':>18s} {'KE (J)':>12s} {'contacts/grain':>15s}")
    for r in results:
        print(f"{r.code:10s} {r.seconds:9.3f} {r.particle_steps_per_s:18.4e} {r.kinetic_energy:12.5e} {r.mean_contacts:15.4f}")
    g, l = results
    print(f"speed ratio granrust/LAMMPS = {g.particle_steps_per_s / l.particle_steps_per_s:.3f} "
          f"(granrust on {args.threads} thread(s), LAMMPS on 1 core)")
    if CONVENTION == "lammps" and (ke_diff > 1e-6 or z_diff > 0):
        print("MISMATCH: the two codes do not run the same physics", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

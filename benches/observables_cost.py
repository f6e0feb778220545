"""What recording costs: the vane scene (cone-based cylinder, free vane) stepped with only
the vane sampled every EVERY steps, against all observables sampled as often (with their
per-step accumulators switched on), on the same poured packing. (Each `System.run` call
copies the state once so that a fault can roll back to the last good step; sampling in
chunks of a few steps, as the run driver does, keeps that copy negligible.)

    python benches/observables_cost.py --grains 1000 --steps 2000 --threads 1
"""
from __future__ import annotations

import argparse
import time

from granrust.scenes import vibrated_cylinder

EVERY = 10
ALL = ("vane", "collective_rotation", "angular_momentum", "center_of_mass", "kinetic_energy",
       "coordination", "wall_force", "energy_balance")


def timed(scene_kwargs: dict, record: tuple[str, ...], steps: int) -> float:
    tracked = [n for n in ("collective_rotation", "energy_balance") if n in record]
    scene = vibrated_cylinder(**scene_kwargs, track=tracked,
                              track_walls=[0] if "wall_force" in record else [])
    system = scene.system
    wall = scene.bottom_wall
    start = time.perf_counter()
    for _ in range(steps // EVERY):
        system.run(EVERY)
        for name in record:
            system.observe(name, wall=wall if name == "wall_force" else None)
    return system.n * (steps // EVERY) * EVERY / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grains", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    poured = vibrated_cylinder(args.grains, vane="free", seed=1, threads=args.threads)
    kwargs = dict(n_grains=args.grains, vane="free", seed=1, threads=args.threads,
                  positions=poured.system.position, vane_angle=poured.bodies[0].angle)
    for label, record in (("vane only", ("vane",)), ("all observables", ALL), ("vane only, again", ("vane",))):
        print(f"{label:18s} {timed(kwargs, record, args.steps):.3e} particle-steps/s")


if __name__ == "__main__":
    main()

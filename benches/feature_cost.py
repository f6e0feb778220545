"""What each feature of a scene costs: the thesis' vibrated cylinder with the vane, run with
one feature switched at a time.

The scene is built once (2600 grains poured, table A.1, 200 Hz, Gamma = 39.8, the free vane);
every variant starts from that state (``dataclasses.replace`` of the built System), is run
for a warm-up and then timed, best of ``--repeats``:

- baseline: granrust's rules (friction, edge correction), nothing recorded;
- frictionless: kt = gamma_t = mu = 0 for grains and walls (the kernel drops the tangential
  work at compile time);
- energy balance tracked (its per-contact dissipation tally and end-of-step predictions);
- edge correction off;
- wall forces recorded (the per-grain record of the bottom wall, for wall_force);
- no vane (no bodies);
- LAMMPS' rules (no edge correction, explicit damping, no damping prediction).

    python benches/feature_cost.py [--grains 2600] [--steps 2000] [--threads 1] [--repeats 3]
"""
from __future__ import annotations

import argparse
import dataclasses
import time

from granrust.scenes import vibrated_cylinder
from granrust.system import System


def frictionless(s: System) -> System:
    drop = dict(kt=0.0, gamma_t=0.0, mu=0.0)
    walls = [dataclasses.replace(w, params=dataclasses.replace(w.params, **drop)) for w in s.walls]
    return dataclasses.replace(s, contacts=dataclasses.replace(s.contacts, **drop), walls=walls)


VARIANTS = {
    "baseline (granrust rules)": lambda s: dataclasses.replace(s),
    "frictionless": frictionless,
    "energy balance tracked": lambda s: dataclasses.replace(s, track_energy=True),
    "edge correction off": lambda s: dataclasses.replace(s, edge_correction=False),
    "bottom wall recorded": lambda s: dataclasses.replace(s, track_walls=(0,)),
    "no vane": lambda s: dataclasses.replace(s, bodies=()),
    "LAMMPS rules": lambda s: dataclasses.replace(s, convention="lammps"),
}


def speed(s: System, steps: int, warmup: int) -> float:
    s.run(warmup)
    start = time.perf_counter()
    s.run(steps)
    return s.n * steps / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grains", type=int, default=2600)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=200)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    base = vibrated_cylinder(args.grains, vane="free", seed=1, threads=args.threads).system
    print(f"vibrated cylinder, {base.n} grains + vane, {args.steps} steps, {args.threads} thread(s), best of {args.repeats}")
    results = {}
    for name, make in VARIANTS.items():
        results[name] = max(speed(make(base), args.steps, args.warmup) for _ in range(args.repeats))
    reference = results["baseline (granrust rules)"]
    print(f"{'variant':28s} {'particle-steps/s':>17s} {'vs baseline':>12s}")
    for name, value in results.items():
        print(f"{name:28s} {value:17.3e} {value / reference:12.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

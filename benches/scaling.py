"""Particle-steps per second and resident bytes per grain from 10^3 to 10^6 grains (issue 14).

The dense pack is the settled bed of ``benches/peers/run.py`` (2600 grains poured onto a plate
in a 98 x 98 mm box periodic in x and y, 4.6 contacts per grain, cached in ``--cache``), tiled
``k x k`` times side by side: the copies join across the periodic faces exactly as the bed
joins itself, so every size has the same contacts per grain. Each size and thread count runs in
a fresh process, which reports

- particle-steps/s over ``--steps`` steps after ``--warmup``, default rules;
- bytes per grain: the growth of the process' resident set from just before the tiled state
  is made to the end of the run, divided by N (the simulation and its input arrays), and the
  same for the peak (``VmHWM``), which includes the set-up's transient arrays.

    python benches/scaling.py --tiles 1,2,6,20 --threads 1,2
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent / "peers"))
import run as peers  # noqa: E402  (the scenes of benches/peers/run.py)

SIDE = 0.098  # the bed's periodic side, m


def _memory_kib() -> tuple[int, int]:
    """(resident, peak resident) of this process, KiB."""
    fields = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines() if ":" in line)
    return int(fields["VmRSS"].split()[0]), int(fields["VmHWM"].split()[0])


def tiled(bed: peers.Scene, k: int) -> dict[str, np.ndarray]:
    """The bed copied onto a k x k grid of its periodic cell."""
    shifts = np.array([(ix * SIDE, iy * SIDE, 0.0) for ix in range(k) for iy in range(k)])
    return {"position": (bed.position[None, :, :] + shifts[:, None, :]).reshape(-1, 3),
            "velocity": np.tile(bed.velocity, (k * k, 1)), "omega": np.tile(bed.omega, (k * k, 1)),
            "radius": np.tile(bed.radius, k * k)}


def child(k: int, threads: int, steps: int, warmup: int, cache: Path) -> dict:
    """Run the k x k bed in this process; what `main` prints of it."""
    from granrust.system import System

    bed = peers.settled_bed(cache, 2600, SIDE, "dense")
    before, _ = _memory_kib()
    state = tiled(bed, k)
    n = len(state["radius"])
    lo = (bed.lo[0], bed.lo[1], bed.lo[2])
    hi = (bed.lo[0] + k * SIDE, bed.lo[1] + k * SIDE, bed.hi[2])
    s = System(state["position"], state["radius"], contacts=bed.grain, velocities=state["velocity"],
               omegas=state["omega"], densities=peers.DENSITY, walls=bed.walls, domain=(lo, hi),
               periodic=bed.periodic, dt=peers.DT, threads=threads, max_initial_overlap=0.2)
    del state
    s.run(warmup)
    start = time.perf_counter()
    s.run(steps)
    seconds = time.perf_counter() - start
    after, peak = _memory_kib()
    return {"n": n, "threads": threads, "speed": n * steps / seconds, "contacts": 2.0 * s.contact_count() / n,
            "bytes": (after - before) * 1024 / n, "peak_bytes": (peak - before) * 1024 / n}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tiles", default="1,2,6,20", help="k of the k x k tilings of the 2600-grain bed")
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--steps", type=int, default=0, help="steps timed (default: about 3e7 particle-steps)")
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--cache", default="/tmp/granrust-peers")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    cache = Path(args.cache)
    if args.child:
        k, threads, steps = (int(v) for v in args.child.split(","))
        print(json.dumps(child(k, threads, steps, args.warmup, cache)))
        return 0
    cache.mkdir(parents=True, exist_ok=True)
    peers.settled_bed(cache, 2600, SIDE, "dense")  # made once, before the timed children
    print(f"dense pack scaling, {time.strftime('%Y-%m-%d')}, default rules, warm-up {args.warmup} steps\n")
    print("| grains | threads | steps | particle-steps/s | contacts/grain | resident bytes/grain | peak bytes/grain |")
    print("|---|---|---|---|---|---|---|")
    for k in (int(v) for v in args.tiles.split(",")):
        for threads in (int(v) for v in args.threads.split(",")):
            steps = args.steps or max(10, int(3e7 / (2600 * k * k)))
            out = subprocess.run([sys.executable, __file__, "--child", f"{k},{threads},{steps}", "--cache", str(cache),
                                  "--warmup", str(args.warmup)], check=True, capture_output=True, text=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"| {r['n']} | {threads} | {steps} | {r['speed']:.3e} | {r['contacts']:.2f} | {r['bytes']:.0f} | "
                  f"{r['peak_bytes']:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

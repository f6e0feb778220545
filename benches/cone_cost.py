"""Cost of the cone wall's pass: 255 grains resting on the thesis' funnel (slope 15.8 deg), all
touching it, table A.1 contacts, default rules. Run it under cachegrind for two
step counts; the difference of the instruction counts over the difference of the steps is the
cost per step (deterministic, so independent of the machine's load):

    valgrind --tool=cachegrind --cache-sim=no python benches/cone_cost.py 100
    valgrind --tool=cachegrind --cache-sim=no python benches/cone_cost.py 600

(benches/README.md, "The cone's four-contact apex").
"""
from __future__ import annotations

import math
import sys

import numpy as np

from granrust.materials import TABLE_A1
from granrust.system import ConeWall, System

R = 2e-3
SLOPE = 0.2757


def funnel_layer() -> np.ndarray:
    """Grains on a square lattice (spacing 2.2 R) over the funnel within 40 mm of its axis,
    each touching the near generator with an overlap of 1 um."""
    grid = np.arange(-0.04, 0.04, 2.2 * R)
    return np.array([[x, y, (R - 1e-6 + math.hypot(x, y) * math.sin(SLOPE)) / math.cos(SLOPE)]
                     for x in grid for y in grid if math.hypot(x, y) < 0.04])


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    s = System(funnel_layer(), R, contacts=TABLE_A1.grain, walls=[ConeWall(apex=(0.0, 0.0, 0.0), slope=SLOPE)],
               domain=((-0.05, -0.05, -0.01), (0.05, 0.05, 0.06)))
    s.run(steps)
    print(f"{s.n} grains, {steps} steps, mean height {s.position[:, 2].mean():.6e} m")


if __name__ == "__main__":
    main()

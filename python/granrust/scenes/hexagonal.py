"""Ordered hexagonal layers with the designed defects of fig. 5.1 (sec. 5.1.1).

The layer is a vertical (x, z) hexagonal crystal of equal spheres of radius R: ``rows``
rows (7) of ``per_row`` grains (9) touching their neighbours, the horizontal spacing 2R,
rows sqrt(3) R apart with alternate rows offset by R; the bottom row touches the bottom
plate (z = R above it) and the crystal is periodic in x with width L = 2 R per_row
(36 mm). Sites are centred on x = 0: even rows (0, 2, ...) at x = 0, +-2R, ..., +-8R,
odd rows at x = +-R, +-3R, ..., +-7R and -9R (= +9R across the periodic boundary). With
hard side walls instead (``periodic=False``, walls at x = +-L/2) the odd rows lose
their site at x = -9R, which would straddle the walls.

Why 36 mm and not the 32 mm of the thesis' layer: fig. 5.1 gives N = 63, 60 and 59 for
the ordered packings and sec. 5.2.2 counts nine bottom grains (j in [1, 9]); with
R = 2 mm that is seven rows of nine, 63 sites, which needs a period of 9 x 4 = 36 mm
(32 mm holds only eight grains per row, 56 sites). The random polydisperse layer keeps
the 32 mm of sec. 5.1.1.

Vacancy layouts (names of fig. 5.1: B/T bottom/top, L/R left/right, "the position of
the grain that breaks the symmetry"). q = the integer nearest per_row / 3 of the parity of per_row
(q = 3 for nine grains a row); rows counted from 0 at the bottom:

- ND (no defects): all sites, N = 63.
- SD (symmetric defects): four vacancies at row 1, x = -qR and +qR, and at row
  rows - 2 (row 5), x = -qR and +qR, N = 59. Symmetric under x -> -x (and z-reflection
  of the crystal).
- BL, BR, TL, TR: SD with one of its four vacancies filled again by a grain, which
  then breaks the mirror symmetry: BL fills (row 1, x = -qR), BR (row 1, +qR),
  TL (row 5, -qR), TR (row 5, +qR); three vacancies, N = 60. BL and BR are each
  other's mirror images under x -> -x, and so are TL and TR.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granrust.errors import SceneError

LAYOUTS = ("ND", "SD", "BL", "BR", "TL", "TR")


@dataclass(frozen=True)
class HexLayer:
    """Sites of a layout: ``positions`` (N, 3) with y = ``y``, in ``[-width/2, width/2)``
    along x; ``vacancies`` as (row, x / R) pairs; ``sites`` the (row, x / R) of each grain."""

    layout: str
    positions: np.ndarray
    radius: float
    width: float
    rows: int
    per_row: int
    vacancies: tuple[tuple[int, int], ...]
    sites: tuple[tuple[int, int], ...]
    periodic: bool

    @property
    def height(self) -> float:
        """Height of the crystal's top above the bottom plate."""
        return 2 * self.radius + (self.rows - 1) * math.sqrt(3) * self.radius

    def as_dict(self) -> dict:
        return {"layout": self.layout, "rows": self.rows, "per_row": self.per_row, "radius": self.radius,
                "width": self.width, "n": len(self.positions), "periodic_x": self.periodic,
                "vacancies_row_x_over_R": [list(v) for v in self.vacancies],
                "source": "fig. 5.1 (b-g) names; counts 63/60/59 and 9 bottom grains (sec. 5.2.2)"}


def _defect_column(per_row: int) -> int:
    # the defects sit in odd rows, whose sites are at x = (2i - per_row) R: same parity as per_row
    q = int(round(per_row / 3))
    return q if (q - per_row) % 2 == 0 else q + 1


def vacancies(layout: str, rows: int = 7, per_row: int = 9) -> tuple[tuple[int, int], ...]:
    """The (row, x / R) vacancies of ``layout`` (see the module docstring)."""
    if layout not in LAYOUTS:
        raise SceneError(f"packing = {layout!r}: expected one of {LAYOUTS} (fig. 5.1)")
    if layout == "ND":
        return ()
    if rows < 4 or per_row < 4:
        raise SceneError(f"defect layouts need at least 4 rows of 4 grains, got {rows} x {per_row}")
    q = _defect_column(per_row)
    corners = {"BL": (1, -q), "BR": (1, q), "TL": (rows - 2, -q), "TR": (rows - 2, q)}
    holes = tuple(corners.values())
    if layout == "SD":
        return holes
    return tuple(h for h in holes if h != corners[layout])


def hexagonal_layer(layout: str = "ND", *, rows: int = 7, per_row: int = 9, radius: float = 2e-3,
                    y: float | None = None, z0: float = 0.0, periodic: bool = True) -> HexLayer:
    """The sites of ``layout`` above a bottom plate at height ``z0`` (module docstring)."""
    if rows < 1 or per_row < 2:
        raise SceneError(f"rows = {rows}, per_row = {per_row}: need rows >= 1 and per_row >= 2")
    holes = set(vacancies(layout, rows, per_row))
    width = 2 * radius * per_row
    y = radius if y is None else y
    pos, sites = [], []
    for j in range(rows):
        z = z0 + radius + j * math.sqrt(3) * radius
        for i in range(per_row):
            k = 2 * i - (per_row - 1) if j % 2 == 0 else 2 * i - per_row
            if (j, k) in holes:
                continue
            if not periodic and j % 2 == 1 and i == 0:
                continue  # the site at x = -per_row R straddles the hard side walls
            pos.append((k * radius, y, z))
            sites.append((j, k))
    return HexLayer(layout=layout, positions=np.array(pos, dtype=np.float64), radius=radius, width=width,
                    rows=rows, per_row=per_row, vacancies=tuple(sorted(holes)), sites=tuple(sites),
                    periodic=periodic)


def mirror_x(positions: np.ndarray, width: float | None = None) -> np.ndarray:
    """Positions reflected through the plane x = 0, wrapped into [-width/2, width/2) if
    the layer is periodic with ``width``."""
    p = np.array(positions, dtype=np.float64)
    p[:, 0] = -p[:, 0]
    if width is not None:
        p[:, 0] = (p[:, 0] + 0.5 * width) % width - 0.5 * width
    return p

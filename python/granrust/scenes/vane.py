"""Geometry of the numerical vane (sec. 2.2.1) and of its place in the container.

The vane is a clump of ``n_long x n_high`` = 10 x 4 spheres of radius R_v = 3 mm at a
centre spacing of one radius along the blade and vertically, in one plane: a blade of
(n_long + 1) R_v x 2 R_v x (n_high + 1) R_v = 33 x 6 x 15 mm whose faces carry valleys of
depth R_v (1 - sqrt(3)/2) = 0.40 mm between neighbouring spheres (two spheres at a distance
R_v intersect on a circle of radius sqrt(3)/2 R_v). Each sphere has the mass 0.113 g.

Its moment of inertia about the vertical axis through its centre, with each sphere's own
2/5 m R_v^2 included (a rigid clump of solid spheres, as LAMMPS ``fix rigid`` computes it),

    I = m R_v^2 [n_high sum_i x_i^2 + n_long n_high 2/5],   x_i = i - (n_long - 1)/2,

is 346 m R_v^2 = 351.9 g mm^2 for the thesis' numbers, 0.3 % below the real vane's
353 g mm^2 (sec. 2.1.1); without the spheres' own inertia it would be 335.6 g mm^2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granrust.errors import SceneError

#: sec. 2.2.1 / 2.1.1
VANE_SPHERE_RADIUS = 3.0e-3
VANE_SPHERE_MASS = 0.113e-3
VANE_N_LONG = 10
VANE_N_HIGH = 4
#: The real vane's moment of inertia, sec. 2.1.1 and 6.2 (kg m^2).
EXPERIMENT_INERTIA = 353e-9
#: Constant torque of the driven vane, sec. 6.2 (N m).
DRIVE_TORQUE = 6e-3


@dataclass(frozen=True)
class VaneGeometry:
    """The clump's sphere centres relative to its centre, long axis along x at angle 0."""

    n_long: int = VANE_N_LONG
    n_high: int = VANE_N_HIGH
    sphere_radius: float = VANE_SPHERE_RADIUS
    sphere_mass: float = VANE_SPHERE_MASS

    def __post_init__(self) -> None:
        if self.n_long < 1 or self.n_high < 1:
            raise SceneError(f"vane of {self.n_long} x {self.n_high} spheres: both must be >= 1")
        if not (self.sphere_radius > 0 and self.sphere_mass > 0):
            raise SceneError("vane sphere_radius and sphere_mass must be > 0")

    def offsets(self, angle: float = 0.0) -> np.ndarray:
        """(n_long * n_high, 3) sphere centres relative to the vane's centre."""
        r = self.sphere_radius
        x = (np.arange(self.n_long) - 0.5 * (self.n_long - 1)) * r
        z = (np.arange(self.n_high) - 0.5 * (self.n_high - 1)) * r
        xx, zz = np.meshgrid(x, z, indexing="ij")
        c, s = math.cos(angle), math.sin(angle)
        return np.stack([c * xx.ravel(), s * xx.ravel(), zz.ravel()], axis=1)

    @property
    def mass(self) -> float:
        return self.n_long * self.n_high * self.sphere_mass

    @property
    def inertia(self) -> float:
        """Moment of inertia about the vertical axis through the centre, kg m^2."""
        d = self.offsets()
        orbital = self.sphere_mass * float(np.sum(d[:, 0] ** 2 + d[:, 1] ** 2))
        return orbital + len(d) * 0.4 * self.sphere_mass * self.sphere_radius**2

    @property
    def dimensions(self) -> tuple[float, float, float]:
        """Blade length, thickness and height (m)."""
        r = self.sphere_radius
        return ((self.n_long + 1) * r, 2 * r, (self.n_high + 1) * r)

    @property
    def valley_depth(self) -> float:
        return self.sphere_radius * (1 - math.sqrt(3) / 2)

    def centre_height(self, floor_slope: float, clearance: float) -> float:
        """Height of the vane's centre above the funnel's apex such that the lowest sphere
        at the blade's tip is ``clearance`` (m, along the cone's normal) above a funnel of
        slope ``floor_slope`` (rad) whose apex is on the vane's axis. The tip's bottom
        sphere is the one closest to the funnel, which rises outwards."""
        r = self.sphere_radius
        rho_tip = 0.5 * (self.n_long - 1) * r
        below = 0.5 * (self.n_high - 1) * r
        return below + rho_tip * math.tan(floor_slope) + (clearance + r) / math.cos(floor_slope)

    def as_dict(self) -> dict:
        length, thickness, height = self.dimensions
        return {"n_long": self.n_long, "n_high": self.n_high, "sphere_radius": self.sphere_radius,
                "sphere_mass": self.sphere_mass, "spacing": self.sphere_radius, "mass": self.mass,
                "inertia": self.inertia, "inertia_experiment": EXPERIMENT_INERTIA,
                "blade": [length, thickness, height], "valley_depth": self.valley_depth,
                "source": "sec. 2.2.1 (10 x 4 spheres, R_v = 3 mm, 0.113 g); I = 353 g mm^2 sec. 2.1.1"}

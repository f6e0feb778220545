"""Shared references and scene builders for the dem-core tests (tests/test_core_*.py).

Everything here is independent of granrust's own output: closed-form Hertz results, a
high-accuracy ODE solution of the same force law (scipy), and builders of input arrays.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad, solve_ivp

from granrust import ContactParams, PlaneWall, System
from granrust.materials import STEEL_POISSON

R = 0.002            # m, thesis steel grain (d = 4 mm)
RHO = 8000.0         # kg/m^3
MASS = RHO * 4.0 / 3.0 * math.pi * R**3
KN_SS = 153e6        # Pa, appendix A steel-steel
GN_SS = 3.1e4        # (s m)^-1
KN_SW = 617e5        # Pa, appendix A steel-wall
GN_SW = 1.2e7        # (s m)^-1
G = 9.81
#: (Young's modulus, Poisson ratio) that the default time step infers from KN_SS (eq. 2.5
#: for one material): passed explicitly, it keeps t_ray of steel when kn is changed.
STEEL_MATERIAL = (1.5 * KN_SS * (1 - STEEL_POISSON**2), STEEL_POISSON)


# ---------------------------------------------------------------------------------------
# Analytic and ODE references for a normal impact with the LAMMPS Hertz law
#   meff * delta'' = -sqrt(Reff delta) (kn delta + meff gamma_n delta')
# ---------------------------------------------------------------------------------------
def hertz_contact_time(meff: float, reff: float, kn: float, v: float, prefactor: float = 2.868) -> float:
    """Undamped Hertz contact time as the issue states it, E* = 3 kn / 4:
    t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5). The rounded 2.868 is 9e-5 below the exact
    prefactor (``hertz_constant_exact``), which tight comparisons pass instead."""
    e_star = 0.75 * kn
    return prefactor * (meff**2 / (reff * e_star**2 * v)) ** 0.2


def hertz_constant_exact() -> float:
    """The exact prefactor of the formula above: 2 (15/16)^(2/5) int_0^1 dx/sqrt(1-x^(5/2))."""
    integral, _ = quad(lambda x: 1.0 / math.sqrt(1.0 - x**2.5), 0.0, 1.0, limit=200)
    return 2.0 * (15.0 / 16.0) ** 0.4 * integral


def ode_impact(meff: float, reff: float, kn: float, gamma_n: float, v: float) -> tuple[float, float]:
    """(restitution e, contact time) of the same force law from scipy's DOP853 at rtol 1e-13:
    against rtol 2.3e-14 (scipy's floor), e within 1.3e-12 and t_c within 1e-13 relative
    (pair and wall, undamped and damped, 0.1 to 10 m/s; scipy 1.17.1), over a thousand times
    below the smallest error the tests measure (e of a pair impact at t_ray/50, 2e-9). rtol
    1e-12 was enough with earlier scipy releases; with 1.17.1 its undamped e at 1 m/s is off by
    1.4e-11, above the check of the references themselves (1e-11).

    The damping is not clipped (granrust's default, ``clip_attraction=False``): the force
    may turn attractive near the end of the contact, which ends when delta returns to 0.
    """
    def rhs(_t, y):
        d, dd = y
        dpos = max(d, 0.0)
        return [dd, -math.sqrt(reff * dpos) * (kn * dpos + meff * gamma_n * dd) / meff]

    def leave(_t, y):
        return y[0]
    leave.terminal = True
    leave.direction = -1

    t_scale = hertz_contact_time(meff, reff, kn, v)
    # Start a hair inside the contact (delta = v * eps) to let the event see a sign change.
    eps = 1e-9 * t_scale
    sol = solve_ivp(rhs, (eps, 10 * t_scale), [v * eps, v], method="DOP853",
                    rtol=1e-13, atol=1e-18 * v * t_scale, events=leave, dense_output=False)
    assert sol.status == 1, "the ODE contact did not end"
    t_end = sol.t_events[0][0]
    v_end = sol.y_events[0][0][1]
    return -v_end / v, t_end


# ---------------------------------------------------------------------------------------
# Measuring one impact in granrust
# ---------------------------------------------------------------------------------------
def crossing(t0: float, d0: float, t1: float, d1: float) -> float:
    """Time at which the linear interpolation between (t0, d0) and (t1, d1) crosses zero."""
    return t0 + (t1 - t0) * (-d0) / (d1 - d0)


def measure_impact(system: System, overlap, rel_normal_velocity, v0: float, max_steps: int = 100000):
    """Step ``system`` one step at a time until the contact has started and ended.

    ``overlap(system)`` returns delta (negative when apart); ``rel_normal_velocity(system)``
    the separation speed along the normal. Contact time: from the linearly interpolated
    zero crossing of delta on entry to that on exit (velocity Verlet moves a grain on a
    straight line within a step, so the linear interpolation is the scheme's own path).
    Restitution: separation speed after the contact (free flight, constant) over v0.
    """
    t_prev, d_prev = system.time, overlap(system)
    assert d_prev < 0
    t_in = t_out = None
    for _ in range(max_steps):
        system.run(1)
        t, d = system.time, overlap(system)
        if t_in is None and d > 0:
            t_in = crossing(t_prev, d_prev, t, d)
        elif t_in is not None and d <= 0:
            t_out = crossing(t_prev, d_prev, t, d)
            break
        t_prev, d_prev = t, d
    assert t_out is not None, "contact did not end"
    system.run(2)  # free flight: velocity is constant from here on
    return rel_normal_velocity(system) / v0, t_out - t_in


def pair_impact(v: float, gamma_n: float, dt_fraction: float, kn: float = KN_SS):
    """Head-on collision of two steel spheres at relative speed v; returns (e, t_c).
    ``kn`` other than steel's stands for a kernel with a wrong stiffness (negative controls);
    the step stays t_ray of steel times ``dt_fraction``."""
    gap = 0.05 * R
    pos = np.array([[-R - gap / 2, 0.0, 0.0], [R + gap / 2, 0.0, 0.0]])
    vel = np.array([[v / 2, 0.0, 0.0], [-v / 2, 0.0, 0.0]])
    s = System(pos, R, contacts=ContactParams(kn=kn, gamma_n=gamma_n), velocities=vel,
               densities=RHO, gravity=(0.0, 0.0, 0.0), dt_fraction=dt_fraction, material=STEEL_MATERIAL)

    def overlap(sys):
        x = sys.position
        return 2 * R - (x[1, 0] - x[0, 0])

    def sep(sys):
        u = sys.velocity
        return u[1, 0] - u[0, 0]
    return measure_impact(s, overlap, sep, v)


def wall_impact(v: float, gamma_n: float, dt_fraction: float, gap: float = 0.05 * R,
                edge_correction: bool | None = True, convention: str = "granrust"):
    """A steel sphere hitting a plane wall (wall parameters of appendix A) at speed v from
    ``gap`` above it."""
    pos = np.array([[0.0, 0.0, R + gap]])
    vel = np.array([[0.0, 0.0, -v]])
    wall = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0),
                     params=ContactParams(kn=KN_SW, gamma_n=gamma_n), tangential=False)
    # The time step follows from the steel-steel material (t_ray of the grain), as in a scene.
    s = System(pos, R, contacts=ContactParams(kn=KN_SS), velocities=vel, densities=RHO,
               walls=[wall], gravity=(0.0, 0.0, 0.0), dt_fraction=dt_fraction,
               domain=((-0.01, -0.01, -0.01), (0.01, 0.01, 0.03)), edge_correction=edge_correction,
               convention=convention)

    def overlap(sys):
        return R - sys.position[0, 2]

    def sep(sys):
        return sys.velocity[0, 2]
    return measure_impact(s, overlap, sep, v)


def contacts_per_grain(system: System) -> float:
    """Touching grain pairs per grain (half the coordination number)."""
    return system.contact_count() / system.n


def fcc_lattice(ncell: tuple[int, int, int], a: float) -> np.ndarray:
    """FCC lattice sites of ncell cubic cells of side a, origin at 0."""
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for i in range(ncell[0]) for j in range(ncell[1]) for k in range(ncell[2])])
    pts = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25
    return pts * a

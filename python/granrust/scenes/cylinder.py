"""The experiment's vibrated cone-based cylinder (chapters 2, 3 and 6).

``vibrated_cylinder`` pours ``n_grains`` steel grains into the static container (see
:mod:`granrust.scenes.pouring` for the protocol and threshold), optionally with the vane
in place and a lid put on the settled pile, then switches the drive on. The preparation
is one system's history (:meth:`granrust.System.set_drive`, ``add_lid``, ``restart_clock``):
the grains keep their contact histories from the pour into the run.

Geometry (:class:`~granrust.scenes.container.ConeCylinder`): a funnel with its apex at
z = 0 on the axis, rising at 15.80 degrees to the cylinder wall of radius 45 mm at
h_c = 12.73 mm; the rim (optional top plane, ``top=True``) at 47 mm. All the container's
walls share the drive: ``z_p(t) = A sin(2 pi f t)`` (sec. 2.2.1, eq. 6.1) by default, so
the container is at its rest position at t = 0.

Vane (sec. 2.2.1, :mod:`granrust.scenes.vane`): 10 x 4 spheres of 3 mm at one radius'
spacing, 0.113 g each, I = 351.9 g mm^2, centred on the container axis and fixed in the
lab frame (mechanically isolated from the container, sec. 2.1.1); ``vane="free"`` turns
freely about the vertical axis, ``vane="torque"`` is driven by a constant torque
(6e-3 N m, sec. 6.2). Its centre is placed at the height at which the lowest sphere of
the blade's tip is ``vane_clearance`` (5 mm, along the cone's normal) above the funnel:
16.63 mm above the apex, so that the blade spans z = 9.13-24.13 mm and sits inside the
packing of 2600 grains (free surface near 31-33 mm). The clearance is larger than a grain
diameter so that no grain is pinched between the blade's tip and the funnel (with 3 mm,
grains wedged there and were squeezed by the container's every stroke, kicking the
vane). During the pour the vane is free; the run starts it where and as the grains left
it (its angle counted from there), driven by its torque in ``"torque"`` mode.

Lid (sec. 6.2): a horizontal plate of 218 g free to move vertically only, put on the
settled pile at the top of its highest grain and settled again (static container: the
grains at rest and the lid's ringing on the pile died out) before the drive is switched on.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from granrust.errors import SceneError
from granrust.scenes._common import check_arrays, grain_radii, kernel_class, sphere_volume, tracking
from granrust.scenes.container import ConeCylinder
from granrust.scenes.drive import initial_displacement, resolve_drive
from granrust.materials import GRAIN_RADIUS, LID_MASS, TABLE_A1, TABLE_A3, ThesisParameters
from granrust.scenes.pouring import FunnelColumn, PourResult, ke_threshold, pour, settle
from granrust.resolved import ResolvedScene
from granrust.scenes import sections
from granrust.scenes.scene import Built, Scene
from granrust.scenes.vane import DRIVE_TORQUE, VaneGeometry
from granrust.system import Motion, PlaneWall, System, rayleigh_time

#: Default clearance between the vane's lowest tip sphere and the funnel (m): more than a
#: grain diameter, so that no grain is pinched between the blade and the funnel.
VANE_CLEARANCE = 5e-3
#: Volume fraction at which grains are inserted before they are poured.
INSERTION_FRACTION = 0.25
#: Gap kept between inserted grains and the walls and vane, in units of the largest radius.
POUR_GAP = 0.05


def check_pour_width(diameter: float, r_max: float, key: str = "container diameter") -> None:
    """Refuse a container too narrow to pour grains of radius ``r_max`` into (the kernel
    would report the first grains' overlaps with its wall instead): its diameter must
    exceed a grain's and the insertion gap on both sides. ``key`` names the diameter."""
    narrowest = 2.0 * r_max * (1.0 + POUR_GAP)
    if not diameter > narrowest:
        raise SceneError(f"{key} = {diameter:g}: too narrow to pour grains of radius {r_max:g} m into; it must "
                         f"exceed {narrowest:.4g} m (a grain's diameter and a gap of {POUR_GAP:g} R on both sides)")


def vibrated_cylinder(
    n_grains: int = 2600,
    gamma: float | None = 39.8,
    freq: float = 200.0,
    *,
    vane: str | bool | None = None,
    lid: bool | float | None = None,
    drive: str | Motion | None = "sine",
    tangential_walls: bool = True,
    wall_arm: str = "contact",
    amplitude: float | None = None,
    band: tuple[float, float] = (200.0, 400.0),
    radius: float | Sequence[float] = GRAIN_RADIUS,
    fractions: Sequence[float] | None = None,
    params: ThesisParameters | None = None,
    container: ConeCylinder = ConeCylinder(),
    top: bool = False,
    torque: float = DRIVE_TORQUE,
    vane_clearance: float = VANE_CLEARANCE,
    vane_angle: float = 0.0,
    vane_geometry: VaneGeometry = VaneGeometry(),
    vane_centre: Sequence[float] | None = None,
    seed: int = 0,
    positions: np.ndarray | None = None,
    velocities: np.ndarray | None = None,
    omegas: np.ndarray | None = None,
    dt: float | None = None,
    threads: int = 0,
    max_pour_time: float = 3.0,
    headroom: float | None = None,
    convention: str = "granrust",
    track: Sequence[str] = (),
    track_walls: Sequence[int] = (),
) -> Scene:
    """The cone-based cylinder of sec. 2.2.1 on the shaker, ready to run (module docstring).

    ``gamma`` (or ``amplitude``) and ``freq`` set the drive; the defaults are the dense
    series of sec. 2.1.1 (N = 2600, Gamma = 39.8, f = 200 Hz). ``drive`` is "sine",
    "noise" (flat in ``band``, gamma = sqrt(2) a_rms / g), "static" or a motion.
    ``vane`` is None, "free" (or True) or "torque"; ``lid`` is None/False, True (218 g)
    or the lid's mass in kg. ``tangential_walls=False`` switches the tangential
    interaction of every container wall off (the angular-momentum-conserving runs of
    sec. 3.1.4); ``wall_arm`` is their lever arm ("contact" or LAMMPS' "surface", see
    :class:`~granrust.system.PlaneWall`). ``radius`` is one radius or a list mixed in number ``fractions`` (equal
    by default). ``params`` defaults to table A.1, or table A.3 when the vane is driven
    or there is a lid (the set-up of chapter 6). ``positions`` (with optional
    ``velocities``/``omegas``) skips the pour (with a vane, ``vane_angle`` is then its
    angle; a pour starts the vane at ``vane_angle`` and leaves it where the grains turned it,
    ``Scene.bodies[0].angle``). ``vane_geometry`` is the clump (the thesis vane by default)
    and ``vane_centre`` its centre (default: on the axis, ``vane_clearance`` above the cone).
    The grains, the vane and the lid are placed relative to the container at rest and
    moved with it to its displacement at t = 0 (zero for the sine; a random offset for
    noise). The container's walls come first in the
    system's wall list: 0 cone (the bottom), 1 cylinder, 2 top plane if ``top``; the
    lid's plane follows (``Scene.lid_wall``). ``track`` names the observables that
    accumulate from the start ("collective_rotation", "energy_balance", "wall_force" of
    the bottom), about the container's axis; ``track_walls`` more walls (indices) whose
    ``wall_force`` is to be available.
    """
    if vane is True:
        vane = "free"
    if vane not in (None, False, "free", "torque"):
        raise SceneError(f"vane = {vane!r}: expected None, 'free' or 'torque'")
    lid_mass = None if lid in (None, False) else (LID_MASS if lid is True else float(lid))
    if lid_mass is not None and not lid_mass > 0:
        raise SceneError(f"lid = {lid}: the lid's mass must be > 0")
    if lid_mass is not None and n_grains == 0:
        raise SceneError("lid: the lid rests on the grains; an empty container cannot hold it")
    if params is None:
        params = TABLE_A3 if (vane == "torque" or lid_mass is not None) else TABLE_A1
    motion, drive_info = resolve_drive(drive, gamma=gamma, freq=freq, amplitude=amplitude, band=band, seed=seed)
    tracked = tracking(track, 0, container.axis, track_walls)  # refuses unknown names before the pour
    radii = grain_radii(n_grains, radius, fractions, seed)
    positions, velocities, omegas = check_arrays(n_grains, positions, velocities, omegas)
    x0, y0 = container.axis
    headroom = container.height if headroom is None else headroom
    material = (params.young, params.poisson)
    resolved: dict[str, Any] = {
        "scene": "vibrated_cylinder", "n_grains": n_grains, "seed": seed,
        "container": container.as_dict(), "drive": drive_info, "parameters": params.as_dict(),
        "grains": {"radii": sorted(set(map(float, radii))), "density": params.density,
                   "fractions": None if fractions is None else list(fractions),
                   "source": "sec. 2.1.1 (d = 4 mm steel), sec. 2.2.1 (8000 kg/m^3)"},
        "walls": {"tangential": tangential_walls, "top": top, "arm": wall_arm,
                  "source": "sec. 3.1.4 (tangential off conserves M_ax + M_rot)"},
        "convention": convention,
    }

    geometry = vane_geometry if vane else None
    if geometry is not None and vane_centre is None:
        vane_centre = (x0, y0, geometry.centre_height(container.slope, vane_clearance))
    if geometry is not None:
        vane_centre = tuple(map(float, vane_centre))
        resolved["vane"] = {**geometry.as_dict(), "mode": vane, "centre": list(vane_centre),
                            "clearance": vane_clearance,
                            "torque": torque if vane == "torque" else 0.0,
                            "torque_source": "sec. 6.2", "params_source": params.source.get("vane", params.name),
                            "height_rule": "lowest tip sphere vane_clearance above the cone (normal)"}

    def make_vane(mode: str, angle: float) -> Any:
        Vane = kernel_class("Vane")
        return Vane(centre=vane_centre, mode=mode, torque=torque if mode == "torque" else 0.0,
                    n_long=geometry.n_long, n_high=geometry.n_high, sphere_radius=geometry.sphere_radius,
                    sphere_mass=geometry.sphere_mass, params=params.vane, angle=angle)

    preparation: dict[str, Any] = {}
    if positions is None and n_grains == 0:
        positions = np.empty((0, 3))
    if n_grains == 0 and dt is None:
        # no grain to take the Rayleigh time from: that of the thesis grain
        dt = 0.2 * rayleigh_time(GRAIN_RADIUS, params.density, params.young, params.poisson)
    static = container.walls(params.wall, tangential=tangential_walls, arm=wall_arm)
    system_kwargs: dict[str, Any] = {"convention": convention}
    if geometry is not None:
        system_kwargs["bodies"] = [make_vane("free", vane_angle)]
    # The preparation is one system's history: poured (or placed), topped, lidded and
    # settled, then driven, with its grains' contact histories throughout.
    if positions is None:
        system = _pour(radii, container, params, geometry, vane_centre, vane_angle, seed, dt, material, threads,
                       max_pour_time, static, system_kwargs, preparation)
    else:
        system = System(positions, radii, contacts=params.grain, velocities=velocities, omegas=omegas,
                        densities=params.density, walls=static, dt=dt, material=material, threads=threads,
                        domain=_domain(container, container.height + headroom), **system_kwargs)
    if top:
        system.add_wall(PlaneWall(point=(x0, y0, container.height), normal=(0.0, 0.0, -1.0), params=params.wall,
                                  tangential=tangential_walls, arm=wall_arm))
    lid_height = None
    if lid_mass is not None:
        lid_height, preparation["lid"] = _settle_lid(system, container, params, lid_mass, max_pour_time)
    grains_top = float(np.max(system.position[:, 2] + radii, initial=0.0))
    system.set_domain(_domain(container, max(container.height, grains_top, lid_height or 0.0) + headroom))
    # the drive's displacement at t = 0 (zero for the sine drive) moves the container, and
    # the grains, bodies and lid with it
    shift = initial_displacement(motion)
    if shift:
        system.translate((0.0, 0.0, shift))
    if motion is not None:
        system.set_drive(motion, driven=range(len(system.walls)))
    if geometry is not None and vane == "torque":
        system.set_vane_torque(torque)
    if track or track_walls:
        system.set_tracking(**tracked)
    system.restart_clock(0.0)
    walls = list(system.walls)
    bodies = list(system.bodies)
    if geometry is not None:
        vane_centre = (x0, y0, vane_centre[2] + shift)
        resolved["vane"].update(centre=list(vane_centre), angle=bodies[0].angle % (2 * math.pi))
    lid_body = system.lid
    if lid_body is not None:
        resolved["lid"] = {"mass": lid_mass, "height": lid_body.height, "mass_source": "sec. 6.2",
                           "params_source": params.source.get("lid", params.name)}
    resolved["dt"] = system.resolved_dt
    resolved["dt_source"] = "0.2 t_ray (eq. 2.6), as tables A.1-A.3" if dt is None else "given"
    if getattr(system, "rayleigh_time", None) is not None:
        resolved["t_ray"] = system.rayleigh_time
    observables = ["kinetic_energy", "center_of_mass", "angular_momentum", "collective_rotation",
                   "coordination", "wall_force", "energy_balance"]
    if geometry is not None:
        observables.insert(0, "vane")
    if lid_mass is not None:
        observables.insert(0, "lid")
    return Scene(name="vibrated_cylinder", system=system, walls=tuple(walls), axis=container.axis,
                 bottom_wall=0, drive=motion, resolved=resolved, observables=tuple(observables),
                 bodies=tuple(bodies), lid=lid_body, lid_wall=len(walls) if lid_body is not None else None,
                 preparation=preparation)


def _domain(container: ConeCylinder, z_hi: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    x0, y0 = container.axis
    r = container.radius * 1.1
    return (x0 - r, y0 - r, -0.1 * container.radius), (x0 + r, y0 + r, z_hi)


def _pour(radii: np.ndarray, container: ConeCylinder, params: ThesisParameters, geometry: VaneGeometry | None,
          vane_centre: tuple | None, vane_angle: float, seed: int, dt: float | None, material: tuple[float, float],
          threads: int, max_time: float, walls: list, system_kwargs: dict, preparation: dict) -> System:
    """Pour the grains into the static container (around the vane, which they may turn)."""
    r_max = float(radii.max(initial=GRAIN_RADIUS))
    check_pour_width(container.diameter, r_max)
    column = FunnelColumn(radius=container.radius, slope=container.slope, z_top=container.cone_height,
                          axis=container.axis, gap=POUR_GAP * r_max)
    # raise the column's top until it holds the grains at the insertion fraction
    area = math.pi * (container.radius - r_max) ** 2
    deficit = sphere_volume(radii) / INSERTION_FRACTION - column.volume(r_max)
    z_top = container.cone_height + max(deficit, 0.0) / area + 2 * r_max
    column = FunnelColumn(radius=container.radius, slope=container.slope, z_top=z_top,
                          axis=container.axis, gap=POUR_GAP * r_max)
    obstacles = None
    vane_top = 0.0
    if geometry is not None:
        offsets = geometry.offsets(vane_angle) + np.asarray(vane_centre)
        obstacles = (offsets, np.full(len(offsets), geometry.sphere_radius + POUR_GAP * r_max))
        vane_top = vane_centre[2] + geometry.dimensions[2]
    domain = _domain(container, max(z_top + r_max, vane_top) + r_max)
    result, poured = pour(radii, column, walls, seed=seed, contacts=params.grain, densities=params.density,
                          domain=domain, dt=dt, material=material, threads=threads, max_time=max_time,
                          obstacles=obstacles, system_kwargs=system_kwargs)
    preparation["pour"] = result.as_dict()
    return poured


def _settle_lid(system: System, container: ConeCylinder, params: ThesisParameters, mass: float,
                max_time: float) -> tuple[float, dict]:
    """Put the lid on the top of the highest grain (or of the vane, which holds it up over a
    shallow pile) and let it and the pile settle (static container)."""
    height = float(np.max(system.position[:, 2] + system.radius, initial=container.cone_height))
    for vane in system.bodies:
        height = max(height, float(np.max(vane.sphere_positions()[:, 2])) + vane.sphere_radius)
    system.add_lid(kernel_class("Lid")(height=height, mass=mass, params=params.lid))
    start = system.time
    settled, ke = settle(system, threshold=ke_threshold(system.mass, system.radius), max_time=max_time, min_time=0.02)
    z = float(system.observe("lid")["z"])
    return z, {"initial_height": height, "settled_height": z, "settled": settled, "simulated_time": system.time - start,
               "final_mean_kinetic_energy": ke, "ke_threshold": ke_threshold(system.mass, system.radius)}


def build_cone_cylinder(r: ResolvedScene, threads: int) -> Built:
    """The builder of ``[container].kind = "cone_cylinder"``: :func:`vibrated_cylinder` with
    the resolved scene's sections (``[container]``, ``[grains]``, ``[vane]``, ``[lid]``, the
    drive, the contact tables, ``[simulation]``)."""
    c, g, vane, lid = r.container, r.grains, r.vane, r.lid
    sections.refuse(r, "grains", {"fill": "pour", "velocity_sigma": 0.0},
                    "the cone-based cylinder is filled by pouring grains from rest (sec. 2.2.1)")
    if lid is not None:
        sections.refuse(r, "lid", {"height": None}, "granrust.scenes.vibrated_cylinder settles the lid on the "
                                                    "bed; leave height out")
    kwargs = dict(sections.builder_arguments(r, threads), **sections.grain_sizes(r),
                  **sections.tracking_arguments(r, "vibrated_cylinder"), n_grains=g.count,
                  container=ConeCylinder(diameter=c.diameter, height=c.height, volume=c.volume),
                  top=c.top, lid=None if lid is None else lid.mass)
    if vane is not None:
        kwargs.update(vane=vane.mode, vane_angle=vane.angle, vane_centre=vane.centre,
                      vane_geometry=VaneGeometry(n_long=vane.n_long, n_high=vane.n_high,
                                                 sphere_radius=vane.sphere_radius, sphere_mass=vane.sphere_mass))
        if vane.mode == "torque":
            kwargs["torque"] = vane.torque
    return sections.built(vibrated_cylinder(**kwargs), "vibrated_cylinder")


__all__ = ["vibrated_cylinder", "build_cone_cylinder", "check_pour_width", "LID_MASS", "VANE_CLEARANCE",
           "PourResult"]

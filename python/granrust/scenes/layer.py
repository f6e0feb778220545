"""Vibrated layers on a bottom plate (chapter 5): the quasi-2D layer and the periodic box.

Both have a hard bottom plate at z = 0 that moves as ``z(t) = A cos(2 pi f t)``
(sec. 5.1.1; Gamma = A (2 pi f)^2 / g), so that at t = 0 the plate is at its top, z = A:
the grains are placed (or poured) against the plate's rest position and lifted by A
before the drive starts, so that nothing overlaps at t = 0. Parameters: table A.2.

``quasi2d_layer``: two vertical walls at y = 0 and y = 2 R_max with no tangential
interaction (table A.2 caption: k_t = gamma_t = mu = 0), periodic in x (or hard walls at
x = +-L/2 with ``periodic_x=False``), a static top wall at ``height`` (50 mm by
default; the thesis does not give it: about twice the height of the 7-row crystal).
``packing`` is a hexagonal layout of :mod:`granrust.scenes.hexagonal` (ND, SD, BL, BR, TL,
TR; R = 2 mm, 7 x 9 grains, L = 36 mm, small Gaussian velocities) or ``"random"``: 60
grains of radii 1.5/2.0/2.5 mm in equal numbers poured into L = 32 mm (sec. 5.1.1).

``periodic_box``: 98 x 98 mm periodic in x and y (sec. 5.1.1, fig. 5.1h), N = 2600 grains
of R = 2 mm poured onto the plate; optional static top wall and lid.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from granrust.errors import SceneError
from granrust.scenes._common import check_arrays, grain_radii, kernel_class, sphere_volume, tracking
from granrust.scenes.drive import initial_displacement, resolve_drive
from granrust.scenes.hexagonal import LAYOUTS, hexagonal_layer
from granrust.scenes.packing import gaussian_velocities
from granrust.materials import GRAIN_RADIUS, LID_MASS, TABLE_A2, ThesisParameters
from granrust.scenes.pouring import BoxColumn, ke_threshold, pour, settle
from granrust.resolved import ResolvedScene
from granrust.scenes import sections
from granrust.scenes.box import build_plane_container
from granrust.scenes.scene import Built, Scene
from granrust.system import Motion, PlaneWall, System

#: Width of the quasi-2D layer, sec. 5.1.1 (used for the random packing).
LAYER_WIDTH = 0.032
#: Default height of the quasi-2D layer's top wall (not given in the thesis).
LAYER_HEIGHT = 0.050
#: The polydisperse mix of sec. 5.1.1 / fig. 5.1a, equal numbers.
POLYDISPERSE_RADII = (1.5e-3, 2.0e-3, 2.5e-3)
#: Standard deviation of the crystal's initial velocity components (m/s), "small enough to
#: keep the crystal stable" (sec. 5.1.1): the height sigma^2 / 2g = 0.05 um it could lift a
#: grain is far below the static contact overlap (about 1 um).
CRYSTAL_SIGMA = 1e-3
#: Side of the periodic 3D box, sec. 5.1.1.
BOX_SIDE = 0.098
INSERTION_FRACTION = 0.25


def _plate_motion(drive: str | Motion | None, gamma: float | None, freq: float, amplitude: float | None,
                  band: tuple[float, float], seed: int) -> tuple[Motion | None, dict]:
    if isinstance(drive, str) and drive in ("sine", "cos", "noise") and gamma is None and amplitude is None:
        raise SceneError("give gamma or amplitude for the plate's drive (the thesis varies Gamma; there is no default)")
    return resolve_drive(drive, gamma=gamma, freq=freq, amplitude=amplitude, band=band, seed=seed)


def quasi2d_layer(
    packing: str = "ND",
    gamma: float | None = None,
    freq: float = 100.0,
    periodic_x: bool = True,
    *,
    drive: str | Motion | None = "cos",
    amplitude: float | None = None,
    band: tuple[float, float] = (200.0, 400.0),
    rows: int = 7,
    per_row: int = 9,
    radius: float = GRAIN_RADIUS,
    n_grains: int = 60,
    radii: Sequence[float] = POLYDISPERSE_RADII,
    fractions: Sequence[float] | None = None,
    width: float | None = None,
    height: float = LAYER_HEIGHT,
    gap: float | None = None,
    sigma: float = CRYSTAL_SIGMA,
    tangential_walls: bool = True,
    wall_arm: str = "contact",
    seed: int = 0,
    params: ThesisParameters = TABLE_A2,
    dt: float | None = None,
    threads: int = 0,
    max_pour_time: float = 2.0,
    convention: str = "granrust",
    track: Sequence[str] = (),
    track_walls: Sequence[int] = (),
) -> Scene:
    """A vertical quasi-2D layer on a vibrating plate (module docstring; fig. 5.1 a-g).

    Walls in the system's order: 0 bottom plate (driven), 1 top wall, 2 and 3 the
    vertical walls at y = 0 and y = 2 R_max (no tangential interaction), then, with
    ``periodic_x=False``, the hard walls at x = -L/2 and +L/2 (tangential on, the
    grain-boundary parameters). The random layer is poured without its top wall, which
    is added after the pour and so comes last: 0 bottom, 1 and 2 the vertical walls,
    (3, 4 the x walls), then the top. Its preparation is one system's history (pour, top
    wall, the drive switched on, :meth:`granrust.System.set_drive`): the grains keep their
    contact histories from the pour into the run. ``width`` defaults to 2 R per_row (36 mm) for the
    crystal and 32 mm for ``packing="random"``; ``gap`` (the distance between the vertical
    walls) defaults to 2 R_max (sec. 5.1.1). ``tangential_walls=False`` switches the
    tangential interaction of the plate, the top and the x walls off, ``wall_arm`` sets
    their lever arm (:class:`~granrust.system.PlaneWall`). ``track``: accumulating
    observables, as in :func:`~granrust.scenes.vibrated_cylinder` (the axis is the layer's
    centre line).
    """
    if packing not in (*LAYOUTS, "random"):
        raise SceneError(f"packing = {packing!r}: expected 'random' or one of {LAYOUTS} (fig. 5.1)")
    motion, drive_info = _plate_motion(drive, gamma, freq, amplitude, band, seed)
    shift = initial_displacement(motion)
    resolved: dict[str, Any] = {"scene": "quasi2d_layer", "packing": packing, "seed": seed, "drive": drive_info,
                                "parameters": params.as_dict(), "periodic_x": periodic_x, "convention": convention}
    if packing == "random":
        grain_r = grain_radii(n_grains, list(radii), fractions, seed)
        r_max = float(grain_r.max(initial=radius))
        width = LAYER_WIDTH if width is None else width
        resolved["width_source"] = "sec. 5.1.1 (L = 32 mm)"
    else:
        layer = hexagonal_layer(packing, rows=rows, per_row=per_row, radius=radius, periodic=periodic_x)
        grain_r = np.full(len(layer.positions), radius)
        r_max = radius
        if width is not None and not math.isclose(width, layer.width, rel_tol=1e-12):
            raise SceneError(f"width = {width}: the crystal of {per_row} grains a row needs {layer.width} m")
        width = layer.width
        resolved["crystal"] = layer.as_dict()
        resolved["width_source"] = ("2 R per_row: 7 rows of 9 grains of R = 2 mm give the 63/60/59 grains "
                                    "of fig. 5.1, which need 36 mm rather than the 32 mm of sec. 5.1.1")
    gap = 2 * r_max if gap is None else float(gap)
    if gap < 2 * r_max:
        raise SceneError(f"gap = {gap:g}: must be at least one grain diameter {2 * r_max:g}")
    if height <= 0:
        raise SceneError(f"height = {height}: must be > 0")
    resolved["geometry"] = {"width": width, "gap_y": gap, "height": height,
                            "gap_source": "2 R_max (sec. 5.1.1)" if gap == 2 * r_max else "given", "height_source": "not in the thesis (chosen)"}
    hard = dict(params=params.wall, tangential=tangential_walls, arm=wall_arm)
    side = dict(params=params.wall, tangential=False, arm=wall_arm)
    def walls_for(driven: bool, with_top: bool) -> list:
        w = [PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), driven=driven, **hard)]
        if with_top:
            w.append(PlaneWall(point=(0.0, 0.0, height), normal=(0.0, 0.0, -1.0), **hard))
        w += [PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 1.0, 0.0), **side),
              PlaneWall(point=(0.0, gap, 0.0), normal=(0.0, -1.0, 0.0), **side)]
        if not periodic_x:
            w += [PlaneWall(point=(-0.5 * width, 0.0, 0.0), normal=(1.0, 0.0, 0.0), **hard),
                  PlaneWall(point=(0.5 * width, 0.0, 0.0), normal=(-1.0, 0.0, 0.0), **hard)]
        return w
    periodic = (periodic_x, False, False)
    material = (params.young, params.poisson)
    preparation: dict[str, Any] = {}
    tracked = tracking(track, 0, (0.0, 0.5 * gap), track_walls)  # refuses unknown names before the pour
    run_domain = ((-0.5 * width, -gap, -gap), (0.5 * width, 2 * gap, height + gap))
    if packing == "random":
        volume = sphere_volume(grain_r)
        z_top = volume / (0.15 * width * gap) + 2 * r_max
        region = BoxColumn(lo=(-0.5 * width, 0.0, 0.0), hi=(0.5 * width, gap, z_top),
                           shrink=(not periodic_x, True, True), gap=(0.02 * r_max, 0.0, 0.02 * r_max))
        domain = ((-0.5 * width, -gap, -gap), (0.5 * width, 2 * gap, z_top + 2 * r_max))
        result, system = pour(grain_r, region, walls_for(False, False), seed=seed, contacts=params.grain,
                              densities=params.density, domain=domain, periodic=periodic, dt=dt, material=material,
                              threads=threads, max_time=max_pour_time, system_kwargs={"convention": convention})
        preparation["pour"] = result.as_dict()
        top_grain = float(np.max(system.position[:, 2] + grain_r))
        if top_grain > height:
            raise SceneError(f"height = {height}: the poured layer reaches {top_grain:.4g} m")
        # one system's history: the top wall on, the room of the run, the drive on
        system.add_wall(PlaneWall(point=(0.0, 0.0, height), normal=(0.0, 0.0, -1.0), **hard))
        system.set_domain(run_domain)
        _start_plate(system, motion, shift, tracked)
        walls = list(system.walls)
    else:
        positions = layer.positions.copy()
        positions[:, 1] = 0.5 * gap  # midway between the vertical walls
        v = gaussian_velocities(len(positions), sigma, seed)
        v[:, 1] = 0.0
        if len(v):
            v -= v.mean(axis=0)
        velocities, omegas = v, np.zeros_like(v)
        preparation["velocities"] = {"sigma": sigma, "components": "x and z (y = 0), zero mean", "seed": seed,
                                     "source": "sec. 5.1.1 (Gaussian, zero mean, small)"}
        if layer.height > height:
            raise SceneError(f"height = {height}: the crystal is {layer.height:.4g} m tall")
        # the crystal is placed, not poured: built as it starts, lifted with the plate
        positions = np.array(positions, dtype=np.float64)
        positions[:, 2] += shift
        walls = walls_for(motion is not None, True)
        system = System(positions, grain_r, contacts=params.grain, velocities=velocities, omegas=omegas,
                        densities=params.density, walls=walls, drive=motion, dt=dt, material=material,
                        threads=threads, domain=run_domain, periodic=periodic, convention=convention,
                        max_initial_overlap=0.02, **tracked)
    resolved["dt"] = system.resolved_dt
    resolved["n_grains"] = system.n
    return Scene(name="quasi2d_layer", system=system, walls=tuple(walls), axis=(0.0, 0.5 * gap), bottom_wall=0,
                 drive=motion, resolved=resolved, preparation=preparation,
                 observables=("center_of_mass", "kinetic_energy", "coordination", "wall_force", "energy_balance"))


def periodic_box(
    n_grains: int = 2600,
    gamma: float | None = None,
    freq: float = 200.0,
    *,
    drive: str | Motion | None = "cos",
    amplitude: float | None = None,
    band: tuple[float, float] = (200.0, 400.0),
    size: tuple[float, float] = (BOX_SIDE, BOX_SIDE),
    radius: float | Sequence[float] = GRAIN_RADIUS,
    fractions: Sequence[float] | None = None,
    top: float | None = None,
    lid: bool | float | None = None,
    seed: int = 0,
    params: ThesisParameters = TABLE_A2,
    positions: np.ndarray | None = None,
    velocities: np.ndarray | None = None,
    omegas: np.ndarray | None = None,
    dt: float | None = None,
    threads: int = 0,
    max_pour_time: float = 3.0,
    headroom: float = 0.05,
    convention: str = "granrust",
    tangential_walls: bool = True,
    wall_arm: str = "contact",
    track: Sequence[str] = (),
    track_walls: Sequence[int] = (),
) -> Scene:
    """The 3D box periodic in x and y on a vibrating plate (module docstring; fig. 5.1h).

    Walls: 0 the bottom plate (driven), 1 the static top wall at ``top`` if given. ``lid``
    (True for 218 g, or a mass in kg) puts a lid on the settled packing, settled again
    before the drive starts. The preparation is one system's history (pour, top wall, lid,
    the drive switched on, :meth:`granrust.System.set_drive`): the grains keep their contact
    histories from the pour into the run. The box spans ``[-Lx/2, Lx/2) x [-Ly/2, Ly/2)``. ``track``:
    accumulating observables, as in :func:`~granrust.scenes.vibrated_cylinder`;
    ``tangential_walls``, ``wall_arm``: the plate's and top wall's tangential interaction
    and lever arm (:class:`~granrust.system.PlaneWall`).
    """
    motion, drive_info = _plate_motion(drive, gamma, freq, amplitude, band, seed)
    shift = initial_displacement(motion)
    lx, ly = map(float, size)
    if not (lx > 0 and ly > 0):
        raise SceneError(f"size = {size}: must be positive")
    radii = grain_radii(n_grains, radius, fractions, seed)
    positions, velocities, omegas = check_arrays(n_grains, positions, velocities, omegas)
    r_max = float(radii.max(initial=GRAIN_RADIUS))
    lid_mass = None if lid in (None, False) else (LID_MASS if lid is True else float(lid))
    if lid_mass is not None and (n_grains == 0 or not lid_mass > 0):
        raise SceneError(f"lid = {lid}: the lid needs a positive mass and grains to rest on")
    material = (params.young, params.poisson)
    periodic = (True, True, False)
    resolved: dict[str, Any] = {"scene": "periodic_box", "n_grains": n_grains, "seed": seed, "drive": drive_info,
                                "parameters": params.as_dict(), "convention": convention,
                                "geometry": {"size": [lx, ly], "top": top, "source": "sec. 5.1.1 (98 x 98 mm)"}}
    lo_xy, hi_xy = (-0.5 * lx, -0.5 * ly), (0.5 * lx, 0.5 * ly)
    hard = dict(params=params.wall, tangential=tangential_walls, arm=wall_arm)
    bottom = lambda driven: PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), driven=driven, **hard)  # noqa: E731
    preparation: dict[str, Any] = {}
    tracked = tracking(track, 0, (0.0, 0.0), track_walls)  # refuses unknown names before the pour
    if positions is None:
        z_top = sphere_volume(radii) / (INSERTION_FRACTION * lx * ly) + 2 * r_max
        region = BoxColumn(lo=(*lo_xy, 0.0), hi=(*hi_xy, z_top), shrink=(False, False, True), gap=(0.0, 0.0, 0.02 * r_max))
        domain = ((*lo_xy, -2 * r_max), (*hi_xy, z_top + 2 * r_max))
        result, system = pour(radii, region, [bottom(False)], seed=seed, contacts=params.grain,
                              densities=params.density, domain=domain, periodic=periodic, dt=dt, material=material,
                              threads=threads, max_time=max_pour_time, system_kwargs={"convention": convention})
        preparation["pour"] = result.as_dict()
    else:
        top_given = float(np.max(positions[:, 2] + radii, initial=0.0))
        system = System(positions, radii, contacts=params.grain, velocities=velocities, omegas=omegas,
                        densities=params.density, walls=[bottom(False)], dt=dt, material=material, threads=threads,
                        domain=((*lo_xy, -2 * r_max), (*hi_xy, top_given + headroom)), periodic=periodic,
                        convention=convention)
    # one system's history: the top wall, the lid settled on the packing, the room of the
    # run, the plate lifted to its t = 0 position with the grains, the drive on, the clock from 0
    grains_top = float(np.max(system.position[:, 2] + radii, initial=0.0))
    if top is not None:
        if top <= grains_top + shift:
            raise SceneError(f"top = {top}: the packing reaches {grains_top + shift:.4g} m")
        system.add_wall(PlaneWall(point=(0.0, 0.0, float(top)), normal=(0.0, 0.0, -1.0), **hard))
    lid_height = None
    if lid_mass is not None:
        system.add_lid(kernel_class("Lid")(height=grains_top, mass=lid_mass, params=params.lid))
        start = system.time
        settled, ke = settle(system, threshold=ke_threshold(system.mass, radii), max_time=max_pour_time,
                             min_time=0.02)
        lid_height = float(system.observe("lid")["z"])
        preparation["lid"] = {"initial_height": grains_top, "settled_height": lid_height, "settled": settled,
                              "final_mean_kinetic_energy": ke, "simulated_time": system.time - start}
    z_hi = (top + r_max) if top is not None else max(grains_top, lid_height or 0.0) + headroom
    system.set_domain(((*lo_xy, -2 * r_max), (*hi_xy, z_hi)))
    _start_plate(system, motion, shift, tracked)
    walls = list(system.walls)
    lid_body = system.lid
    if lid_body is not None:
        resolved["lid"] = {"mass": lid_mass, "height": lid_body.height, "mass_source": "sec. 6.2"}
    resolved["dt"] = system.resolved_dt
    observables = ["center_of_mass", "kinetic_energy", "coordination", "wall_force", "energy_balance"]
    if lid_body is not None:
        observables.insert(0, "lid")
    return Scene(name="periodic_box", system=system, walls=tuple(walls), axis=(0.0, 0.0), bottom_wall=0,
                 drive=motion, resolved=resolved, observables=tuple(observables), lid=lid_body,
                 lid_wall=len(walls) if lid_body is not None else None, preparation=preparation)


def _start_plate(system: System, motion: Motion | None, shift: float, tracked: dict) -> None:
    """Switch the plate's drive on at t = 0 on a settled system, keeping its contacts: the
    drive has the plate at ``shift`` then (A for the cosine), so the grains (and the lid) move
    by ``shift`` with it. Of the two moves, the one that presses the grains onto the plate
    goes first, so that no contact with the plate opens (and loses its shear history) in
    between. Then the trackers start and the clock counts from 0."""
    system.restart_clock(0.0)  # the drive starts at t = 0
    if motion is not None and shift < 0:
        system.translate((0.0, 0.0, shift))
    if motion is not None:
        system.set_drive(motion, driven=[0])
    if motion is not None and shift > 0:
        system.translate((0.0, 0.0, shift))
    system.set_tracking(**tracked)
    system.restart_clock(0.0)


def build_quasi2d(r: ResolvedScene, threads: int) -> Built:
    """The builder of ``[container].kind = "quasi2d"``: :func:`quasi2d_layer` with the
    resolved scene's sections (``fill = "hex"``: the crystal with ``[grains].defects``;
    ``"pour"``: the random layer of the grain species' size mix), or the plane-wall lattice
    of :func:`granrust.scenes.box.build_plane_container` for ``fill = "lattice"``."""
    c, g = r.container, r.grains
    if g.fill == "lattice":
        return build_plane_container(r, threads)
    sp = sections.grain_species(r)
    kwargs = dict(sections.builder_arguments(r, threads), **sections.tracking_arguments(r, "quasi2d_layer"),
                  periodic_x=c.periodic_x, width=c.width, gap=c.gap)
    if c.height is not None:
        kwargs["height"] = c.height
    if g.fill == "hex":
        if len(sp.radii) != 1:
            raise SceneError(f"[grains].fill = 'hex' needs a monodisperse species ('{sp.name}' has radii "
                             f"{list(sp.radii)})")
        kwargs.update(packing=g.defects, radius=sp.radii[0])
        if g.velocity_sigma is not None:
            kwargs["sigma"] = g.velocity_sigma
    else:
        sections.refuse(r, "grains", {"velocity_sigma": 0.0}, "the random layer is poured from rest (sec. 5.1.1)")
        sizes = sections.grain_sizes(r)
        kwargs.update(packing="random", n_grains=g.count, radii=list(sp.radii), fractions=sizes["fractions"])
    return sections.built(quasi2d_layer(**kwargs), "quasi2d_layer")


def build_periodic_box(r: ResolvedScene, threads: int) -> Built:
    """The builder of ``[container].kind = "periodic_box"``: :func:`periodic_box` with the
    resolved scene's sections (its pour), or the plane-wall lattice of
    :func:`granrust.scenes.box.build_plane_container` for ``fill = "lattice"``."""
    c, g = r.container, r.grains
    if g.fill == "lattice":
        return build_plane_container(r, threads)
    sections.refuse(r, "grains", {"velocity_sigma": 0.0}, "the box is filled by pouring grains from rest")
    kwargs = dict(sections.builder_arguments(r, threads), **sections.grain_sizes(r),
                  **sections.tracking_arguments(r, "periodic_box"), n_grains=g.count, size=tuple(c.size[:2]),
                  top=c.size[2] if c.top else None)
    return sections.built(periodic_box(**kwargs), "periodic_box")

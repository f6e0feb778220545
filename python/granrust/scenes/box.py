"""The plane-walled containers of the scene file: ``box`` (six walls), and the ``lattice``
fill of ``periodic_box`` (periodic in x and y) and ``quasi2d`` (periodic in x, two
frictionless walls a gap apart in y), with the grains of a resolved scene on a simple
cubic lattice; and the System arguments every directly built container shares (also the mesh
container's, :func:`granrust.scenes.mesh.build_mesh`).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from granrust.errors import SceneError
from granrust.materials import ContactParams
from granrust.resolved import ResolvedScene
from granrust.scenes import sections
from granrust.scenes._common import grain_radii, tracking
from granrust.scenes.drive import initial_displacement
from granrust.scenes.packing import gaussian_velocities
from granrust.scenes.scene import Built
from granrust.system import PlaneWall, System


def build_box(r: ResolvedScene, threads: int) -> Built:
    """The builder of ``[container].kind = "box"``: :func:`build_plane_container`."""
    return build_plane_container(r, threads)


def build_plane_container(r: ResolvedScene, threads: int) -> Built:
    """The plane-walled containers built directly: ``box`` (six walls), ``periodic_box``
    (periodic in x and y) and ``quasi2d`` (periodic in x, two frictionless walls a gap apart
    in y). The whole container moves with the drive. Grains start on a simple cubic lattice
    from the bottom up: ``pour`` leaves a gap of 5 % of a diameter and a small random
    horizontal offset and lets them fall; ``lattice`` packs them 0.1 % apart with Gaussian
    velocities of ``velocity_sigma``."""

    c, g = r.container, r.grains
    rng, radii = seeded_radii(r)
    rmax = float(radii.max())
    if c.kind == "quasi2d":
        gap = c.gap if c.gap is not None else 2 * rmax
        if gap < 2 * rmax:
            raise SceneError(f"[container].gap = {gap:g}: must be at least one grain diameter {2 * rmax:g}")
        size = [0.032 if c.width is None else c.width, gap, 0.05 if c.height is None else c.height]
        periodic = (c.periodic_x, False, False)
    else:
        size = list(c.size)
        periodic = (c.kind == "periodic_box", c.kind == "periodic_box", False)
    driven = r.drive.kind != "none"
    wp = sections.params(c.walls)
    tang, arm = c.walls.tangential, c.walls.arm
    walls = [PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), params=wp, tangential=tang, arm=arm, driven=driven)]
    names_w = {"bottom": 0}
    has_top = getattr(c, "top", True)  # the quasi-2D layer always has its top wall
    if has_top:
        names_w["top"] = len(walls)
        walls.append(PlaneWall(point=(0.0, 0.0, size[2]), normal=(0.0, 0.0, -1.0), params=wp, tangential=tang, arm=arm, driven=driven))
    for axis in (0, 1):
        if periodic[axis]:
            continue
        side_tang = tang and c.kind != "quasi2d"  # table A.2: frictionless vertical walls of the layer
        side = ContactParams(kn=wp.kn) if c.kind == "quasi2d" else wp
        for lo_side, sign in ((True, 1.0), (False, -1.0)):
            point = [0.0, 0.0, 0.0]
            point[axis] = 0.0 if lo_side else size[axis]
            normal = [0.0, 0.0, 0.0]
            normal[axis] = sign
            names_w[f"{'xy'[axis]}{'-' if lo_side else '+'}"] = len(walls)
            walls.append(PlaneWall(point=tuple(point), normal=tuple(normal), params=side, tangential=side_tang, arm=arm,
                                   driven=driven))
    spacing = 2 * rmax * (1.05 if g.fill == "pour" else 1.001)
    counts = []
    origin = []
    for axis in (0, 1):
        if periodic[axis]:
            n = int(size[axis] // spacing)
            counts.append(n)
            origin.append(0.5 * size[axis] / max(n, 1))
        else:
            n = int((size[axis] - 2 * rmax) // spacing) + 1
            counts.append(n)
            origin.append(rmax + 0.5 * (size[axis] - 2 * rmax - (n - 1) * spacing))
    layers = int((size[2] - 2 * rmax) // spacing) + 1
    room = counts[0] * counts[1] * layers
    if counts[0] < 1 or counts[1] < 1 or room < g.count:
        raise SceneError(f"[grains].count = {g.count} does not fit in the container: room for {room} grains "
                         f"at a lattice spacing of {spacing:g} m")
    step_x = size[0] / counts[0] if periodic[0] else spacing
    step_y = size[1] / counts[1] if periodic[1] else spacing
    idx = np.arange(g.count)
    ix, iy, iz = idx % counts[0], (idx // counts[0]) % counts[1], idx // (counts[0] * counts[1])
    pos = np.stack([origin[0] + ix * step_x, origin[1] + iy * step_y, rmax + iz * spacing], axis=1)
    margin = domain_margin(r, rmax)
    lo = [0.0 if periodic[a] else -margin for a in range(3)]
    hi = [size[a] if periodic[a] else size[a] + margin for a in range(3)]
    if not has_top:
        hi[2] = size[2] + max(0.1, 20 * rmax)
    axis = (0.5 * size[0], 0.5 * size[1])
    system = System(walls=walls, **grain_arguments(r, threads, rng, radii, pos, names_w, len(walls), (lo, hi),
                                                   periodic, axis, planar=c.kind == "quasi2d"))
    return Built(system=system, axis=axis, walls=names_w,
                 info={"builder": "granrust.scenes.box", "size": size, "periodic": list(periodic),
                       "domain": [lo, hi]})


def domain_margin(r: ResolvedScene, rmax: float) -> float:
    """Room around a directly built container: grains bounce off its walls, which move by the drive amplitude."""
    return max(10 * rmax, 5 * (getattr(r.drive, "amplitude", 0.0) or 0.0))


def grain_arguments(r: ResolvedScene, threads: int, rng: np.random.Generator, radii: np.ndarray, pos: np.ndarray,
                    names_w: dict[str, int], n_walls: int, domain: tuple[list[float], list[float]],
                    periodic: tuple[bool, bool, bool], axis: tuple[float, float], *,
                    planar: bool = False) -> dict[str, Any]:
    """The System arguments of a directly built container but its walls (which the builder
    hands to System itself): the lattice ``pos`` lifted to where the drive has the
    container at t = 0, jittered sideways for a pour, with the scene's velocities and
    tracked observables among the ``n_walls`` walls named ``names_w``. ``planar`` keeps the
    grains in their y plane."""

    g, sim = r.grains, r.simulation
    si = sections.grain_species_index(r)
    species = r.species[si]
    motion = sections.motion(r)
    if motion is not None:
        pos += initial_displacement(motion) * np.asarray(motion.direction, dtype=float)
    if g.fill == "pour":
        jitter = 0.02 * float(radii.max()) * rng.uniform(-1.0, 1.0, size=(g.count, 2))
        if planar:
            jitter[:, 1] = 0.0
        pos[:, :2] += jitter
    vel = gaussian_velocities(g.count, g.velocity_sigma, sim.seed + 1) if g.velocity_sigma > 0 else None
    if vel is not None and planar:
        vel[:, 1] = 0.0
    young = species.young
    track = sections.tracked(r)
    tracked_walls = []
    if "wall_force" in track:
        wall = r.record.observables["wall_force"].wall
        index = wall if isinstance(wall, int) else names_w.get(wall)
        if index is None or index >= n_walls:
            raise SceneError(f"[record].wall_force.wall = {wall!r}: the container's walls are "
                             f"{', '.join(map(repr, names_w))} (indices 0-{n_walls - 1})")
        tracked_walls = [index]
    kwargs = tracking([name for name in track if name != "wall_force"], None, axis, tracked_walls)
    lo, hi = domain
    return dict(
        positions=pos, radii=radii, contacts=sections.contacts(r), velocities=vel,
        densities=species.density, species=np.full(g.count, si),
        domain=(tuple(lo), tuple(hi)), periodic=periodic, drive=motion, dt=sim.dt, threads=threads, convention=sim.convention,
        material=(young, species.poisson) if young is not None else None, **kwargs,
    )


def seeded_radii(r: ResolvedScene) -> tuple[np.random.Generator, np.ndarray]:
    """The scene's generator (for the pour's jitter) and the grains' radii: the species' size
    mix in its fractions, shuffled with the scene's seed as every builder does
    (:func:`granrust.scenes._common.grain_radii`)."""
    sizes = sections.grain_sizes(r)
    radii = grain_radii(r.grains.count, sizes["radius"], sizes["fractions"], r.simulation.seed)
    return np.random.default_rng(r.simulation.seed), radii

"""Reading a resolved scene (:class:`granrust.resolved.ResolvedScene`) for the builders.

Each container kind has one builder (:data:`granrust.scenes.BUILDERS`) that takes the
resolved scene's typed sections whole; the helpers here turn a section into the objects the
builders and :class:`granrust.System` take: the drive, contact parameters, the grain
species, the appendix-A table with the scene's values, the accumulators to switch on.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from granrust.errors import SceneError
from granrust.materials import TABLES, ContactParams, ThesisParameters
from granrust.observables import TRACKERS
from granrust.resolved import ContactSection, ResolvedScene, SpeciesSection, WallsSection
from granrust.scenes.scene import Built, Scene
from granrust.system import Motion, NoiseMotion, SineMotion


def motion(r: ResolvedScene) -> Motion | None:
    """The container's drive of ``[drive]`` (None for ``kind = "none"``); the noise's seed is
    ``[drive].seed + [simulation].seed``."""
    d = r.drive
    if d.kind == "sine":
        return SineMotion(amplitude=d.amplitude, frequency=d.frequency, phase=d.phase)
    if d.kind == "noise":
        return NoiseMotion(gamma=d.gamma, band=tuple(d.band), seed=d.seed + r.simulation.seed)
    return None


def params(row: ContactSection | WallsSection) -> ContactParams:
    """The contact parameters of a ``[[contact]]`` entry or of ``[container].walls``."""
    return ContactParams(kn=row.kn, kt=row.kt, gamma_n=row.gamma_n, gamma_t=row.gamma_t, mu=row.mu,
                         alpha_n=row.alpha_n)


def contacts(r: ResolvedScene) -> dict[tuple[int, int], ContactParams]:
    """The pair table over species indices, from ``[[contact]]``."""
    names = [s.name for s in r.species]
    return {(names.index(c.pair[0]), names.index(c.pair[1])): params(c) for c in r.contact}


def grain_species_index(r: ResolvedScene) -> int:
    return [s.name for s in r.species].index(r.grains.species)


def grain_species(r: ResolvedScene) -> SpeciesSection:
    """The ``[[species]]`` entry the grains are made of (``[grains].species``)."""
    return r.species[grain_species_index(r)]


def tracked(r: ResolvedScene) -> list[str]:
    """The recorded observables that accumulate every step (switched on at the build)."""
    return [name for name in TRACKERS if name in r.record.observables]


def thesis_parameters(r: ResolvedScene) -> ThesisParameters:
    """The scene's appendix-A table with the scene's materials put in (only those that differ
    from the table, so that the builder's provenance notes stay where nothing changed). The
    time step is not: the builder takes it once, from ``[simulation].dt``, and records the
    step it ran at (``dt`` of its record); the table keeps its own ``dt`` and ``t_ray``."""
    base = TABLES[r.table]
    sp = grain_species(r)
    changes: dict[str, Any] = {"grain": params(r.contact_of(sp.name, sp.name)), "wall": params(r.container.walls),
                               "density": sp.density}
    if sp.young is not None:
        changes.update(young=sp.young, poisson=sp.poisson)
    changes = {k: v for k, v in changes.items() if getattr(base, k) != v}
    return base.with_(**changes) if changes else base


def grain_sizes(r: ResolvedScene) -> dict[str, Any]:
    """The grain species' radius (one, or the list of a size mix) and number fractions, as
    the thesis builders take them."""
    sp = grain_species(r)
    if len(sp.radii) == 1:
        return {"radius": sp.radii[0], "fractions": None}
    return {"radius": list(sp.radii), "fractions": list(sp.fractions)}


def builder_arguments(r: ResolvedScene, threads: int) -> dict[str, Any]:
    """The arguments every thesis builder takes, from ``[simulation]``, ``[drive]``, the
    contact tables and ``[container].walls``."""
    sim, walls = r.simulation, r.container.walls
    drive = motion(r)
    return {"drive": drive if drive is not None else "static", "seed": sim.seed, "dt": sim.dt,
            "threads": threads, "params": thesis_parameters(r), "convention": sim.convention,
            "tangential_walls": walls.tangential, "wall_arm": walls.arm}


def tracking_arguments(r: ResolvedScene, builder: str) -> dict[str, Any]:
    """The ``track`` argument of a thesis builder for the recorded accumulating observables;
    they track the bottom wall's force only."""
    track = tracked(r)
    if not track:
        return {}
    entry = r.record.observables.get("wall_force")
    wall = "bottom" if entry is None else entry.wall
    if wall not in ("bottom", 0):
        raise SceneError(f"[record].wall_force.wall = {wall!r}: granrust.scenes.{builder} tracks the bottom "
                         "wall only (\"bottom\" or 0)")
    return {"track": track}


def built(made: Scene, builder: str) -> Built:
    """A thesis builder's :class:`Scene` as the driver's :class:`Built`."""
    walls = {} if made.bottom_wall is None else {"bottom": int(made.bottom_wall)}
    info = {"builder": f"granrust.scenes.{builder}", "builder_resolved": plain(made.resolved),
            "preparation": plain(made.preparation)}
    return Built(system=made.system, axis=tuple(map(float, made.axis))[:2], walls=walls, info=info)


def plain(value: Any) -> Any:
    """JSON-able copy of a builder's resolved dict (numpy scalars/arrays to Python)."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    return repr(value)


def refuse(r: ResolvedScene, section: str, keys: Mapping[str, Any], why: str) -> None:
    """Refuse the keys of ``[section]`` that the container's builder cannot honour: each
    ``key: default`` whose resolved value is not the default is an error naming it."""
    values = getattr(r, section)
    for key, default in keys.items():
        value = getattr(values, key, None)
        if value != default:
            raise SceneError(f"[{section}].{key} = {value!r}: {why}")

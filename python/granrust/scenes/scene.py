"""The object every scene builder returns."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from granrust.errors import SceneError
from granrust.system import Motion, System, Wall


@dataclass(frozen=True)
class Scene:
    """A ready-to-run system and what a run driver needs to know about it.

    ``system`` is built with the drive on and stands at t = 0; ``walls`` is the wall list
    in the system's order, ``bottom_wall`` the index in it of the wall that carries the
    packing (for the ``wall_force`` observable; ``None`` if there is none), ``axis`` the
    vertical axis ``(x, y)`` of the container (for ``collective_rotation`` and
    ``angular_momentum``); ``lid_wall`` the index of the lid's plane among the system's
    walls (the kernel appends it after ``walls``). ``resolved`` holds every parameter actually used, SI, with
    ``source`` notes citing the thesis (e.g. "table A.1"); it is plain data (numbers,
    strings, lists, dicts) so that it can be written to a run file. ``observables`` names
    the observables that make sense for the scene. ``preparation`` holds what the filling
    stage measured (pouring time, final kinetic energy, ...).
    """

    name: str
    system: System
    walls: tuple[Wall, ...]
    axis: tuple[float, float]
    bottom_wall: int | None
    drive: Motion | None
    resolved: dict
    observables: tuple[str, ...] = ()
    bodies: tuple[Any, ...] = ()
    lid: Any = None
    lid_wall: int | None = None
    preparation: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.bottom_wall is not None and not 0 <= self.bottom_wall < len(self.walls):
            raise SceneError(f"bottom_wall = {self.bottom_wall}: the scene has {len(self.walls)} walls")

    @property
    def n_grains(self) -> int:
        return self.system.n


@dataclass
class Built:
    """A scene turned into a system: the :class:`granrust.System` and what the driver needs.

    ``axis`` is the (x, y) of the vertical axis about which angles and angular momenta are
    measured; ``walls`` names wall indices (``{"bottom": 0, ...}``); ``info`` holds the
    values resolved during the build (stable dt, grain count, builder used)."""

    system: Any
    axis: tuple[float, float]
    walls: dict[str, int] = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def wall_index(self, wall: str | int, key: str = "[record].wall_force.wall") -> int:
        """The index of a wall given by name ("bottom", ...) or index (``key`` names the scene
        key that gave it, for the error)."""
        if isinstance(wall, int):
            return wall
        if wall not in self.walls:
            raise SceneError(f"{key} = {wall!r}: the container's walls are "
                             f"{', '.join(map(repr, self.walls)) or '(none named)'}, or give an index")
        return self.walls[wall]

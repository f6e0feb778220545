"""The resolved scene: one frozen dataclass per section of a scene file.

:func:`granrust.scenefile.resolve` validates a parsed scene and fills in every omitted value
(its thesis default, appendix A); the result is a :class:`ResolvedScene` holding one typed
section object per section (docs/scene-format.md is the reference of every key). The
builders of :mod:`granrust.scenes` read these attributes.

Every section has ``to_dict()``, the JSON-able form the run file records (``resolved``
attribute) and the campaign hashes; it is the form :func:`granrust.scenefile.resolve` had
before the sections were typed, key for key, so that run files and campaign hashes do not
change. ``ResolvedScene.from_dict`` reads it back (a run file's or checkpoint's scene when
a run is resumed). Arrays are tuples here and lists in the dict form. Units are SI: m, kg,
s, N/m^(3/2) for the Hertz stiffnesses (eq. 2.2), Pa for Young's modulus.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar, Mapping, Union


def _plain(value: Any) -> Any:
    """The JSON-able form of a field: sections as dicts, tuples as lists."""
    if isinstance(value, _Section):
        return value.to_dict()
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _frozen(value: Any) -> Any:
    """A dict form's arrays as (nested) tuples."""
    if isinstance(value, (list, tuple)):
        return tuple(_frozen(v) for v in value)
    return value


@dataclass(frozen=True)
class _Section:
    """A section's fields; those named in ``OPTIONAL`` are left out of the dict form when
    None (the resolved dict only had them when they applied)."""

    OPTIONAL: ClassVar[tuple[str, ...]] = ()

    def to_dict(self) -> dict[str, Any]:
        """The section as the JSON-able dict the run file records."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)
                if not (f.name in self.OPTIONAL and getattr(self, f.name) is None)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "_Section":
        """The section of a dict form (:meth:`to_dict`'s inverse)."""
        return cls(**{k: _frozen(v) for k, v in data.items()})


@dataclass(frozen=True)
class SimulationSection(_Section):
    """``[simulation]``: the run's length, time step and seed."""

    duration: float  #: simulated time (s)
    dt: float  #: time step (s), given or ``dt_fraction`` of the Rayleigh time
    dt_fraction: float  #: dt / t_ray
    rayleigh_time: float  #: Rayleigh time of the smallest grain (s, eq. 2.6)
    n_steps: int  #: round(duration / dt)
    seed: int  #: the scene's seed (pour, radii shuffle, noise drive with [drive].seed)
    threads: int  #: kernel threads (0: all cores)
    convention: str  #: "granrust" or "lammps" (LAMMPS' legacy gran/hertz/history)


@dataclass(frozen=True)
class SpeciesSection(_Section):
    """``[[species]]``: a kind of grain; one radius, or a size mix in number fractions."""

    name: str
    radii: tuple[float, ...]  #: radius of each size (m)
    fractions: tuple[float, ...]  #: number fraction of each size (sum 1)
    density: float  #: kg/m^3
    young: float | None  #: Young's modulus (Pa), or None (inferred from kn, eq. 2.5)
    poisson: float | None  #: Poisson ratio, given with young


@dataclass(frozen=True)
class _ContactLaw(_Section):
    """The contact parameters shared by ``[[contact]]`` and ``[container].walls`` (eqs. 2.2-2.4)."""

    kn: float  #: normal Hertz stiffness (N/m^(3/2))
    kt: float  #: tangential stiffness (N/m^(3/2))
    gamma_n: float  #: normal damping (1/(m s)), or 0 when it comes from restitution (tsuji: alpha_n)
    gamma_t: float  #: tangential damping (1/(m s))
    mu: float  #: Coulomb friction coefficient
    damping: str  #: damping law: "thesis" or "tsuji"
    alpha_n: float  #: tsuji damping coefficient (0 for the thesis' law)
    restitution: float | None = None  #: coefficient of restitution asked for, if any
    reference_speed: float | None = None  #: impact speed (m/s) at which the thesis' law gives it
    reff: float | None = None  #: effective radius (m) the restitution map used
    meff: float | None = None  #: effective mass (kg) the restitution map used

    OPTIONAL: ClassVar[tuple[str, ...]] = ("restitution", "reference_speed", "reff", "meff", "source")


@dataclass(frozen=True)
class ContactSection(_ContactLaw):
    """``[[contact]]``: the contact law of one pair of species (every pair has one)."""

    pair: tuple[str, str] = ("", "")  #: the two species' names
    source: str | None = None  #: where the values come from ("table A.1", "given", "eq. 2.5", ...)


@dataclass(frozen=True)
class WallsSection(_ContactLaw):
    """``[container].walls``: the grain-wall contact law of the container's walls."""

    tangential: bool = True  #: tangential interaction with the walls on
    arm: str = "contact"  #: lever arm of the wall's tangential force: "contact" or "surface"
    source: str | None = None  #: set when the damping comes from restitution


@dataclass(frozen=True)
class _Container(_Section):
    kind: str
    walls: WallsSection

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "_Container":
        rest = {k: _frozen(v) for k, v in data.items() if k != "walls"}
        return cls(walls=WallsSection.from_dict(data["walls"]), **rest)


@dataclass(frozen=True)
class ConeCylinderContainer(_Container):
    """``[container]`` of kind "cone_cylinder": the experiment's cone-based cylinder (sec. 2.2.1)."""

    diameter: float  #: m
    height: float  #: m, to the rim
    volume: float  #: m^3
    top: bool  #: a plane at the rim


@dataclass(frozen=True)
class BoxContainer(_Container):
    """``[container]`` of kind "box" or "periodic_box" (the latter periodic in x and y, sec. 5.1.1)."""

    size: tuple[float, float, float]  #: m
    top: bool  #: a static top wall at size[2]


@dataclass(frozen=True)
class Quasi2DContainer(_Container):
    """``[container]`` of kind "quasi2d": the vertical layer of chapter 5."""

    width: float | None  #: m (None: the builder's default)
    gap: float | None  #: distance between the vertical walls (m; None: 2 R_max)
    height: float | None  #: top wall (m; None: the builder's default)
    periodic_x: bool


@dataclass(frozen=True)
class MeshContainer(_Container):
    """``[container]`` of kind "mesh": a triangulated STL container."""

    path: str  #: absolute path of the STL file
    scale: float  #: factor from the file's units to m
    sha256: str  #: digest of the file, checked again at the build
    triangles: int
    bounds: tuple[tuple[float, float, float], tuple[float, float, float]]  #: scaled bounding box (m)


Container = Union[ConeCylinderContainer, BoxContainer, Quasi2DContainer, MeshContainer]
CONTAINER_CLASSES: dict[str, type] = {"cone_cylinder": ConeCylinderContainer, "box": BoxContainer,
                                      "periodic_box": BoxContainer, "quasi2d": Quasi2DContainer,
                                      "mesh": MeshContainer}


@dataclass(frozen=True)
class SineDrive(_Section):
    """``[drive]`` of kind "sine": z(t) = A sin(2 pi f t + phase) (eq. 6.1)."""

    kind: str  #: "sine"
    frequency: float  #: Hz
    gamma: float  #: A (2 pi f)^2 / g
    amplitude: float  #: m
    phase: float  #: rad


@dataclass(frozen=True)
class NoiseDrive(_Section):
    """``[drive]`` of kind "noise": band-limited white noise of rms acceleration gamma g / sqrt(2)."""

    kind: str  #: "noise"
    band: tuple[float, float]  #: Hz
    gamma: float  #: sqrt(2) a_rms / g
    seed: int  #: added to [simulation].seed


@dataclass(frozen=True)
class NoDrive(_Section):
    """``[drive]`` of kind "none" (or no ``[drive]``): the container stands still."""

    kind: str = "none"


Drive = Union[SineDrive, NoiseDrive, NoDrive]
DRIVE_CLASSES: dict[str, type] = {"sine": SineDrive, "noise": NoiseDrive, "none": NoDrive}


@dataclass(frozen=True)
class GrainsSection(_Section):
    """``[grains]``: how many grains of which species, and how they are placed."""

    species: str  #: the [[species]] name
    fill: str  #: "pour", "hex" or "lattice"
    count: int | None  #: number of grains (None: the hex layout's own)
    velocity_sigma: float | None  #: std. dev. of the initial velocity components (m/s)
    defects: str | None = None  #: the hex layout of fig. 5.1 (fill = "hex" only)

    OPTIONAL: ClassVar[tuple[str, ...]] = ("defects",)

    def to_dict(self) -> dict[str, Any]:
        out = {"species": self.species, "fill": self.fill}
        if self.defects is not None:
            out["defects"] = self.defects
        out.update(count=self.count, velocity_sigma=self.velocity_sigma)
        return out


@dataclass(frozen=True)
class VaneSection(_Section):
    """``[vane]``: the vane of sec. 2.2.1, free or driven by a torque."""

    mode: str  #: "free" or "torque"
    torque: float  #: N m (0 when free)
    n_long: int  #: spheres along the blade
    n_high: int  #: spheres up the blade
    sphere_radius: float  #: m
    sphere_mass: float  #: kg
    angle: float  #: initial angle (rad)
    centre: tuple[float, float, float] | None  #: m (None: the builder's rule)


@dataclass(frozen=True)
class LidSection(_Section):
    """``[lid]``: the lid of sec. 6.2 resting on the packing."""

    mass: float  #: kg
    height: float | None  #: m (None: settled on the bed)


@dataclass(frozen=True)
class ObservableRecord(_Section):
    """One ``[record]`` entry: an observable sampled every ``every`` steps."""

    interval: float  #: s, = every * dt
    every: int  #: steps between samples
    tolerance: float | None = None  #: observables with a tolerance option (coordination's gap, m; bottom_layer's height, R)
    wall: str | int | None = None  #: observables with a wall option (wall_force, bottom_layer): the wall's name or index

    OPTIONAL: ClassVar[tuple[str, ...]] = ("tolerance", "wall")


@dataclass(frozen=True)
class FramesRecord(_Section):
    """``[record].frames``: snapshots of the grains every ``every`` steps."""

    interval: float  #: s, = every * dt
    every: int
    subset: str | int  #: "all" or the number of grains recorded


@dataclass(frozen=True)
class RecordSection(_Section):
    """``[record]``: the observables to sample (by registry name) and the frames."""

    observables: dict[str, ObservableRecord]
    frames: FramesRecord | None = None

    def __contains__(self, name: str) -> bool:
        return name in self.observables or (name == "frames" and self.frames is not None)

    def to_dict(self) -> dict[str, Any]:
        out = {name: entry.to_dict() for name, entry in self.observables.items()}
        if self.frames is not None:
            out["frames"] = self.frames.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RecordSection":
        frames = data.get("frames")
        return cls(observables={k: ObservableRecord.from_dict(v) for k, v in data.items() if k != "frames"},
                   frames=None if frames is None else FramesRecord.from_dict(frames))


@dataclass(frozen=True)
class ResolvedScene:
    """A validated scene with every value filled in: one typed object per section.

    ``table`` names the appendix-A table whose values are the defaults ("table A.1",
    "table A.2" or "table A.3"); every pair of species has its ``contact`` entry, in the
    order (0, 0), (0, 1), ..., (1, 1), ...
    """

    table: str
    species: tuple[SpeciesSection, ...]
    contact: tuple[ContactSection, ...]
    container: Container
    drive: Drive
    grains: GrainsSection
    vane: VaneSection | None
    lid: LidSection | None
    simulation: SimulationSection
    record: RecordSection

    def to_dict(self) -> dict[str, Any]:
        """The JSON-able resolved scene the run file records; ``seed``, ``dt`` and
        ``rayleigh_time`` repeat ``[simulation]``'s at the top level."""
        out = {f.name: _plain(getattr(self, f.name)) for f in fields(self)}
        out.update(seed=self.simulation.seed, dt=self.simulation.dt, rayleigh_time=self.simulation.rayleigh_time)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ResolvedScene":
        """The scene of a dict form (:meth:`to_dict`'s inverse; extra top-level keys are ignored)."""
        container, drive = data["container"], data["drive"]
        return cls(
            table=data["table"],
            species=tuple(SpeciesSection.from_dict(s) for s in data["species"]),
            contact=tuple(ContactSection.from_dict(c) for c in data["contact"]),
            container=CONTAINER_CLASSES[container["kind"]].from_dict(container),
            drive=DRIVE_CLASSES[drive["kind"]].from_dict(drive),
            grains=GrainsSection.from_dict(data["grains"]),
            vane=None if data["vane"] is None else VaneSection.from_dict(data["vane"]),
            lid=None if data["lid"] is None else LidSection.from_dict(data["lid"]),
            simulation=SimulationSection.from_dict(data["simulation"]),
            record=RecordSection.from_dict(data["record"]),
        )

    def species_named(self, name: str) -> SpeciesSection:
        """The ``[[species]]`` entry called ``name``."""
        return next(s for s in self.species if s.name == name)

    def contact_of(self, a: str, b: str) -> ContactSection:
        """The ``[[contact]]`` entry of the pair of species ``a`` and ``b`` (either order)."""
        return next(c for c in self.contact if c.pair in ((a, b), (b, a)))


__all__ = ["BoxContainer", "ConeCylinderContainer", "ContactSection", "Container", "Drive", "FramesRecord",
           "GrainsSection", "LidSection", "MeshContainer", "NoDrive", "NoiseDrive", "ObservableRecord",
           "Quasi2DContainer", "RecordSection", "ResolvedScene", "SimulationSection", "SineDrive",
           "SpeciesSection", "VaneSection", "WallsSection"]

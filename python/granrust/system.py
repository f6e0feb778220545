"""Building and stepping a DEM system from numpy arrays.

The physics is in the Rust kernel (``granrust._core``); this module fills in the thesis
defaults, checks what only Python knows (the dataclasses' own fields) and converts its
dataclasses to the binding's typed specs (``_core.Wall``, ``_core.Drive``, ``_core.Clump``,
``_core.Lid``, ``_core.Tracking``, ``_core.Grains``, ``_core.Domain``), which the kernel
checks.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence, TypeVar, Union

import numpy as np

from granrust import _core
from granrust.errors import SceneError
from granrust.materials import GRAIN_DENSITY, LID_MASS, ROW, STEEL_STEEL, STEEL_WALL, ContactParams, rayleigh_material
from granrust.observables import DEFAULT_TOLERANCE, REGISTRY

STANDARD_GRAVITY = 9.81
_T = TypeVar("_T")


@dataclass(frozen=True)
class SineMotion:
    """Wall displacement ``A sin(2 pi f t + phase)`` along ``direction`` (thesis eq. 1.2)."""

    amplitude: float
    frequency: float
    phase: float = 0.0
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)

    @classmethod
    def from_gamma(cls, gamma: float, frequency: float, *, phase: float = 0.0,
                   g: float = STANDARD_GRAVITY) -> "SineMotion":
        """Amplitude from the shaking parameter ``Gamma = A (2 pi f)^2 / g``."""
        return cls(amplitude=gamma * g / (2 * math.pi * frequency) ** 2, frequency=frequency, phase=phase)

    @property
    def gamma(self) -> float:
        return self.amplitude * (2 * math.pi * self.frequency) ** 2 / STANDARD_GRAVITY

    def to_core(self) -> _core.Drive:
        """The binding's drive spec."""
        return _core.Drive.sine(float(self.amplitude), float(self.frequency), float(self.phase),
                                tuple(map(float, self.direction)))

    def at(self, t: float) -> tuple[float, float]:
        """Displacement and velocity along ``direction`` at time ``t``."""
        w = 2 * math.pi * self.frequency
        return self.amplitude * math.sin(w * t + self.phase), self.amplitude * w * math.cos(w * t + self.phase)


@dataclass(frozen=True)
class NoiseMotion:
    """Band-limited Gaussian displacement, the experiment's shaker signal (sec. 2.1.1).

    A random-phase multisine of ``components`` equal-amplitude accelerations evenly spread
    over ``band`` (a flat acceleration spectrum in the band, empty outside), reproducible
    from ``seed``. Gamma is defined as ``sqrt(2) a_rms / g``, the peak acceleration of the
    sine with the same mean-square acceleration, so that a single component recovers the
    sine's ``A (2 pi f)^2 / g``. The signal repeats after ``components / (f2 - f1)`` s.
    """

    gamma: float
    band: tuple[float, float] = (200.0, 400.0)
    seed: int = 0
    components: int = 4096
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def to_core(self) -> _core.Drive:
        """The binding's drive spec."""
        return _core.Drive.noise(float(self.gamma), tuple(map(float, self.band)), int(self.components),
                                 int(self.seed), tuple(map(float, self.direction)), STANDARD_GRAVITY)


Motion = Union[SineMotion, NoiseMotion]


@dataclass(frozen=True, kw_only=True)
class _Wall:
    """Fields every wall has. ``arm`` is where the tangential force acts on a grain:
    ``"contact"`` (granrust's default, ``R - delta/2`` from the centre, as for grain pairs)
    or ``"surface"`` (``R``, LAMMPS' ``fix wall/gran`` rule, for side-by-side comparisons).
    ``driven``: the wall belongs to the container, which moves with the system's ``drive``
    (given once, to :class:`System`); other walls stand still."""

    params: ContactParams = STEEL_WALL
    tangential: bool = True
    arm: str = "contact"
    driven: bool = False

    def _common(self, clip_attraction: bool) -> dict:
        """The keyword arguments every ``_core.Wall`` constructor takes (the binding checks ``arm``)."""
        return {"contact": self.params.to_core(clip_attraction), "tangential": bool(self.tangential),
                "arm": str(self.arm), "driven": bool(self.driven)}


@dataclass(frozen=True, kw_only=True)
class PlaneWall(_Wall):
    """An infinite plane through ``point`` whose unit ``normal`` points into the domain."""

    point: tuple[float, float, float]
    normal: tuple[float, float, float]

    def to_core(self, clip_attraction: bool) -> _core.Wall:
        return _core.Wall.plane(tuple(map(float, self.point)), tuple(map(float, self.normal)),
                                **self._common(clip_attraction))


@dataclass(frozen=True, kw_only=True)
class CylinderWall(_Wall):
    """The inner surface of a vertical cylinder of ``radius`` around the axis ``(x, y)``."""

    radius: float
    axis: tuple[float, float] = (0.0, 0.0)

    def to_core(self, clip_attraction: bool) -> _core.Wall:
        return _core.Wall.cylinder(float(self.radius), tuple(map(float, self.axis)), **self._common(clip_attraction))


@dataclass(frozen=True, kw_only=True)
class ConeWall(_Wall):
    """A funnel with its apex down at ``apex``: the surface ``z = z_apex + rho tan(slope)``
    (``slope`` in rad above the horizontal); grains live above it. A grain touches the near
    generator of its meridian plane and, within a few micrometres of the axis, the opposite
    one and (with friction) the two side generators a quarter turn away: up to four
    contacts with their own histories round the ring it touches there, so the lateral force
    goes continuously through zero on the axis and a grain cannot roll round the axis
    undamped (module ``wall::cone`` of the kernel; docs/accuracy.md)."""

    apex: tuple[float, float, float]
    slope: float

    def to_core(self, clip_attraction: bool) -> _core.Wall:
        return _core.Wall.cone(tuple(map(float, self.apex)), float(self.slope), **self._common(clip_attraction))


@dataclass(frozen=True, kw_only=True, eq=False)
class MeshWall(_Wall):
    """A triangle mesh (parry): ``vertices`` (V, 3) in m, ``triangles`` (T, 3) vertex indices.
    Contact is with the closest point of the mesh; both sides repel grains."""

    vertices: np.ndarray
    triangles: np.ndarray

    def __post_init__(self) -> None:
        check_mesh(self.vertices, self.triangles, "MeshWall")

    @classmethod
    def from_stl(cls, path: str, *, scale: float = 1.0, **kwargs: object) -> "MeshWall":
        """Read an ASCII or binary STL file; ``scale`` converts its units to m."""
        vertices, triangles = read_stl(path)
        return cls(vertices=vertices * scale, triangles=triangles, **kwargs)

    def to_core(self, clip_attraction: bool) -> _core.Wall:
        v = np.ascontiguousarray(self.vertices, dtype=np.float64)
        t = np.ascontiguousarray(self.triangles, dtype=np.int64)
        return _core.Wall.mesh(v, t, **self._common(clip_attraction))


Wall = Union[PlaneWall, CylinderWall, ConeWall, MeshWall]


def read_stl(path: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (deduplicated) and triangles of an ASCII or binary STL file."""
    with open(path, "rb") as f:
        return parse_stl(f.read(), path)


def parse_stl(data: bytes, path: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (deduplicated) and triangles of the contents of an STL file (``path`` names it
    in errors)."""
    if data[:5].lower() == b"solid" and b"facet" in data[:1024]:
        try:
            coords = [list(map(float, line.split()[1:4])) for line in data.decode().splitlines()
                      if line.strip().startswith("vertex")]
            corners = np.array(coords, dtype=np.float64).reshape(-1, 3, 3)
        except (ValueError, UnicodeDecodeError) as exc:
            raise SceneError(f"{path}: not a readable ASCII STL file ({exc})") from None
    else:
        record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
        count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0]) if len(data) >= 84 else -1
        if count < 0 or len(data) < 84 + count * record.itemsize:
            raise SceneError(f"{path}: not an STL file (too short for a binary STL of {max(count, 0)} triangles, "
                             "and no ASCII 'solid ... facet' header)")
        corners = np.frombuffer(data, dtype=record, count=count, offset=84)["v"].astype(np.float64)
    if len(corners) == 0:
        raise SceneError(f"{path}: no triangles found in the STL file")
    bad = unusable_triangle(corners)
    if bad is not None:
        i, what, count = bad
        raise SceneError(f"{path}: facet {i + 1} of {len(corners)} (counted from 1 in file order) {what}: "
                         f"corners {_corners_text(corners[i])}{_in_all(count, 'facets')}; repair or remove it")
    vertices, inverse = np.unique(corners.reshape(-1, 3), axis=0, return_inverse=True)
    return vertices, inverse.reshape(-1, 3)


#: A triangle whose height is below this fraction of its longest edge is degenerate (its
#: corners coincide or are collinear, to round-off): it has no normal to push a grain along.
DEGENERATE_HEIGHT = 1e-12


def unusable_triangle(corners: np.ndarray) -> tuple[int, str, int] | None:
    """The first triangle of ``corners`` (T, 3, 3) that a mesh wall cannot use, as (its
    index, what is wrong with it, the number of such triangles); None if all are usable.
    Unusable: a non-finite corner (NaN or inf), or degenerate (zero area)."""
    finite = np.isfinite(corners).all(axis=(1, 2))
    if not finite.all():
        bad = np.flatnonzero(~finite)
        return int(bad[0]), "has a non-finite vertex", len(bad)
    edges = corners[:, [1, 2, 2]] - corners[:, [0, 0, 1]]
    twice_area = np.linalg.norm(np.cross(edges[:, 0], edges[:, 1]), axis=1)
    longest = np.linalg.norm(edges, axis=2).max(axis=1)
    bad = np.flatnonzero(twice_area <= DEGENERATE_HEIGHT * longest**2)  # height = twice_area / longest
    if len(bad):
        return int(bad[0]), "is degenerate (zero area: coincident or collinear corners)", len(bad)
    return None


def check_mesh(vertices: np.ndarray, triangles: np.ndarray, where: str) -> None:
    """Refuse a mesh given as arrays that a mesh wall cannot use: wrong shapes, vertex
    indices out of range, unusable triangles (:func:`unusable_triangle`); ``where`` starts
    the message."""
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles)
    if v.ndim != 2 or v.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 3:
        raise SceneError(f"{where}: mesh vertices must be (V, 3) and triangles (T, 3), got {v.shape} and {t.shape}")
    if t.size and (not np.issubdtype(t.dtype, np.integer) or t.min() < 0 or t.max() >= len(v)):
        raise SceneError(f"{where}: triangles must be integer indices into the {len(v)} vertices")
    bad = unusable_triangle(v[t])
    if bad is not None:
        i, what, count = bad
        raise SceneError(f"{where}: triangles[{i}] = {t[i].tolist()} {what}: corners {_corners_text(v[t[i]])}"
                         + _in_all(count, "triangles"))


def _corners_text(corners: np.ndarray) -> str:
    return ", ".join("(" + ", ".join(f"{x:.6g}" for x in corner) + ")" for corner in corners)


def _in_all(count: int, things: str) -> str:
    return f"; {count} {things} in all have this fault" if count > 1 else ""


def _indexed(name: str, index: int, convert: Callable[..., _T], *args: object) -> _T:
    """``convert(*args)``, its error naming the item as ``name[index]`` (the binding's spec
    does not know where in the list it goes)."""
    try:
        return convert(*args)
    except SceneError as exc:
        raise SceneError(f"{name}[{index}]: {exc}") from None


def _check_drive(drive: Motion | None, walls: Sequence[Wall]) -> None:
    """The drive moves the driven walls: a drive needs one, and a driven wall needs it."""
    driven = [i for i, w in enumerate(walls) if w.driven]
    if drive is None and driven:
        raise SceneError(f"walls[{driven[0]}] is driven, but the System has no drive (give drive=SineMotion(...) "
                         "or NoiseMotion(...))")
    if drive is not None and not driven:
        raise SceneError(f"drive = {drive!r} moves no wall: set driven=True on the container's walls")


@dataclass(frozen=True)
class Vane:
    """The vane tracer (thesis sec. 2.2.1): ``n_long x n_high`` spheres of radius
    ``sphere_radius`` at a centre spacing of one radius, glued into a blade that turns about
    the vertical axis through ``centre`` only (``mode="free"``) or is driven by a constant
    ``torque`` in N m (``mode="torque"``, sec. 6.2). With the defaults the blade is
    33 x 6 x 15 mm, the surface has valleys of depth R(1 - sqrt(3)/2), and the moment of
    inertia is sum m (rho^2 + 2/5 R^2) = 351.9 g mm^2 (the real vane: 353 g mm^2).
    ``params`` is the grain-vane contact: steel-steel, as in the thesis (table A.1 note).
    The vane is fixed in the lab frame (mechanically isolated from the container)."""

    centre: tuple[float, float, float]
    mode: str = "free"
    torque: float = 0.0
    n_long: int = 10
    n_high: int = 4
    sphere_radius: float = 3e-3
    sphere_mass: float = 0.113e-3
    params: ContactParams = STEEL_STEEL
    angle: float = 0.0
    omega: float = 0.0

    def __post_init__(self) -> None:
        if self.mode not in ("free", "torque"):
            raise SceneError(f"vane.mode = {self.mode!r}: expected 'free' or 'torque'")
        if self.mode == "free" and self.torque != 0.0:
            raise SceneError("vane.torque is only used with mode = 'torque'")
        for name in ("n_long", "n_high"):
            if getattr(self, name) < 1:
                raise SceneError(f"vane.{name} = {getattr(self, name)}: must be >= 1")
        for name in ("sphere_radius", "sphere_mass"):
            if not getattr(self, name) > 0:
                raise SceneError(f"vane.{name} = {getattr(self, name)}: must be > 0")

    def sphere_positions(self) -> np.ndarray:
        """Centres of the spheres, (n_long * n_high, 3): along the blade at ``angle`` from x."""
        r = self.sphere_radius
        along = (np.arange(self.n_long) - (self.n_long - 1) / 2) * r
        up = (np.arange(self.n_high) - (self.n_high - 1) / 2) * r
        a, u = np.meshgrid(along, up, indexing="ij")
        c, s_ = math.cos(self.angle), math.sin(self.angle)
        return np.column_stack([self.centre[0] + c * a.ravel(), self.centre[1] + s_ * a.ravel(),
                                self.centre[2] + u.ravel()])

    @property
    def inertia(self) -> float:
        """Moment of inertia about the axis, kg m^2."""
        x = self.sphere_positions()
        rho2 = (x[:, 0] - self.centre[0]) ** 2 + (x[:, 1] - self.centre[1]) ** 2
        return float(np.sum(self.sphere_mass * (rho2 + 0.4 * self.sphere_radius**2)))


@dataclass(frozen=True)
class Lid:
    """A horizontal plate of ``mass`` (218 g in sec. 6.2) whose lower face, the plane
    ``z = height``, rests on the grains; it moves vertically only, under gravity and the
    grains' forces."""

    height: float
    mass: float = LID_MASS
    params: ContactParams = STEEL_WALL

    def wall(self) -> "PlaneWall":
        return PlaneWall(point=(0.0, 0.0, self.height), normal=(0.0, 0.0, -1.0), params=self.params)

    def to_core(self, clip_attraction: bool) -> _core.Lid:
        """The binding's lid spec (the kernel checks the mass and the plane)."""
        return _core.Lid(self.wall().to_core(clip_attraction), float(self.mass))


Contacts = Union[ContactParams, Mapping[tuple[int, int], ContactParams]]


def rayleigh_time(radius_min: float, density: float, young: float, poisson: float) -> float:
    """Rayleigh time, thesis eq. 2.6: ``pi R_min sqrt(2(1+nu) rho / Y) / (0.163 nu + 0.8766)``."""
    return _core.rayleigh_time(radius_min, density, young, poisson)


def _unit(direction: Sequence[float]) -> np.ndarray:
    d = np.asarray(direction, dtype=np.float64)
    return d / np.linalg.norm(d)


def drive_start(motion: Motion) -> float:
    """Displacement of a drive at t = 0 along its direction: the kernel's value (for noise,
    its multisine with the seeded phases)."""
    return float(np.dot(_core.drive_start(motion.to_core())[0], _unit(motion.direction)))


def _vectors(name: str, value: object, n: int, default: float = 0.0) -> np.ndarray:
    if value is None:
        return np.full((n, 3), default, dtype=np.float64)
    a = np.ascontiguousarray(value, dtype=np.float64)
    if a.shape != (n, 3):
        raise SceneError(f"{name} must have shape ({n}, 3), got {a.shape}")
    return a


def _per_particle(name: str, value: object, n: int) -> np.ndarray:
    a = np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)))
    return a


def _species_named(contacts: Contacts) -> list[int]:
    """The species indices a contact table names (none for one ContactParams for all)."""
    return [] if isinstance(contacts, ContactParams) else [int(s) for pair in contacts for s in pair]


def _pair_table(contacts: Contacts, n_species: int) -> np.ndarray:
    table = np.full((n_species, n_species, len(ROW)), np.nan)
    if isinstance(contacts, ContactParams):
        table[:, :] = contacts.row()
    else:
        for (a, b), params in contacts.items():
            for s in (a, b):
                if not 0 <= s < n_species:
                    raise SceneError(f"contacts key ({a}, {b}) names species {s}, but there are {n_species}")
            table[a, b] = table[b, a] = params.row()
    missing = np.argwhere(np.isnan(table[:, :, 0]))
    if len(missing):
        a, b = missing[0]
        raise SceneError(f"contacts has no parameters for the species pair ({a}, {b})")
    return table


@dataclass
class System:
    """A system of spheres with Hertz–Mindlin contacts, walls and periodic boundaries.

    Arrays are per grain in the order given (the grain's *tag*); the kernel re-sorts grains
    internally but every array returned here is in tag order. Either ``densities`` or
    ``masses`` sets the masses (moment of inertia 2/5 m R^2). ``contacts`` is one
    :class:`ContactParams` for all pairs or a mapping ``{(a, b): params}`` over species.
    ``drive`` (a :class:`SineMotion` or :class:`NoiseMotion`) moves the walls marked
    ``driven``, the container, as one. The time step ``dt`` defaults to ``dt_fraction`` of the Rayleigh time (eq. 2.6) of the
    smallest grain, with the material ``(young, poisson)`` if given, else Young's modulus
    inferred from the self-contact ``kn`` of the first species through eq. 2.5 with the
    thesis steel's Poisson ratio 0.293.

    ``convention="lammps"`` reproduces LAMMPS' legacy ``gran/hertz/history`` for
    side-by-side runs: tangential force of grain pairs at ``R`` instead of ``R - delta/2``
    (which breaks conservation of angular momentum, thesis sec. 2.2.1) and the shear history
    projected onto the tangent plane after its increment instead of turned with its length
    kept. ``force`` holds contact forces only; gravity enters the integrator directly.

    ``edge_correction`` (default: on for ``convention="granrust"``, off for ``"lammps"``)
    corrects the impulse of contacts that begin or end inside a time step: velocity Verlet
    integrates the ``sqrt(delta)`` onset of the Hertz force with an error of order
    ``dt^(3/2)`` that depends on where the onset falls on the step grid; the correction
    (a Hurwitz-zeta term, ``dem-core`` module ``contact::edge``) removes it, which makes
    damped impacts second order and their restitution smooth in ``dt``.
    """

    positions: np.ndarray
    radii: np.ndarray | float
    contacts: Contacts = STEEL_STEEL
    velocities: np.ndarray | None = None
    omegas: np.ndarray | None = None
    densities: np.ndarray | float | None = GRAIN_DENSITY
    masses: np.ndarray | float | None = None
    species: np.ndarray | None = None
    walls: Sequence[Wall] = ()
    drive: Motion | None = None
    gravity: tuple[float, float, float] = (0.0, 0.0, -STANDARD_GRAVITY)
    domain: tuple[Sequence[float], Sequence[float]] | None = None
    periodic: tuple[bool, bool, bool] = (False, False, False)
    dt: float | None = None
    dt_fraction: float = 0.2
    material: tuple[float, float] | None = None
    skin: float | None = None
    threads: int = 0
    max_initial_overlap: float = 0.02
    rebuild: str = "auto"
    clip_attraction: bool = False
    convention: str = "granrust"
    edge_correction: bool | None = None
    bodies: Sequence[Vane] = ()
    lid: Lid | None = None
    axis: tuple[float, float] = (0.0, 0.0)
    track_collective: bool = False
    track_energy: bool = False
    track_walls: Sequence[int] = ()
    _core: _core.System = field(init=False, repr=False)

    def __post_init__(self) -> None:
        pos = np.ascontiguousarray(self.positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 3:
            raise SceneError(f"positions must have shape (N, 3), got {pos.shape}")
        n = len(pos)
        radii = _per_particle("radii", self.radii, n)
        species = np.zeros(n, dtype=np.int64) if self.species is None else np.ascontiguousarray(self.species, dtype=np.int64)
        if species.shape != (n,):
            raise SceneError(f"species must have shape ({n},), got {species.shape}")
        # a contact table may cover species that no grain has (a scene's unused species)
        n_species = max([int(species.max(initial=0)), *_species_named(self.contacts)]) + 1
        for name, values in (("radius", radii),):
            bad = np.flatnonzero(~(np.isfinite(values) & (values > 0)))
            if len(bad):
                raise SceneError(f"invalid value {name}[{bad[0]}] = {values[bad[0]]}: must be finite and > 0")
        masses = self._masses(radii, n)
        bad = np.flatnonzero(~(np.isfinite(masses) & (masses > 0)))
        if len(bad):
            raise SceneError(f"invalid value mass[{bad[0]}] = {masses[bad[0]]}: must be finite and > 0")
        table = _pair_table(self.contacts, n_species)
        self.resolved_dt = self._resolve_dt(radii, masses, table)
        if self.convention not in ("granrust", "lammps"):
            raise SceneError(f"convention = {self.convention!r}: expected 'granrust' or 'lammps'")
        if self.rebuild not in ("auto", "always"):
            raise SceneError(f"rebuild = {self.rebuild!r}: expected 'auto' or 'always'")
        lo, hi = self._resolve_domain(np.vstack([pos] + [v.sphere_positions() for v in self.bodies]), radii)
        pos, vel, omg, radii, masses, species, table = self._add_bodies(
            pos, _vectors("velocities", self.velocities, n), _vectors("omegas", self.omegas, n),
            radii, masses, species, table)
        _check_drive(self.drive, self.walls)
        clip = self.clip_attraction
        bodies = [_core.Clump(list(range(start, start + v.n_long * v.n_high)), tuple(map(float, v.centre)),
                              float(v.omega), float(v.torque))
                  for v, start in zip(self.bodies, self._body_starts)]
        self._n_grains = n
        self._built_angles = [float(v.angle) for v in self.bodies]
        self._core = _core.System(
            _core.Grains(pos, vel, omg, radii, masses, species), table,
            _core.Domain(lo, hi, tuple(map(bool, self.periodic))), tuple(map(float, self.gravity)), self.resolved_dt,
            clip_attraction=clip, walls=[_indexed("walls", i, w.to_core, clip) for i, w in enumerate(self.walls)],
            drive=None if self.drive is None else self.drive.to_core(), bodies=bodies,
            lid=None if self.lid is None else self.lid.to_core(clip),
            tracking=self._tracking(self.axis, self.track_collective, self.track_energy, self.track_walls),
            skin=self.skin, threads=self.threads, max_initial_overlap=self.max_initial_overlap,
            rebuild_every_step=self.rebuild == "always", lammps_legacy=self.convention == "lammps",
            edge_correction=self.convention == "granrust" if self.edge_correction is None else bool(self.edge_correction),
        )

    def _add_bodies(self, pos, vel, omg, radii, masses, species, table):
        """Append each vane's spheres as particles of a species of their own, whose contact
        with every grain species is the vane's ``params``."""
        self._body_starts = []
        for vane in self.bodies:
            k = table.shape[0]
            grown = np.empty((k + 1, k + 1, len(ROW)))
            grown[:k, :k] = table
            grown[k, :] = grown[:, k] = vane.params.row()
            table = grown
            x = vane.sphere_positions()
            m = len(x)
            self._body_starts.append(len(pos))
            pos = np.vstack([pos, x])
            vel = np.vstack([vel, np.zeros((m, 3))])
            omg = np.vstack([omg, np.zeros((m, 3))])
            radii = np.concatenate([radii, np.full(m, vane.sphere_radius)])
            masses = np.concatenate([masses, np.full(m, vane.sphere_mass)])
            species = np.concatenate([species, np.full(m, k, dtype=np.int64)])
        return pos, vel, omg, radii, masses, species, table

    def _masses(self, radii: np.ndarray, n: int) -> np.ndarray:
        if self.masses is not None:
            return _per_particle("masses", self.masses, n)
        if self.densities is None:
            raise SceneError("give densities or masses")
        rho = _per_particle("densities", self.densities, n)
        return rho * (4.0 / 3.0) * np.pi * radii**3

    def _resolve_dt(self, radii: np.ndarray, masses: np.ndarray, table: np.ndarray) -> float:
        if self.dt is not None:
            return float(self.dt)
        if not 0 < self.dt_fraction <= 1:
            raise SceneError(f"dt_fraction = {self.dt_fraction}: must be in (0, 1]")
        i = int(np.argmin(radii))
        density = masses[i] / ((4.0 / 3.0) * np.pi * radii[i] ** 3)
        young, poisson = rayleigh_material(self.material, table[0, 0, 0])
        self.rayleigh_time = rayleigh_time(radii[i], density, young, poisson)
        return self.dt_fraction * self.rayleigh_time

    def _resolve_domain(self, pos: np.ndarray, radii: np.ndarray) -> tuple[tuple, tuple]:
        if self.domain is not None:
            lo, hi = self.domain
            return tuple(map(float, lo)), tuple(map(float, hi))
        if len(pos) == 0:
            raise SceneError("an empty system needs an explicit domain")
        r = float(radii.max())
        lo, hi = pos.min(axis=0) - r, pos.max(axis=0) + r
        margin = np.maximum(0.5 * (hi - lo), 20 * r)
        return tuple(lo - margin), tuple(hi + margin)

    # -- stepping ---------------------------------------------------------------------
    def run(self, steps: int) -> None:
        """Advance ``steps`` time steps (GIL released; Ctrl-C honoured between chunks)."""
        if steps < 0:
            raise SceneError(f"steps = {steps}: must be >= 0")
        self._core.run(int(steps))

    def run_for(self, duration: float) -> None:
        """Advance by ``duration`` seconds, rounded to whole steps."""
        self.run(int(round(duration / self._core.dt)))

    # -- state ------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of grains (body spheres not included)."""
        return self._n_grains

    @property
    def time(self) -> float:
        return self._core.time

    @property
    def step(self) -> int:
        return self._core.step

    @property
    def stable_dt(self) -> float:
        """Stability bound of the stiffest contact (the check ``dt`` passed)."""
        return self._core.stable_dt

    @property
    def neighbour_builds(self) -> int:
        return self._core.neighbour_builds

    @property
    def position(self) -> np.ndarray:
        """Positions wrapped into the periodic box, (N, 3)."""
        return self._core.position[: self._n_grains]

    @property
    def unwrapped_position(self) -> np.ndarray:
        return self._core.unwrapped_position[: self._n_grains]

    @property
    def velocity(self) -> np.ndarray:
        return self._core.velocity[: self._n_grains]

    @property
    def omega(self) -> np.ndarray:
        return self._core.omega[: self._n_grains]

    @property
    def force(self) -> np.ndarray:
        return self._core.force[: self._n_grains]

    @property
    def torque(self) -> np.ndarray:
        return self._core.torque[: self._n_grains]

    @property
    def mass(self) -> np.ndarray:
        return self._core.mass[: self._n_grains]

    @property
    def radius(self) -> np.ndarray:
        return self._core.radius[: self._n_grains]

    def set_velocities(self, velocities: np.ndarray, omegas: np.ndarray | None = None) -> None:
        """Replace the grains' velocities (and spins); bodies keep their own."""
        v_all, w_all = self._core.velocity, self._core.omega
        v_all[: self._n_grains] = _vectors("velocities", velocities, self._n_grains)
        if omegas is not None:
            w_all[: self._n_grains] = _vectors("omegas", omegas, self._n_grains)
        self._core.set_velocities(v_all, w_all)

    # -- observables ------------------------------------------------------------------
    def kinetic_energy(self) -> tuple[float, float]:
        """(translational, rotational) kinetic energy, J."""
        return self._core.kinetic_energy()

    def elastic_energy(self) -> tuple[float, float]:
        """(normal Hertz 2/5 kn sqrt(Reff) delta^5/2, tangential spring) energy, J."""
        return self._core.elastic_energy()

    def potential_energy(self) -> float:
        return self._core.potential_energy()

    def momentum(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(linear, orbital angular, spin angular) momentum about the origin."""
        return self._core.momentum()

    def observe(self, name: str, *, wall: int | None = None, tolerance: float | None = None, body: int = 0) -> dict:
        """The observable ``name`` now (names and fields of the HDF5 contract, DESIGN.md):
        ``vane`` (theta, omega), ``lid`` (z, vz), ``collective_rotation`` (omega_c eq. 3.1,
        theta_c eq. 3.2; needs ``track_collective``), ``angular_momentum`` (m_ax, m_rot about
        ``axis``, sec. 3.1.4), ``center_of_mass`` (position, velocity), ``kinetic_energy``
        (translational, rotational), ``coordination`` (z, contacts closer than
        ``tolerance`` x the smaller radius count, sec. 5.2.1), ``wall_force`` (normal,
        tangential, profile of wall ``wall``; needs it in ``track_walls``),
        ``energy_balance`` (drive_work, dissipated, kinetic, potential, elastic, residual;
        needs ``track_energy``), ``moment_of_inertia`` (axial = sum m r^2 about ``axis``, eq.
        3.4), ``vane_kinetic_energy`` (kinetic = I omega^2/2 and inertia I of body ``body``,
        sec. 6.2), ``bottom_layer`` (vx_sum, count and per-grain compenetration of the grains
        within ``tolerance`` x R of plane wall ``wall``, default tolerance 0.5; fig. 5.5).
        Grain observables exclude body spheres; ``tolerance`` defaults to
        :data:`granrust.observables.DEFAULT_TOLERANCE`."""
        ax = tuple(map(float, self.axis))
        tol = DEFAULT_TOLERANCE.get(name, 0.0) if tolerance is None else float(tolerance)
        values = self._core.observe(name, axis=ax, wall=wall, tolerance=tol, body=body)
        if name in REGISTRY:
            for f in REGISTRY[name].fields:
                if f.shape == "per_grain":
                    values[f.name] = values[f.name][: self._n_grains]
        return values

    def drive_displacement(self) -> float:
        """Displacement of the driven walls along the drive's direction now (m), the kernel's
        own value (0 without a drive)."""
        if self.drive is None:
            return 0.0
        return float(np.dot(self._core.drive_state()[0], _unit(self.drive.direction)))

    def contact_count(self) -> int:
        return self._core.contact_count()

    # -- preparation stages: a running system changed, its grains and contacts kept -----
    def set_drive(self, drive: Motion | None, driven: Sequence[int]) -> None:
        """Switch the container's drive on (or off, ``None``): it moves the walls of index
        ``driven`` from now on; the grains and their contact histories carry over."""
        driven = set(map(int, driven))
        walls = [dataclasses.replace(w, driven=i in driven) for i, w in enumerate(self.walls)]
        _check_drive(drive, walls)
        flags = [w.driven for w in walls] + ([False] if self.lid is not None else [])
        self._core.set_drive(None if drive is None else drive.to_core(), flags)
        self.walls, self.drive = walls, drive

    def add_lid(self, lid: Lid) -> None:
        """Put ``lid`` on the grains (its plane becomes the last wall)."""
        if self.lid is not None:
            raise SceneError("add_lid: the system has a lid already")
        self._core.add_lid(lid.to_core(self.clip_attraction))
        self.lid = lid

    def remove_lid(self) -> None:
        self._core.remove_lid()
        self.lid = None

    def add_wall(self, wall: Wall) -> None:
        """Add a wall of the container (before any lid); ``wall.driven`` needs the drive."""
        if wall.driven and self.drive is None:
            raise SceneError("add_wall: the wall is driven, but the System has no drive (set_drive first)")
        self._core.add_wall(_indexed("walls", len(self.walls), wall.to_core, self.clip_attraction))
        self.walls = [*self.walls, wall]

    def set_vane_torque(self, torque: float, body: int = 0) -> None:
        """Drive vane ``body`` by a constant ``torque`` (N m; 0 frees it)."""
        self._core.set_applied_torque(int(body), float(torque))
        bodies = list(self.bodies)
        bodies[body] = dataclasses.replace(bodies[body], mode="torque" if torque else "free", torque=float(torque))
        self.bodies = bodies

    def set_tracking(self, *, axis: tuple[float, float] | None = None, track_collective: bool = False,
                     track_energy: bool = False, track_walls: Sequence[int] = ()) -> None:
        """Start the accumulating observables from now (those running before stop), with the
        constructor's arguments: Theta_c about ``axis``, the energy balance, the force
        records of ``track_walls``."""
        axis = self.axis if axis is None else (float(axis[0]), float(axis[1]))
        self._core.set_tracking(self._tracking(axis, track_collective, track_energy, track_walls))
        self.axis, self.track_collective, self.track_energy = axis, track_collective, track_energy
        self.track_walls = list(track_walls)

    @staticmethod
    def _tracking(axis: tuple[float, float], collective: bool, energy: bool, walls: Sequence[int]) -> _core.Tracking:
        return _core.Tracking(tuple(map(float, axis)) if collective else None, bool(energy), [int(w) for w in walls])

    def set_domain(self, domain: tuple[Sequence[float], Sequence[float]]) -> None:
        lo, hi = (tuple(map(float, b)) for b in domain)
        self._core.set_domain(_core.Domain(lo, hi, tuple(map(bool, self.periodic))))
        self.domain = (lo, hi)

    def translate(self, shift: Sequence[float]) -> None:
        """Move the grains, the bodies and the lid by ``shift`` (m)."""
        shift = tuple(map(float, shift))
        self._core.translate(shift)
        self.bodies = [dataclasses.replace(v, centre=tuple(c + d for c, d in zip(v.centre, shift))) for v in self.bodies]
        if self.lid is not None:
            self.lid = dataclasses.replace(self.lid, height=self.lid.height + shift[2])

    def restart_clock(self, time: float = 0.0) -> None:
        """Count the time from ``time`` at step 0: the run starts here, after the
        preparation. The system's fields then describe this state, so that a copy
        (``dataclasses.replace``) starts where this one stands (without its contact
        histories)."""
        # the kernel counts a body's turn from the build, or the last restart, and from now
        turned = [(float(self.observe("vane", body=k)["theta"]), float(self.observe("vane", body=k)["omega"]))
                  for k in range(len(self.bodies))]
        self._core.restart_clock(float(time))
        self.positions, self.velocities, self.omegas = self.position, self.velocity, self.omega
        self.bodies = [dataclasses.replace(v, angle=(a + theta) % (2 * math.pi), omega=omega)
                       for v, a, (theta, omega) in zip(self.bodies, self._built_angles, turned)]
        self._built_angles = [float(v.angle) for v in self.bodies]
        if self.lid is not None:
            self.lid = dataclasses.replace(self.lid, height=float(self.observe("lid")["z"]))

    def snapshot(self) -> _core.Snapshot:
        """The full dynamical state (a checkpoint): a :class:`granrust._core.Snapshot`, whose
        attributes are numpy arrays and whose ``to_arrays()`` is what a run file stores."""
        return self._core.snapshot()

    def restore(self, state: _core.Snapshot) -> None:
        """Continue from a :meth:`snapshot` of a system built from the same input."""
        self._core.restore(state)

    def start_from(self, state: _core.Snapshot, time: float) -> None:
        """Start a new run from a :meth:`snapshot` of a system with the same walls and
        bodies, at ``time``: its grains (with the forces of their last step), contact
        histories, bodies and drive phases, at this system's time step and rules; the
        trackers start afresh. A branch of the snapshot's run, not its continuation
        (:meth:`restore`)."""
        self._core.start_from(state, float(time))

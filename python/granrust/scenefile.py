"""Scene files (TOML): schema, validation, thesis defaults, and the dispatch to a builder.

A scene file describes everything a run needs; ``docs/scene-format.md`` is the reference of
every key. :func:`load` parses and validates the file *before anything runs*: unknown keys
(with a "did you mean" suggestion), wrong types, missing required values and out-of-range
numbers raise :class:`granrust.errors.SceneError` naming the key, e.g.
``[grains].count = -5: must be a positive integer``. The result is a :class:`Scene` holding
the text as given and the typed resolved scene (:class:`granrust.resolved.ResolvedScene`, one
frozen dataclass per section, every omitted value filled with its thesis default, appendix
A), whose dict form the driver writes to the run file.

:func:`build` hands the resolved scene to its container kind's one builder
(:data:`granrust.scenes.BUILDERS`), which returns a :class:`Built` (a :class:`granrust.System`
plus the metadata the driver needs: axis of the container, the bottom wall's index).
"""
from __future__ import annotations

import copy
import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import tomli_w

from granrust.errors import SceneError
from granrust.materials import (DAMPING_LAWS, GRAIN_DENSITY, GRAIN_RADIUS, LID_MASS, STEEL_POISSON, STEEL_YOUNG,
                                TABLES, ContactParams, rayleigh_material)
from granrust.observables import DEFAULT_TOLERANCE, REGISTRY
from granrust.resolved import (CONTAINER_CLASSES, ContactSection, Container, Drive, FramesRecord, GrainsSection,
                               LidSection, NoDrive, NoiseDrive, ObservableRecord, RecordSection, ResolvedScene,
                               SimulationSection, SineDrive, SpeciesSection, VaneSection, WallsSection)
from granrust.scenes.mesh import read_mesh_file
from granrust.scenes.scene import Built
from granrust.scenes.vane import DRIVE_TORQUE, VANE_N_HIGH, VANE_N_LONG, VANE_SPHERE_MASS, VANE_SPHERE_RADIUS

#: Observables a scene may record (the HDF5 contract, from the kernel's registry) and their options.
OBSERVABLE_OPTIONS: dict[str, tuple[str, ...]] = {name: o.options for name, o in REGISTRY.items()}

#: Relative tolerance of the sampling rule: an interval must lie within 1 % of a whole
#: number k >= 1 of time steps; samples are then taken exactly every k steps.
SAMPLING_TOLERANCE = 0.01

#: The default species: the thesis' steel grain (table A.1; Young's modulus softened).
STEEL = {"name": "steel", "radius": GRAIN_RADIUS, "density": GRAIN_DENSITY, "young": STEEL_YOUNG,
         "poisson": STEEL_POISSON}
DEFAULT_DT_FRACTION = 0.2
DEFAULT_FREQUENCY = 200.0
DEFAULT_NOISE_BAND = (200.0, 400.0)
HEX_DEFECTS = ("BL", "BR", "TL", "TR", "SD", "ND")

_REQUIRED = object()

#: The keys of each container kind's [container] section (besides kind and walls).
CONTAINER_KEYS = {
    "cone_cylinder": ("diameter", "height", "volume", "top"),
    "box": ("size", "top"),
    "periodic_box": ("size", "top"),
    "quasi2d": ("width", "gap", "height", "periodic_x"),
    "mesh": ("path", "scale"),
}
#: The keys of every other section (docs/scene-format.md describes each).
SECTION_KEYS = {
    "simulation": ("duration", "dt", "seed", "threads", "convention"),
    "species": ("name", "radius", "radii", "fractions", "density", "young", "poisson"),
    "contact": ("pair", "kn", "kt", "gamma_n", "gamma_t", "mu", "damping", "restitution", "reference_speed"),
    "container.walls": ("kn", "kt", "gamma_n", "gamma_t", "mu", "damping", "restitution", "reference_speed",
                        "tangential", "arm"),
    "drive.sine": ("kind", "frequency", "gamma", "amplitude", "phase"),
    "drive.noise": ("kind", "band", "gamma", "seed"),
    "grains": ("species", "count", "fill", "defects", "velocity_sigma"),
    "vane": ("mode", "torque", "n_long", "n_high", "sphere_radius", "sphere_mass", "angle", "centre"),
    "lid": ("mass", "height"),
    "record.frames": ("interval", "subset"),
}


# ----------------------------------------------------------------------------- checking
def _kind_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a float"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


class _Table:
    """One TOML table being validated: remembers its path for error messages and rejects
    keys that are not in ``allowed``."""

    def __init__(self, path: str, data: Any, allowed: Iterable[str]) -> None:
        if not isinstance(data, dict):
            raise SceneError(f"{path} must be a table, got {_kind_name(data)}")
        self.path = path
        self.data = data
        allowed = tuple(allowed)
        for key in data:
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else f" (expected one of: {', '.join(allowed)})"
                raise SceneError(f"unknown key {self.key(key)}{hint}")

    def key(self, key: str) -> str:
        return f"{self.path}.{key}"

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _REQUIRED) -> Any:
        if key in self.data:
            return self.data[key]
        if default is _REQUIRED:
            raise SceneError(f"missing required key {self.key(key)}")
        return default

    def float(self, key: str, default: Any = _REQUIRED, *, lo: float | None = 0.0, lo_open: bool = True,
              hi: float | None = None) -> float:
        value = self.raw(key, default)
        if value is None:
            return None  # type: ignore[return-value]
        return _check_float(self.key(key), value, lo=lo, lo_open=lo_open, hi=hi)

    def int(self, key: str, default: Any = _REQUIRED, *, lo: int = 1) -> int:
        value = self.raw(key, default)
        return _check_int(self.key(key), value, lo=lo)

    def bool(self, key: str, default: Any = _REQUIRED) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise SceneError(f"{self.key(key)} = {value!r}: expected true or false, got {_kind_name(value)}")
        return value

    def str(self, key: str, default: Any = _REQUIRED, *, choices: Iterable[str] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise SceneError(f"{self.key(key)} = {value!r}: expected a string, got {_kind_name(value)}")
        if choices is not None and value not in tuple(choices):
            choices = tuple(choices)
            close = difflib.get_close_matches(value, choices, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise SceneError(f"{self.key(key)} = {value!r}: expected one of {', '.join(map(repr, choices))}{hint}")
        return value

    def floats(self, key: str, default: Any = _REQUIRED, *, length: int | None = None,
               lo: float | None = 0.0, lo_open: bool = True) -> list[float]:
        value = self.raw(key, default)
        if value is None:
            return None  # type: ignore[return-value]
        if not isinstance(value, list):
            raise SceneError(f"{self.key(key)} = {value!r}: expected an array of numbers, got {_kind_name(value)}")
        if length is not None and len(value) != length:
            raise SceneError(f"{self.key(key)} = {value!r}: expected {length} numbers, got {len(value)}")
        if length is None and not value:
            raise SceneError(f"{self.key(key)} = []: expected at least one number")
        return [_check_float(f"{self.key(key)}[{i}]", v, lo=lo, lo_open=lo_open) for i, v in enumerate(value)]


def _check_float(path: str, value: Any, *, lo: float | None = 0.0, lo_open: bool = True,
                 hi: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(f"{path} = {value!r}: expected a number, got {_kind_name(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise SceneError(f"{path} = {value}: must be finite")
    if lo is not None and (value <= lo if lo_open else value < lo):
        raise SceneError(f"{path} = {value:g}: must be {'>' if lo_open else '>='} {lo:g}")
    if hi is not None and value > hi:
        raise SceneError(f"{path} = {value:g}: must be <= {hi:g}")
    return value


def _check_int(path: str, value: Any, *, lo: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise SceneError(f"{path} = {value!r}: expected an integer, got {_kind_name(value)}")
    if value < lo:
        what = "a positive integer" if lo == 1 else f"an integer >= {lo}"
        raise SceneError(f"{path} = {value}: must be {what}")
    return value


def _row(params: ContactParams) -> dict[str, float]:
    return {k: getattr(params, k) for k in ("kn", "kt", "gamma_n", "gamma_t", "mu")}


def _contact_row(t: _Table, defaults: Mapping[str, float]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k in ("kn", "kt", "gamma_n", "gamma_t", "mu"):
        out[k] = t.float(k, defaults[k], lo=0.0, lo_open=(k == "kn"))
    return out


def _damping(t: _Table, row: dict) -> dict:
    """The normal damping of a contact row: ``damping`` (the law, default the thesis'),
    with ``restitution`` (and, for the thesis' law, ``reference_speed``) asking for the
    damping coefficient that gives that restitution (set by :func:`_apply_restitution` once
    the grains are known). Returns the request; the row gets ``damping`` and ``alpha_n``."""
    law = t.str("damping", "thesis", choices=DAMPING_LAWS)
    e = t.float("restitution", None, lo=0.0, lo_open=True, hi=1.0)
    speed = t.float("reference_speed", None)
    row.update(damping=law, alpha_n=0.0)
    if e is None:
        if law == "tsuji":
            raise SceneError(f"{t.key('damping')} = 'tsuji' needs {t.key('restitution')} (its damping coefficient "
                             "comes from the coefficient of restitution, as in LAMMPS)")
        if speed is not None:
            raise SceneError(f"{t.key('reference_speed')} is only read with {t.key('restitution')}")
        return {}
    if t.has("gamma_n"):
        raise SceneError(f"{t.key('gamma_n')} and {t.key('restitution')}: give the damping coefficient or the "
                         "coefficient of restitution, not both")
    if law == "thesis" and speed is None:
        raise SceneError(f"missing required key {t.key('reference_speed')}: the thesis' damping gives "
                         f"{t.key('restitution')} = {e:g} at one impact speed only (or use damping = 'tsuji', "
                         "whose restitution does not depend on the speed)")
    if law == "tsuji" and speed is not None:
        raise SceneError(f"{t.key('reference_speed')}: the tsuji damping's restitution does not depend on the speed")
    row.update(restitution=e, gamma_n=0.0)
    if speed is not None:
        row["reference_speed"] = speed
    return {"path": t.path, "restitution": e, "damping": law, "reference_speed": speed}


def _apply_restitution(row: dict, request: Mapping, reff: float, meff: float) -> None:
    """Set a row's damping coefficient from its restitution request: LAMMPS' tsuji
    ``alpha_n(e)``, or the thesis' ``gamma_n`` at ``reference_speed`` for a contact of
    effective radius ``reff`` and mass ``meff`` (recorded in the row)."""
    if not request:
        return
    params = ContactParams(kn=row["kn"]).with_restitution(
        request["restitution"], damping=request["damping"], reference_speed=request["reference_speed"],
        **({"reff": reff, "meff": meff} if request["damping"] == "thesis" else {}))
    row.update(gamma_n=params.gamma_n, alpha_n=params.alpha_n)
    if request["damping"] == "thesis":
        row.update(reff=reff, meff=meff)
    row["source"] = f"{row.get('source', 'given')}; damping from restitution = {request['restitution']:g}"


def _typical_grain(species: SpeciesSection) -> tuple[float, float]:
    """Radius and mass of a species' grain for the thesis' restitution map: its radius, or
    for a size mix the number-weighted mean radius (the map's restitution then holds for
    that size only: zeta scales as R^2 for two equal grains)."""
    radius = float(np.dot(species.radii, species.fractions))
    return radius, species.density * 4.0 / 3.0 * math.pi * radius**3


# ----------------------------------------------------------------------------- the scene
@dataclass(frozen=True)
class Scene:
    """A validated scene: ``text`` as given (TOML) and ``sections``, the typed resolved
    scene (every value filled in, :class:`granrust.resolved.ResolvedScene`). ``source`` is
    the file it came from, if any. ``resolved`` is its JSON-able dict form, as the run
    file records it."""

    text: str
    sections: ResolvedScene
    source: str | None = None

    @classmethod
    def from_resolved(cls, text: str, resolved: Mapping, source: str | None = None) -> "Scene":
        """The scene of a recorded resolved dict (a run file's or checkpoint's)."""
        return cls(text=text, sections=ResolvedScene.from_dict(resolved), source=source)

    @property
    def resolved(self) -> dict:
        """The resolved scene as a JSON-able dict (a fresh copy: the run file's ``resolved``)."""
        return self.sections.to_dict()

    @property
    def dt(self) -> float:
        return self.sections.simulation.dt

    @property
    def n_steps(self) -> int:
        return self.sections.simulation.n_steps

    def resolved_json(self) -> str:
        return json.dumps(self.resolved, sort_keys=True)


#: The example scenes shipped with the package, one per thesis set-up.
EXAMPLES_DIR = Path(__file__).resolve().parent / "examples"


def examples() -> list[str]:
    """Names of the example scenes shipped with the package (``granrust run NAME``)."""
    return sorted(p.stem for p in EXAMPLES_DIR.glob("*.toml"))


def example_path(name: str) -> Path | None:
    """The shipped example scene called ``name`` (with or without ``.toml``), if any."""
    path = EXAMPLES_DIR / (name if name.endswith(".toml") else f"{name}.toml")
    return path if "/" not in name and path.is_file() else None


def load(source: str | Path | Mapping, *, overrides: Mapping[str, Any] | None = None) -> Scene:
    """Parse and validate a scene: a path to a ``.toml`` file, the name of a shipped example
    (:func:`examples`; a file of that name in the working directory comes first), TOML
    text, or an already parsed mapping. ``overrides`` maps dotted keys to values replacing
    those of the file (``{"simulation.duration": 0.1, "grains.count": 300}``), validated
    like the file."""
    if isinstance(source, str) and "\n" not in source and not Path(source).exists():
        if example_path(source) is None and "=" not in source:
            raise SceneError(f"no scene file {source!r}, and no shipped example of that name "
                             f"(examples: {', '.join(examples())})")
        source = example_path(source) or source
    path = None
    if isinstance(source, Mapping):
        data = copy.deepcopy(dict(source))
        text = tomli_w.dumps(data)
    else:
        if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source
                                        and (source.endswith(".toml") or Path(source).is_file())):
            path = str(source)
            try:
                text = Path(source).read_text()
            except OSError as exc:
                raise SceneError(f"cannot read scene file {source}: {exc.strerror}") from None
        else:
            text = str(source)
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            where = f" in {path}" if path else ""
            raise SceneError(f"scene file is not valid TOML{where}: {exc}") from None
    if overrides:
        from granrust import overrides as _overrides

        _overrides.apply(data, overrides)
        text = text + "\n# overrides: " + json.dumps(dict(overrides), sort_keys=True) + "\n"
    base = Path(path).resolve().parent if path else Path.cwd()
    return Scene(text=text, sections=resolve(data, base=base), source=path)


_SECTIONS = ("simulation", "species", "contact", "container", "drive", "grains", "vane", "lid", "record")


def resolve(data: Mapping, *, base: Path | None = None) -> ResolvedScene:
    """Validate a parsed scene and fill in defaults; returns the resolved scene, one typed
    section object per section (``to_dict()`` gives its JSON-able form).
    Relative file paths in the scene (a mesh container's STL) are taken from ``base``
    (default: the working directory)."""
    root = _Table("scene", data, _SECTIONS)
    for section in ("simulation", "container", "drive", "grains", "vane", "lid", "record"):
        if section in data and not isinstance(data[section], dict):
            raise SceneError(f"[{section}] must be a table, got {_kind_name(data[section])}"
                             + (" (write [section], not [[section]])" if isinstance(data[section], list) else ""))
    for section in ("species", "contact"):
        if section in data and not (isinstance(data[section], list) and all(isinstance(x, dict) for x in data[section])):
            raise SceneError(f"[[{section}]] must be an array of tables (write [[{section}]] for each entry)")
    if "container" not in data:
        raise SceneError("missing required section [container] (kind = \"cone_cylinder\", \"box\", \"quasi2d\", "
                         "\"periodic_box\" or \"mesh\")")
    if "grains" not in data:
        raise SceneError("missing required section [grains] (at least count = ...)")
    if "simulation" not in data:
        raise SceneError("missing required section [simulation] (at least duration = ...)")
    del root
    table = _table(data)
    grain_defaults, wall_defaults = _row(TABLES[table].grain), _row(TABLES[table].wall)
    species = _resolve_species(data.get("species"))
    contact = _resolve_contacts(data.get("contact", []), species, grain_defaults, table)
    kind, container, walls, walls_request = _resolve_container(data["container"], wall_defaults,
                                                               Path.cwd() if base is None else base)
    drive = _resolve_drive(data.get("drive"), kind)
    grains = _resolve_grains(data["grains"], [s.name for s in species], kind)
    grain = next(s for s in species if s.name == grains.species)
    # a wall's restitution is that of the grains' impact on it: a sphere on a flat wall
    _apply_restitution(walls, walls_request, *_typical_grain(grain))
    vane = _resolve_vane(data["vane"]) if "vane" in data else None
    lid = _resolve_lid(data["lid"]) if "lid" in data else None
    if vane is not None and kind != "cone_cylinder":
        raise SceneError(f"[vane] needs [container].kind = 'cone_cylinder', got '{kind}'")
    if lid is not None and kind != "cone_cylinder":
        raise SceneError(f"[lid] needs [container].kind = 'cone_cylinder', got '{kind}'")
    container = CONTAINER_CLASSES[kind](kind=kind, walls=WallsSection(**walls), **container)
    _check_cylinder_holds_grains(container, grain)
    simulation = _resolve_simulation(data["simulation"], species, contact)
    record = _resolve_record(data.get("record", {}), simulation.dt, container, grains, vane, lid)
    return ResolvedScene(table=table, species=species, contact=contact, container=container, drive=drive,
                         grains=grains, vane=vane, lid=lid, simulation=simulation, record=record)


def _check_cylinder_holds_grains(container: Container, grain: SpeciesSection) -> None:
    """A cone-based cylinder must be wide enough to pour the grains into (checked before
    anything is built)."""
    if container.kind != "cone_cylinder":
        return
    from granrust.scenes.cylinder import check_pour_width

    r_max = max(radius for radius, fraction in zip(grain.radii, grain.fractions) if fraction > 0)
    check_pour_width(container.diameter, r_max, "[container].diameter")


def _table(data: Mapping) -> str:
    """The appendix-A table of the set-up: A.3 for the cylinder with lid or driven vane
    (chap. 6), A.2 for the layers and the periodic box (chap. 5), A.1 otherwise."""
    kind = data["container"].get("kind") if isinstance(data["container"], dict) else None
    vane = data.get("vane") if isinstance(data.get("vane"), dict) else {}
    if kind == "cone_cylinder" and ("lid" in data or vane.get("mode") == "torque"):
        return "table A.3"
    if kind in ("quasi2d", "periodic_box"):
        return "table A.2"
    return "table A.1"


def _resolve_species(raw: Any) -> tuple[SpeciesSection, ...]:
    if raw is None:
        return (SpeciesSection(name=STEEL["name"], radii=(STEEL["radius"],), fractions=(1.0,),
                               density=STEEL["density"], young=STEEL["young"], poisson=STEEL["poisson"]),)
    if not raw:
        raise SceneError("[[species]] is empty: give at least one species (name, radius, density)")
    out = []
    for i, entry in enumerate(raw):
        t = _Table(f"[[species]][{i}]", entry, SECTION_KEYS["species"])
        name = t.str("name")
        if name in [s.name for s in out]:
            raise SceneError(f"{t.key('name')} = {name!r}: species names must be unique")
        if t.has("radius") and t.has("radii"):
            raise SceneError(f"{t.path}: give either radius or radii (+ fractions), not both")
        if t.has("radius"):
            radii, fractions = [t.float("radius")], [1.0]
        elif t.has("radii"):
            radii = t.floats("radii")
            fractions = t.floats("fractions", [1.0 / len(radii)] * len(radii), length=len(radii), lo=0.0, lo_open=False)
            if abs(sum(fractions) - 1.0) > 1e-9:
                raise SceneError(f"{t.key('fractions')} = {fractions}: must sum to 1, got {sum(fractions):g}")
        else:
            raise SceneError(f"missing required key {t.key('radius')} (or radii + fractions)")
        young = t.float("young", None)
        poisson = t.float("poisson", None, lo=0.0, lo_open=True, hi=0.5)
        if (young is None) != (poisson is None):
            raise SceneError(f"{t.path}: give both young and poisson, or neither")
        out.append(SpeciesSection(name=name, radii=tuple(radii), fractions=tuple(fractions),
                                  density=t.float("density", STEEL["density"]), young=young, poisson=poisson))
    return tuple(out)


def _resolve_contacts(raw: list, species: tuple[SpeciesSection, ...], defaults: Mapping[str, float],
                      table: str) -> tuple[ContactSection, ...]:
    names = [s.name for s in species]
    given: dict[tuple[int, int], dict] = {}
    for i, entry in enumerate(raw):
        t = _Table(f"[[contact]][{i}]", entry, SECTION_KEYS["contact"])
        pair = t.raw("pair")
        if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(p, str) for p in pair)):
            raise SceneError(f"{t.key('pair')} = {pair!r}: expected two species names, e.g. [\"steel\", \"steel\"]")
        idx = []
        for p in pair:
            if p not in names:
                close = difflib.get_close_matches(p, names, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else f" (species are: {', '.join(names)})"
                raise SceneError(f"{t.key('pair')} names unknown species {p!r}{hint}")
            idx.append(names.index(p))
        key = (min(idx), max(idx))
        if key in given:
            raise SceneError(f"{t.key('pair')} = {pair}: this pair already has a [[contact]] entry")
        a, b = species[key[0]], species[key[1]]
        if not t.has("kn") and a.young is not None and b.young is not None:
            # eq. 2.5 from the two species' materials
            kn, kt = ContactParams.from_materials(a.young, a.poisson, b.young, b.poisson).row()[:2]
            row = {"kn": kn, "kt": t.float("kt", kt, lo=0.0, lo_open=False),
                   **{k: t.float(k, defaults[k], lo=0.0, lo_open=False) for k in ("gamma_n", "gamma_t", "mu")},
                   "source": "eq. 2.5" + (" (kt given)" if t.has("kt") else "")}
        else:
            row = {**_contact_row(t, defaults), "source": "given" if t.has("kn") else table}
        request = _damping(t, row)
        (ra, ma), (rb, mb) = _typical_grain(a), _typical_grain(b)
        _apply_restitution(row, request, ra * rb / (ra + rb), ma * mb / (ma + mb))
        given[key] = row
    out = []
    for a in range(len(species)):
        for b in range(a, len(species)):
            row = given.get((a, b), {**defaults, "damping": "thesis", "alpha_n": 0.0, "source": table})
            out.append(ContactSection(pair=(names[a], names[b]), **row))
    return tuple(out)




def _resolve_container(raw: Any, wall_defaults: Mapping[str, float], base: Path) -> tuple[str, dict, dict, dict]:
    """The container's kind, its kind's keys, its walls' contact row and their restitution
    request (applied once the grains are known)."""
    probe = _Table("[container]", raw, tuple(raw) if isinstance(raw, dict) else ())
    kind = probe.str("kind", choices=CONTAINER_KEYS)
    t = _Table("[container]", raw, ("kind", "walls", *CONTAINER_KEYS[kind]))
    out: dict[str, Any] = {}
    walls = _Table("[container].walls", t.raw("walls", {}), SECTION_KEYS["container.walls"])
    row = {**_contact_row(walls, wall_defaults), "tangential": walls.bool("tangential", True),
           "arm": walls.str("arm", "contact", choices=("contact", "surface"))}
    request = _damping(walls, row)
    if kind == "cone_cylinder":
        out["diameter"] = t.float("diameter", 0.090)
        out["height"] = t.float("height", 0.047)
        out["volume"] = t.float("volume", 245e-6)
        out["top"] = t.bool("top", False)
    elif kind in ("box", "periodic_box"):
        default = [0.098, 0.098, 0.1] if kind == "periodic_box" else _REQUIRED
        out["size"] = tuple(t.floats("size", default, length=3))
        out["top"] = t.bool("top", kind == "box")
    elif kind == "mesh":
        out.update(_resolve_mesh_file(t, base))
    else:
        out["width"] = t.float("width", None)
        out["gap"] = t.float("gap", None)
        out["height"] = t.float("height", None)
        out["periodic_x"] = t.bool("periodic_x", True)
    return kind, out, row, request


def _resolve_mesh_file(t: _Table, base: Path) -> dict:
    """The STL file of a mesh container: its absolute path, scale to m, digest (checked
    again when the run is built or resumed) and bounds, read now so that a bad file is
    reported before anything runs."""
    raw_path = t.str("path")
    path = (base / raw_path).resolve()
    scale = t.float("scale", 1.0)
    digest, vertices, triangles = read_mesh_file(path, f"{t.key('path')} = {raw_path!r}")
    vertices = vertices * scale
    return {"path": str(path), "scale": scale, "sha256": digest, "triangles": int(len(triangles)),
            "bounds": (tuple(np.min(vertices, axis=0).tolist()), tuple(np.max(vertices, axis=0).tolist()))}


def _resolve_drive(raw: Any, container: str) -> Drive:
    if raw is None:
        return NoDrive()
    probe = _Table("[drive]", raw, tuple(raw) if isinstance(raw, dict) else ())
    kind = probe.str("kind", choices=("sine", "noise", "none"))
    if kind == "none":
        _Table("[drive]", raw, ("kind",))
        return NoDrive()
    if kind == "sine":
        t = _Table("[drive]", raw, SECTION_KEYS["drive.sine"])
        freq = t.float("frequency", DEFAULT_FREQUENCY)
        if t.has("gamma") == t.has("amplitude"):
            raise SceneError("[drive] (kind = 'sine'): give exactly one of gamma (Gamma = A (2 pi f)^2 / g) "
                             "or amplitude (m)")
        from granrust.system import STANDARD_GRAVITY
        if t.has("gamma"):
            gamma = t.float("gamma")
            amplitude = gamma * STANDARD_GRAVITY / (2 * math.pi * freq) ** 2
        else:
            amplitude = t.float("amplitude")
            gamma = amplitude * (2 * math.pi * freq) ** 2 / STANDARD_GRAVITY
        # the plates of chapter 5 move as A cos(2 pi f t) (sec. 5.1.1), the cylinder as A sin
        phase = t.float("phase", 0.5 * math.pi if container in ("quasi2d", "periodic_box") else 0.0, lo=None)
        return SineDrive(kind="sine", frequency=freq, gamma=gamma, amplitude=amplitude, phase=phase)
    t = _Table("[drive]", raw, SECTION_KEYS["drive.noise"])
    band = t.floats("band", list(DEFAULT_NOISE_BAND), length=2)
    if band[0] >= band[1]:
        raise SceneError(f"[drive].band = {band}: the lower frequency must be below the upper one")
    return NoiseDrive(kind="noise", band=tuple(band), gamma=t.float("gamma"), seed=t.int("seed", 0, lo=0))


def _resolve_grains(raw: Any, species: list[str], container: str) -> GrainsSection:
    t = _Table("[grains]", raw, SECTION_KEYS["grains"])
    name = t.str("species", species[0], choices=species)
    fill = t.str("fill", "pour", choices=("pour", "hex", "lattice"))
    out: dict[str, Any] = {"species": name, "fill": fill}
    if fill == "hex":
        if container != "quasi2d":
            raise SceneError(f"[grains].fill = 'hex' needs [container].kind = 'quasi2d', got '{container}'")
        out["defects"] = t.str("defects", "ND", choices=HEX_DEFECTS)
        out["count"] = t.int("count", None) if t.has("count") else None
    else:
        if t.has("defects"):
            raise SceneError(f"[grains].defects is only meaningful with fill = 'hex' (fill is '{fill}')")
        out["count"] = t.int("count")
    # hex: the builder's sigma (small enough to keep the crystal stable, sec. 5.1.1)
    default_sigma = {"pour": 0.0, "lattice": 0.01, "hex": None}[fill]
    out["velocity_sigma"] = t.float("velocity_sigma", default_sigma, lo=0.0, lo_open=False)
    return GrainsSection(**out)


def _resolve_vane(raw: Any) -> VaneSection:
    t = _Table("[vane]", raw, SECTION_KEYS["vane"])
    mode = t.str("mode", "free", choices=("free", "torque"))
    out = {"mode": mode, "torque": t.float("torque", DRIVE_TORQUE if mode == "torque" else 0.0, lo=None),
           "n_long": t.int("n_long", VANE_N_LONG), "n_high": t.int("n_high", VANE_N_HIGH),
           "sphere_radius": t.float("sphere_radius", VANE_SPHERE_RADIUS),
           "sphere_mass": t.float("sphere_mass", VANE_SPHERE_MASS),
           "angle": t.float("angle", 0.0, lo=None), "centre": t.floats("centre", None, length=3, lo=None)}
    if mode == "free" and t.has("torque"):
        raise SceneError("[vane].torque needs mode = 'torque' (the free vane has no applied torque)")
    return VaneSection(**{**out, "centre": None if out["centre"] is None else tuple(out["centre"])})


def _resolve_lid(raw: Any) -> LidSection:
    t = _Table("[lid]", raw, SECTION_KEYS["lid"])
    return LidSection(mass=t.float("mass", LID_MASS), height=t.float("height", None))


def _resolve_simulation(raw: Any, species: tuple[SpeciesSection, ...],
                        contact: tuple[ContactSection, ...]) -> SimulationSection:
    t = _Table("[simulation]", raw, SECTION_KEYS["simulation"])
    duration = t.float("duration")
    seed = t.int("seed", 0, lo=0)
    threads = t.int("threads", 0, lo=0)
    convention = t.str("convention", "granrust", choices=("granrust", "lammps"))
    dt_raw = t.raw("dt", f"{DEFAULT_DT_FRACTION} t_ray")
    t_ray = _rayleigh_time(species, contact)
    if isinstance(dt_raw, str):
        m = re.fullmatch(r"\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*\*?\s*t_ray\s*", dt_raw)
        if not m:
            raise SceneError(f"[simulation].dt = {dt_raw!r}: expected seconds (a number) or a fraction of the "
                             "Rayleigh time such as \"0.2 t_ray\"")
        fraction = _check_float("[simulation].dt", float(m.group(1)), hi=1.0)
        dt = fraction * t_ray
    else:
        dt = t.float("dt")
        fraction = dt / t_ray
    n_steps = int(round(duration / dt))
    if n_steps < 1:
        raise SceneError(f"[simulation].duration = {duration:g} s is shorter than one time step dt = {dt:.4g} s")
    return SimulationSection(duration=duration, dt=dt, dt_fraction=fraction, rayleigh_time=t_ray, n_steps=n_steps,
                             seed=seed, threads=threads, convention=convention)


def _rayleigh_time(species: tuple[SpeciesSection, ...], contact: tuple[ContactSection, ...]) -> float:
    """Rayleigh time (eq. 2.6) of the smallest grain, with its species' material if given,
    else Young's modulus inferred from the self-contact kn through eq. 2.5 (as System does)."""
    from granrust.system import rayleigh_time

    best = None
    for i, s in enumerate(species):
        r = min(s.radii)
        if best is None or r < best[0]:
            best = (r, i)
    r, i = best
    s = species[i]
    kn = next(c.kn for c in contact if c.pair == (s.name, s.name))
    young, poisson = rayleigh_material(None if s.young is None else (s.young, s.poisson), kn)
    return rayleigh_time(r, s.density, young, poisson)


def _resolve_record(raw: Any, dt: float, container: Container, grains: GrainsSection, vane: VaneSection | None,
                    lid: LidSection | None) -> RecordSection:
    t = _Table("[record]", raw, (*OBSERVABLE_OPTIONS, "frames"))
    out: dict[str, ObservableRecord] = {}
    for name, options in OBSERVABLE_OPTIONS.items():
        if not t.has(name):
            continue
        value = t.raw(name)
        if isinstance(value, dict):
            sub = _Table(f"[record].{name}", value, ("interval", *options))
            interval = sub.float("interval")
            entry = {"interval": interval}
            path = sub.key("interval")
        else:
            sub = None
            entry = {"interval": _check_float(t.key(name), value)}
            path = t.key(name)
        entry["every"] = _every(path, entry["interval"], dt)
        entry["interval"] = entry["every"] * dt
        if "tolerance" in options:
            default_tolerance = DEFAULT_TOLERANCE[name]
            entry["tolerance"] = sub.float("tolerance", default_tolerance, lo=0.0, lo_open=False) if sub else default_tolerance
        if "wall" in options:
            default_wall = "mesh" if container.kind == "mesh" else "bottom"
            wall = sub.raw("wall", default_wall) if sub else default_wall
            if isinstance(wall, bool) or not isinstance(wall, (str, int)) or (isinstance(wall, int) and wall < 0):
                raise SceneError(f"[record].{name}.wall = {wall!r}: expected a wall name such as \"bottom\" "
                                 "or a wall index >= 0")
            entry["wall"] = wall
        if name in ("vane", "vane_kinetic_energy") and vane is None:
            raise SceneError(f"[record].{name} needs a [vane] section")
        if name == "lid" and lid is None:
            raise SceneError("[record].lid needs a [lid] section")
        out[name] = ObservableRecord(**entry)
    frames = None
    if t.has("frames"):
        ft = _Table("[record].frames", t.raw("frames"), SECTION_KEYS["record.frames"])
        interval = ft.float("interval")
        subset = ft.raw("subset", "all")
        if subset != "all":
            count = grains.count
            subset = _check_int("[record].frames.subset", subset)
            if count is not None and subset > count:
                raise SceneError(f"[record].frames.subset = {subset}: more than the {count} grains of [grains].count")
        every = _every(ft.key("interval"), interval, dt)
        frames = FramesRecord(interval=every * dt, every=every, subset=subset)
    return RecordSection(observables=out, frames=frames)


def _every(path: str, interval: float, dt: float) -> int:
    """The exact sampling rule: k = round(interval / dt) >= 1, and k dt within 1 % of the
    interval asked for."""
    if interval < dt * (1 - 1e-12):
        raise SceneError(f"{path} = {interval:g} s is shorter than the time step dt = {dt:.6g} s")
    k = max(1, int(round(interval / dt)))
    if abs(k * dt - interval) > SAMPLING_TOLERANCE * interval:
        lo, hi = max(1, int(interval // dt)), int(interval // dt) + 1
        raise SceneError(f"{path} = {interval:g} s is not within 1 % of a whole number of time steps "
                         f"(dt = {dt:.6g} s; nearest: {lo * dt:.6g} s or {hi * dt:.6g} s)")
    return k


# ----------------------------------------------------------------------------- building
def build(scene: Scene, *, threads: int | None = None) -> Built:
    """Build the system of a resolved scene with its container kind's builder
    (:data:`granrust.scenes.BUILDERS`; deterministic in the scene's seed)."""
    from granrust.scenes import BUILDERS

    r = scene.sections
    built = BUILDERS[r.container.kind](r, r.simulation.threads if threads is None else threads)
    system = built.system
    built.info.setdefault("n_grains", int(system.n))
    built.info["stable_dt"] = float(system.stable_dt)
    built.info["dt"] = float(system.resolved_dt)
    return built

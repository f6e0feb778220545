"""The observables of the HDF5 contract, read from the kernel's registry.

The kernel declares every observable once (``dem_core::observe::registry``): its name, its
fields with their per-sample shape and SI unit, the options a scene may give it, and the
accumulator that must be switched on when the system is built. The scene-file schema
(``[record]``), the run-file writer, the type stub and docs/scene-format.md all read this
table instead of keeping their own lists.
"""
from __future__ import annotations

from dataclasses import dataclass

from granrust import _core


@dataclass(frozen=True)
class Field:
    """One field of an observable: its name, per-sample shape ("scalar", "vector" = 3
    numbers, "per_grain" = one per grain) and SI unit."""

    name: str
    shape: str
    unit: str

    def sample_shape(self, n_grains: int) -> tuple[int, ...]:
        return {"scalar": (), "vector": (3,), "per_grain": (n_grains,)}[self.shape]


@dataclass(frozen=True)
class Observable:
    """One observable: its fields, the scene options it takes (``[record].<name>.<option>``),
    the System flag that switches its accumulator on (None: computed from the state when
    sampled) and a one-line description citing the thesis."""

    name: str
    fields: tuple[Field, ...]
    options: tuple[str, ...]
    tracker: str | None
    doc: str

    def field_shapes(self, n_grains: int) -> dict[str, tuple[int, ...]]:
        return {f.name: f.sample_shape(n_grains) for f in self.fields}


def _read_registry() -> dict[str, Observable]:
    out = {}
    for entry in _core.observables():
        fields = tuple(Field(f["name"], f["shape"], f["unit"]) for f in entry["fields"])
        out[entry["name"]] = Observable(entry["name"], fields, tuple(entry["options"]), entry["tracker"], entry["doc"])
    return out


#: Every observable by name, in the order of the HDF5 contract.
REGISTRY: dict[str, Observable] = _read_registry()
#: The observables that accumulate every step, and the System flag of each.
TRACKERS: dict[str, str] = {o.name: o.tracker for o in REGISTRY.values() if o.tracker is not None}
#: The default of each observable's ``tolerance`` option: coordination counts gaps up to
#: tolerance x the smaller radius (default: touching pairs only); bottom_layer takes the grains
#: whose gap to the plate is below tolerance x their radius (the next layer sits about a
#: diameter higher).
DEFAULT_TOLERANCE: dict[str, float] = {"coordination": 0.0, "bottom_layer": 0.5}


_SHAPE_MARK = {"scalar": "", "vector": "[3]", "per_grain": "[N]"}


def markdown_table() -> str:
    """The observables as the table of docs/scene-format.md's ``[record]`` section
    (tests/test_observables.py keeps the doc equal to it)."""
    lines = ["| observable | fields (unit) | options | what |", "|---|---|---|---|"]
    for o in REGISTRY.values():
        fields = ", ".join(f"{f.name}{_SHAPE_MARK[f.shape]} ({f.unit})" for f in o.fields)
        options = ", ".join(f"`{x}`" for x in o.options)
        lines.append(f"| `{o.name}` | {fields} | {options} | {o.doc} |")
    return "\n".join(lines)

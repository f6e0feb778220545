"""How many hand-overs a scene key takes from the scene file to the kernel (issue 11's
acceptance: "every scene key reaches the kernel in at most about 5 hand-overs through at
most 5 files").

A sentinel value is put into one key of a scene, and the scene is loaded and built with
``sys.setprofile`` watching every Python call of the ``granrust`` package and every call
into the kernel (``granrust._core``, wrapped for the test), until a call into the binding
holds the value: the kernel's System (its constructor or a stage call such as
``set_drive``) or one of the binding's typed specs (``Wall.plane``, ``Drive.sine``,
``Contact``, ``Grains``, ...), which converts its arguments to the kernel's types at once. A call
*takes the value over* when one of its arguments holds it (the number itself, or inside a
dict, list, tuple, dataclass or granrust object, or a float array) as the bare number or in
an object not seen carrying it before: passing on the same section object is not a
hand-over; unpacking the number into a keyword or re-packing it into a new object is.

Dataclasses' generated ``__init__`` count as calls in their class's module, and an object a
call hands back (or a constructor makes) holding the value is a carrier from then on. A call
that gets the number bare and hands back nothing holding it is a check or a question
(``check_pour_width``, ``rayleigh_material``), not a hand-over; so are the kernel's queries
(``_core.rayleigh_time``). Values are matched by equality, so a number derived from
another that happens to equal the sentinel counts too (conservative).

The road is the sequence of files of those calls, the calls in one file after one another
making one stop (a module's own helpers are its business); the hand-overs are the arrows
between the stops, the last one into the kernel. ARCHITECTURE.md ("From a scene file to
the kernel") has the table of roads this test measures.
"""
from __future__ import annotations

import dataclasses
import sys
import tomllib
import types
from pathlib import Path

import numpy as np
import pytest

import granrust
import granrust.system as gsys
from granrust import overrides, scenefile

PACKAGE = str(Path(granrust.__file__).parent) + "/"
MAX_HANDOVERS = 5
MAX_FILES = 5
#: kernel functions that answer a question and return (not the road's end)
QUERIES = ("rayleigh_time", "drive_start", "observables")
#: the binding's typed specs: made from typed arguments, converted at once to the kernel's types
SPECS = ("Wall", "Drive", "Clump", "Lid", "Tracking", "Grains", "Domain", "Contact")
#: the modules that call the binding
CALLERS = ("granrust.system", "granrust.materials")


def holds(obj, value, depth: int = 6, seen: set | None = None) -> list | None:
    """The objects from ``obj`` down to ``value`` (a list ending with the number or the
    array holding it), or None."""
    seen = set() if seen is None else seen
    if isinstance(obj, bool):
        return None
    if isinstance(obj, (int, float)):
        return [obj] if obj == value else None
    if depth == 0 or id(obj) in seen:
        return None
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        return [obj] if obj.dtype.kind == "f" and obj.size and bool(np.any(obj == value)) else None
    if isinstance(obj, dict):
        children = list(obj.values())
    elif isinstance(obj, (list, tuple, set, frozenset)):
        children = list(obj)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        children = [getattr(obj, f.name, None) for f in dataclasses.fields(obj)]
    elif type(obj).__module__.startswith("granrust") and hasattr(obj, "__dict__"):
        children = list(vars(obj).values())
    else:
        return None
    for child in children:
        path = holds(child, value, depth - 1, seen)
        if path:
            return [obj, *path]
    return None


def kernel_entry(name, function, args, kwargs):
    """Every call into the kernel goes through here while a road is traced."""
    return function(*args, **kwargs)


class Arrived(Exception):
    """The value reached the kernel's System."""


def kernel_proxy(real: types.ModuleType) -> types.SimpleNamespace:
    """``granrust._core`` with every function and System method going through :func:`kernel_entry`."""
    class System:
        def __init__(self, *args, **kwargs):
            object.__setattr__(self, "_real", kernel_entry("System", real.System, args, kwargs))

        def __getattr__(self, name):
            attr = getattr(object.__getattribute__(self, "_real"), name)
            if callable(attr):
                return lambda *a, **k: kernel_entry(f"System.{name}", attr, a, k)
            return attr

    class Spec:
        """A typed spec class of the binding (``Wall``, ``Drive``, ``Contact``, ...): making one
        converts its arguments to the kernel's type at once, so it is the road's end."""

        def __init__(self, cls: type) -> None:
            self._cls = cls
            for name, member in vars(cls).items():
                if isinstance(member, staticmethod):  # Wall.plane, Drive.sine, ...
                    f = getattr(cls, name)
                    setattr(self, name, (lambda f, name: lambda *a, **k: kernel_entry(f"{cls.__name__}.{name}", f, a, k))(f, name))

        def __call__(self, *a, **k):
            return kernel_entry(self._cls.__name__, self._cls, a, k)

    proxy = types.SimpleNamespace(**{k: getattr(real, k) for k in dir(real) if not k.startswith("__")})
    for name in dir(real):
        f = getattr(real, name)
        if callable(f) and not isinstance(f, type) and not name.startswith("_"):
            setattr(proxy, name, (lambda f, name: lambda *a, **k: kernel_entry(name, f, a, k))(f, name))
        elif isinstance(f, type) and name in SPECS:
            setattr(proxy, name, Spec(f))
    proxy.System = System
    return proxy


@dataclasses.dataclass
class Call:
    """A call that took the value over."""

    function: str
    file: str
    bare: bool  #: it got the value only as the bare number
    returned: bool | None = None  #: whether what it returned held the value (None: still running)

    @property
    def query(self) -> bool:
        """A check or a question (the number in, something else out): not a hand-over."""
        return self.bare and self.returned is False


def road(data: dict, value: float) -> list[Call]:
    """The calls that take ``value`` over, from loading ``data`` to the kernel's System."""
    calls: list[Call] = []
    running: dict[int, Call] = {}
    carriers: set[int] = set()
    kept: list = []  # the carriers stay alive, so that their ids are not reused

    def carry(path: list) -> None:
        carriers.update(id(o) for o in path)
        kept.extend(path)

    def profile(frame, event, arg):
        code = frame.f_code
        kernel = code is kernel_entry.__code__
        file = code.co_filename
        if file == "<string>" and code.co_name == "__init__":  # a dataclass's generated __init__
            file = getattr(sys.modules.get(type(frame.f_locals.get("self")).__module__), "__file__", None) or file
        if not (kernel or file.startswith(PACKAGE)):
            return
        if event == "return":
            # an object handed back holding the value was made by a call that took the value
            # over (or by a dataclass's generated __init__, traced as one): passing it on is
            # no hand-over
            made = frame.f_locals.get("self") if code.co_name in ("__init__", "__post_init__") else None
            path = holds(arg, value) or holds(made, value)  # a constructor hands on the object it made
            if path is not None:
                carry(path)
            call = running.pop(id(frame), None)
            if call is not None:
                call.returned = path is not None
            return
        if event != "call":
            return
        n_args = code.co_argcount + code.co_kwonlyargcount + bool(code.co_flags & 4) + bool(code.co_flags & 8)
        args = frame.f_locals
        if kernel:
            if holds((args["args"], args["kwargs"]), value) is None or args["name"] in QUERIES:
                return
            calls.append(Call(args["name"], "kernel", bare=False))
            sys.setprofile(None)
            raise Arrived
        taken, bare = False, True
        for name in code.co_varnames[:n_args]:
            path = holds(args.get(name), value)
            if path is None:
                continue
            is_bare = len(path) == 1 and not isinstance(path[0], np.ndarray)
            new = [o for o in path if id(o) not in carriers and not isinstance(o, (int, float))]
            if is_bare or new:
                carry(path)
                taken, bare = True, bare and is_bare
        if taken:
            calls.append(Call(code.co_qualname, file[len(PACKAGE):], bare))
            running[id(frame)] = calls[-1]

    real = gsys._core
    modules = [sys.modules[name] for name in CALLERS]
    proxy = kernel_proxy(real)
    for module in modules:
        module._core = proxy
    try:
        sys.setprofile(profile)
        try:
            scenefile.build(scenefile.load(data), threads=1)
        except Arrived:
            pass
        finally:
            sys.setprofile(None)
    finally:
        for module in modules:
            module._core = real
    return calls


def stops(calls: list[Call]) -> list[tuple[str, list[str]]]:
    """The road's stops: runs of calls in one file, with their functions (checks and
    queries left out)."""
    out: list[tuple[str, list[str]]] = []
    for call in calls:
        if call.query:
            continue
        if out and out[-1][0] == call.file:
            if call.function not in out[-1][1]:
                out[-1][1].append(call.function)
        else:
            out.append((call.file, [call.function]))
    return out


def scene(example: str, count: int | None = 40) -> dict:
    data = tomllib.loads(scenefile.example_path(example).read_text())
    if count is not None and "count" in data.get("grains", {}):
        data["grains"]["count"] = count
    data.get("record", {}).pop("frames", None)  # its subset may exceed the smaller count
    if data["container"]["kind"] == "mesh":
        data["container"]["path"] = str(scenefile.EXAMPLES_DIR / data["container"]["path"])
    return data


def put(data: dict, key: str, value: float) -> dict:
    """``data`` with ``value`` at ``key`` (the key's section made as needed)."""
    if key == "drive.amplitude":
        data["drive"].pop("gamma", None)
    if key == "contact.kn":
        name = data.get("species", [{"name": "steel"}])[0]["name"]
        entries = data.setdefault("contact", [])
        if not entries:
            entries.append({"pair": [name, name]})
        key = "contact.0.kn"
    if key.startswith("species."):
        data.setdefault("species", [{"name": "steel", "radius": 2e-3, "density": 7800.0}])
        key = "species.0." + key.split(".")[1]
    return overrides.apply(data, {key: value})


def sentinel(key: str, data: dict) -> float:
    """A value for ``key`` that nothing else in the scene has."""
    if key == "simulation.dt":
        return float(f"{0.99987654321 * scenefile.load(data).dt:.12g}")  # the record's intervals still fit
    return {"drive.frequency": 123.456789, "drive.amplitude": 1.23456789e-5, "container.walls.mu": 0.123456789,
            "species.radius": 2.01234567e-3, "contact.kn": 1.23456789e9}[key]


KEYS = ("simulation.dt", "drive.frequency", "drive.amplitude", "container.walls.mu", "species.radius", "contact.kn")
#: one scene of each container kind (and both fills of the layer)
SCENES = ("box", "mesh_cup", "quasi2d_hex", "quasi2d_pour", "periodic_box", "cylinder")


def applies(example: str, key: str) -> bool:
    data = scene(example)
    if key.startswith("drive."):
        return data.get("drive", {}).get("kind") == "sine"
    if key == "species.radius":
        return "radii" not in data.get("species", [{}])[0]
    return True


#: Roads still longer than the limit (ARCHITECTURE.md has them). The hexagonal crystal's
#: radius: its layer's axis y = gap / 2 = R, a number equal to the radius, is counted as the
#: radius handed to _common.tracking. Marked strict: the test fails when one becomes short
#: enough, so that the mark is removed; the limit is not raised.
LONG = {("quasi2d_hex", "species.radius")}
CASES = [pytest.param(e, k, marks=pytest.mark.xfail(strict=True, reason="road longer than 5 hand-overs"))
         if (e, k) in LONG else (e, k) for e in SCENES for k in KEYS if applies(e, k)]


@pytest.mark.parametrize("example,key", CASES)
def test_a_key_reaches_the_kernel_in_few_handovers(example, key):
    data = scene(example)
    value = sentinel(key, data)
    data = put(data, key, value)
    calls = road(data, value)
    route = stops(calls)
    text = " -> ".join(f"{file}[{', '.join(fns)}]" for file, fns in route)
    assert route and route[-1][0] == "kernel", f"{key} = {value!r} never reached the kernel's System: {text}"
    files = {file for file, _ in route if file != "kernel"}
    assert len(route) - 1 <= MAX_HANDOVERS, f"{key}: {len(route) - 1} hand-overs: {text}"
    assert len(files) <= MAX_FILES, f"{key}: through {len(files)} files: {text}"


def test_the_tracer_sees_a_long_road():
    """The measure can fail: a value handed through six files in a row is counted so."""
    calls = [Call(f, file, bare=False) for f, file in (("a", "x.py"), ("b", "x.py"), ("c", "y.py"), ("d", "z.py"),
                                                         ("e", "x.py"), ("f", "w.py"), ("g", "v.py"),
                                                         ("System", "kernel"))]
    calls.insert(3, Call("check", "q.py", bare=True, returned=False))  # a check is no stop
    assert [f for f, _ in stops(calls)] == ["x.py", "y.py", "z.py", "x.py", "w.py", "v.py", "kernel"]
    assert holds({"a": [1.0, {"b": (2.5,)}]}, 2.5) is not None and holds({"a": 2.4}, 2.5) is None


if __name__ == "__main__":  # the table of ARCHITECTURE.md
    for example, key in [(e, k) for e in SCENES for k in KEYS if applies(e, k)]:
        data = scene(example)
        value = sentinel(key, data)
        route = stops(road(put(data, key, value), value))
        files = len({f for f, _ in route if f != "kernel"})
        print(f"| {example} | `{key}` | {len(route) - 1} | {files} | "
              + " → ".join(f"{f} ({', '.join(fns)})" for f, fns in route) + " |", flush=True)

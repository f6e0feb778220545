"""Run files (HDF5): layout, the crash-safe writer, the reader and the checkpoint.

Layout of ``RUN.h5`` (read by :mod:`granrust.analysis.report` too)::

    attrs: scene (TOML as given), resolved (JSON of the resolved scene), version, seed,
           axis_origin (2 floats), dt, n_steps, n_grains
    /observables/<name>/time          (n,)            float64, s
    /observables/<name>/<field>       (n, ...)        float64, first axis = time
    /frames/time, /frames/step        (n_frames,)
    /frames/tags                      (n_sub,)        grain tags (indices as given)
    /frames/position|velocity|omega   (n_frames, n_sub, 3)   positions unwrapped

Every time-series dataset is chunked, gzip-compressed and resizable (``maxshape`` None).

Crash safety. ``RUN.h5`` is written in HDF5's single-writer/multiple-reader (SWMR) mode:
all datasets are created before the file is switched to SWMR and are then only extended.
HDF5 orders its metadata writes in that mode so that the file on disk is consistent at every
instant; a writer killed at any moment (SIGKILL included) leaves a file that opens
(:func:`open_h5` passes ``swmr=True``, which a killed writer's file needs) with every sample
that was flushed intact. The file is created under a temporary name and moved into place
with ``os.replace`` only once it is complete, so ``RUN.h5`` never exists half-created.

The checkpoint is a separate HDF5 file ``RUN.h5.ckpt``, written to ``RUN.h5.ckpt.tmp``,
fsync'ed and moved over the previous one with ``os.replace``: it is always either the old or
the new checkpoint, never a mixture. It holds the kernel's ``System.snapshot()``, the
driver's state (next sample step and number of samples of every channel) and the
scene; it is written only after the samples it counts have been flushed to
``RUN.h5``. ``resume`` rewrites ``RUN.h5`` truncated to those counts (under a temporary
name, then ``os.replace``) and continues, so the resumed file is, sample for sample, the
file of an uninterrupted run.
"""
from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from typing import Any, Iterator, Mapping

import numpy as np

#: Observable name -> field -> per-sample shape ("n" = number of grains). The HDF5 contract.
FIELDS: dict[str, dict[str, tuple]] = {
    "vane": {"theta": (), "omega": ()},
    "lid": {"z": (), "vz": ()},
    "collective_rotation": {"omega_c": (), "theta_c": ()},
    "angular_momentum": {"m_ax": (), "m_rot": ()},
    "center_of_mass": {"position": (3,), "velocity": (3,)},
    "kinetic_energy": {"translational": (), "rotational": ()},
    "coordination": {"z": ()},
    "wall_force": {"normal": (3,), "tangential": (3,), "profile": ("n",)},
    "energy_balance": {"drive_work": (), "dissipated": (), "kinetic": (), "potential": (), "elastic": (),
                       "residual": ()},
}
FRAME_FIELDS = ("position", "velocity", "omega")
#: Rows per chunk of a scalar time series (vectors and profiles use the same byte budget).
CHUNK_BYTES = 1 << 16


def checkpoint_path(path: str | os.PathLike) -> str:
    return os.fspath(path) + ".ckpt"


def field_shapes(name: str, n_grains: int) -> dict[str, tuple[int, ...]]:
    return {f: tuple(n_grains if s == "n" else s for s in shape) for f, shape in FIELDS[name].items()}


def _chunks(shape: tuple[int, ...]) -> tuple[int, ...]:
    per_row = 8 * int(np.prod(shape, dtype=np.int64)) if shape else 8
    return (max(1, CHUNK_BYTES // per_row), *shape)


def _create_series(group: Any, name: str, shape: tuple[int, ...]) -> Any:
    return group.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape), dtype="f8",
                                chunks=_chunks(shape), compression="gzip", compression_opts=4, shuffle=True)


def open_h5(path: str | os.PathLike) -> Any:
    """Open a run file for reading, also while it is being written or after its writer was
    killed (both need ``swmr=True``; a cleanly closed file opens either way)."""
    import h5py

    try:
        return h5py.File(path, "r", swmr=True, locking=False)
    except OSError:
        return h5py.File(path, "r", locking=False)


# ----------------------------------------------------------------------------- writer
class RunWriter:
    """Appends samples to a run file in SWMR mode. Samples are buffered in memory and reach
    the file at :meth:`flush`; :attr:`counts` is the number of samples of each channel
    that are in the file.

    Build it with :meth:`create` (a temporary file), then :meth:`publish` moves it to its
    final name once the first checkpoint exists."""

    def __init__(self, h5: Any, tmp: str, final: str, shapes: dict[str, dict[str, tuple[int, ...]]],
                 counts: dict[str, int]) -> None:
        self._h5, self._tmp, self._final = h5, tmp, final
        self._shapes = shapes
        self.counts = dict(counts)
        self._buffers: dict[str, dict[str, list]] = {c: {f: [] for f in ("time", *fs)} for c, fs in shapes.items()}
        self._pending = 0
        self.pending_bytes = 0

    @classmethod
    def create(cls, path: str | os.PathLike, *, attrs: Mapping[str, Any],
               shapes: dict[str, dict[str, tuple[int, ...]]], frame_tags: np.ndarray | None = None,
               copy_from: str | None = None, counts: Mapping[str, int] | None = None) -> "RunWriter":
        """Create ``path`` (under ``path + '.tmp'``) with the given root attributes and one
        group per channel (``shapes``: channel -> field -> per-sample shape; the channel
        ``frames`` goes to ``/frames``). With ``copy_from``, the first ``counts[channel]``
        samples of each channel are copied from that file (resume)."""
        import h5py

        final = os.fspath(path)
        tmp = final + ".tmp"
        if os.path.exists(tmp):
            os.remove(tmp)
        h5 = h5py.File(tmp, "w", libver="latest", locking=False)
        for k, v in attrs.items():
            h5.attrs[k] = v
        obs = h5.create_group("observables")
        for channel, fields in shapes.items():
            group = h5.create_group("frames") if channel == "frames" else obs.create_group(channel)
            _create_series(group, "time", ())
            if channel == "frames":
                _create_series(group, "step", ())
                group.create_dataset("tags", data=np.asarray(frame_tags, dtype=np.int64))
            for f, shape in fields.items():
                _create_series(group, f, shape)
        start = {c: 0 for c in shapes}
        if copy_from is not None:
            with open_h5(copy_from) as src:
                for channel in shapes:
                    n = int((counts or {}).get(channel, 0))
                    if n == 0:
                        continue
                    sg = src["frames"] if channel == "frames" else src["observables"][channel]
                    dg = h5["frames"] if channel == "frames" else obs[channel]
                    for name in dg:
                        if name == "tags":
                            continue
                        s, d = sg[name], dg[name]
                        if s.shape[0] < n:
                            raise OSError(f"{copy_from}: /{sg.name}/{name} has {s.shape[0]} samples, "
                                          f"the checkpoint counts {n}")
                        d.resize((n, *d.shape[1:]))
                        block = max(1, (64 << 20) // max(1, 8 * int(np.prod(d.shape[1:], dtype=np.int64))))
                        for a in range(0, n, block):
                            d[a:min(n, a + block)] = s[a:min(n, a + block)]
                    start[channel] = n
        h5.flush()
        h5.swmr_mode = True
        return cls(h5, tmp, final, shapes, start)

    def publish(self) -> None:
        """Move the file to its final name (atomic; the open handle stays valid)."""
        os.replace(self._tmp, self._final)
        _fsync_dir(self._final)

    def append(self, channel: str, time: float, values: Mapping[str, Any], step: int | None = None) -> None:
        buf = self._buffers[channel]
        buf["time"].append(float(time))
        if channel == "frames":
            buf.setdefault("step", []).append(float(step))
        for f, shape in self._shapes[channel].items():
            a = np.array(values[f], dtype=np.float64)
            if a.shape != shape:
                raise ValueError(f"observable {channel}.{f} has shape {a.shape}, the run file expects {shape}")
            buf[f].append(a)
            self.pending_bytes += a.nbytes + 8
        self._pending += 1

    @property
    def pending(self) -> int:
        return self._pending

    def flush(self) -> None:
        """Write the buffered samples and flush the file."""
        for channel, buf in self._buffers.items():
            k = len(buf["time"])
            if k == 0:
                continue
            group = self._h5["frames"] if channel == "frames" else self._h5["observables"][channel]
            n = self.counts[channel]
            for f, rows in buf.items():
                d = group[f]
                d.resize((n + k, *d.shape[1:]))
                d[n:n + k] = np.asarray(rows, dtype=np.float64).reshape((k, *d.shape[1:]))
                rows.clear()
            self.counts[channel] = n + k
        self._pending = 0
        self.pending_bytes = 0
        self._h5.flush()

    def close(self) -> None:
        if self._h5 is not None:
            self.flush()
            self._h5.close()
            self._h5 = None


def _fsync_dir(path: str) -> None:
    try:
        fd = os.open(os.path.dirname(os.path.abspath(path)), os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# ----------------------------------------------------------------------------- checkpoint
def _put(group: Any, key: str, value: Any) -> None:
    """Store a nested snapshot value (dict, list, array, scalar, str, None) exactly."""
    if isinstance(value, Mapping):
        sub = group.create_group(key)
        sub.attrs["__kind__"] = "dict"
        for k, v in value.items():
            _put(sub, str(k), v)
    elif isinstance(value, (list, tuple)):
        sub = group.create_group(key)
        sub.attrs["__kind__"] = "list" if isinstance(value, list) else "tuple"
        sub.attrs["__len__"] = len(value)
        for i, v in enumerate(value):
            _put(sub, str(i), v)
    elif isinstance(value, np.ndarray):
        group.create_dataset(key, data=value)
    elif value is None:
        d = group.create_dataset(key, data=0)
        d.attrs["__kind__"] = "none"
    elif isinstance(value, (bool, np.bool_)):
        d = group.create_dataset(key, data=bool(value))
        d.attrs["__kind__"] = "bool"
    elif isinstance(value, (int, np.integer)):
        v = int(value)
        d = group.create_dataset(key, data=np.uint64(v) if v >= 2**63 else np.int64(v))
        d.attrs["__kind__"] = "int"
    elif isinstance(value, (float, np.floating)):
        d = group.create_dataset(key, data=np.float64(value))
        d.attrs["__kind__"] = "float"
    elif isinstance(value, str):
        d = group.create_dataset(key, data=value)
        d.attrs["__kind__"] = "str"
    elif isinstance(value, bytes):
        d = group.create_dataset(key, data=np.void(value))
        d.attrs["__kind__"] = "bytes"
    else:
        raise TypeError(f"cannot store {type(value).__name__} in a checkpoint (key {key!r})")


def _get(node: Any) -> Any:
    import h5py

    kind = node.attrs.get("__kind__", None)
    if isinstance(node, h5py.Group):
        if kind in ("list", "tuple"):
            items = [_get(node[str(i)]) for i in range(int(node.attrs["__len__"]))]
            return items if kind == "list" else tuple(items)
        return {k: _get(node[k]) for k in node}
    if kind == "none":
        return None
    if kind == "bool":
        return bool(node[()])
    if kind == "int":
        return int(node[()])
    if kind == "float":
        return float(node[()])
    if kind == "str":
        v = node[()]
        return v.decode() if isinstance(v, bytes) else str(v)
    if kind == "bytes":
        return node[()].tobytes()
    return node[()]


@dataclass
class Checkpoint:
    """A checkpoint: kernel ``state`` (System.snapshot()), ``driver`` state, the scene and
    the run ``status`` ("running", "complete", "interrupted")."""

    state: dict
    driver: dict
    scene: str
    resolved: str
    status: str = "running"

    @property
    def step(self) -> int:
        return int(self.driver["step"])


def write_checkpoint(path: str | os.PathLike, ckpt: Checkpoint) -> None:
    """Write ``ckpt`` to ``path`` atomically: temporary file, fsync, ``os.replace``."""
    import h5py

    final = os.fspath(path)
    tmp = final + ".tmp"
    with h5py.File(tmp, "w", locking=False) as h5:
        g = h5.create_group("checkpoint")
        g.attrs["scene"] = ckpt.scene
        g.attrs["resolved"] = ckpt.resolved
        g.attrs["status"] = ckpt.status
        g.attrs["driver"] = json.dumps({k: v for k, v in ckpt.driver.items() if k != "arrays"}, sort_keys=True)
        _put(g, "state", ckpt.state)
        _put(g, "driver_arrays", ckpt.driver.get("arrays", {}))
    with io.open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)
    _fsync_dir(final)


def read_checkpoint(path: str | os.PathLike) -> Checkpoint | None:
    """The checkpoint at ``path``, or None if there is none."""
    import h5py

    if not os.path.exists(path):
        return None
    with h5py.File(path, "r", locking=False) as h5:
        g = h5["checkpoint"]
        driver = json.loads(g.attrs["driver"])
        driver["arrays"] = _get(g["driver_arrays"])
        return Checkpoint(state=_get(g["state"]), driver=driver, scene=_text(g.attrs["scene"]),
                          resolved=_text(g.attrs["resolved"]), status=_text(g.attrs["status"]))


def _text(v: Any) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


# ----------------------------------------------------------------------------- reader
class _Lazy(Mapping):
    def __init__(self, run: "RunFile", names: list[str]) -> None:
        self._run, self._names, self._cache = run, names, {}

    def __getitem__(self, name: str) -> dict[str, np.ndarray]:
        if name not in self._names:
            raise KeyError(f"{name!r} was not recorded in {self._run.path} (recorded: {', '.join(self._names) or 'none'})")
        if name not in self._cache:
            self._cache[name] = self._run._read_group(f"observables/{name}")
        return self._cache[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


class RunFile:
    """A run file opened for reading (:func:`open`). ``observables[name][field]`` and
    ``observables[name]["time"]`` are numpy arrays, read on first access and truncated to
    the samples present in every field (a file being written, or whose writer was killed,
    may hold one field a block longer than another); ``frames`` likewise (or None).
    ``scene`` is the TOML as given, ``resolved`` the resolved scene (dict),
    ``checkpoint`` the last checkpoint's summary (or None)."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = os.fspath(path)
        with open_h5(self.path) as h5:
            a = h5.attrs
            self.scene = _text(a.get("scene", ""))
            self.resolved = json.loads(_text(a.get("resolved", "{}")))
            self.version = _text(a.get("version", "?"))
            self.seed = int(a.get("seed", 0))
            self.axis_origin = tuple(float(x) for x in np.asarray(a.get("axis_origin", (0.0, 0.0))))
            self.attrs = {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in a.items()}
            names = list(h5["observables"]) if "observables" in h5 else []
            self._has_frames = "frames" in h5
            self.lengths = {n: self._consistent_length(h5[f"observables/{n}"]) for n in names}
            if self._has_frames:
                self.lengths["frames"] = self._consistent_length(h5["frames"])
        self.observables = _Lazy(self, names)
        self._frames = None
        ck = read_checkpoint(checkpoint_path(self.path))
        self.checkpoint = None if ck is None else {
            "step": ck.step, "time": float(ck.driver.get("time", float("nan"))), "status": ck.status,
            "counts": dict(ck.driver.get("counts", {})), "path": checkpoint_path(self.path)}

    @staticmethod
    def _consistent_length(group: Any) -> int:
        return min((group[k].shape[0] for k in group if k != "tags"), default=0)

    def _read_group(self, name: str) -> dict[str, np.ndarray]:
        with open_h5(self.path) as h5:
            g = h5[name]
            n = self._consistent_length(g)
            return {k: (g[k][()] if k == "tags" else g[k][:n]) for k in g}

    @property
    def frames(self) -> dict[str, np.ndarray] | None:
        if not self._has_frames:
            return None
        if self._frames is None:
            self._frames = self._read_group("frames")
        return self._frames

    def __getitem__(self, name: str) -> dict[str, np.ndarray]:
        return self.observables[name]

    def __repr__(self) -> str:
        return f"RunFile({self.path!r}, observables={list(self.observables)})"

    def summary(self) -> str:
        """A human-readable summary (``granrust info``)."""
        r = self.resolved
        sim = r.get("simulation", {})
        lines = [f"{self.path}: granrust {self.version}, seed {self.seed}"]
        if sim:
            lines.append(f"  dt = {sim.get('dt', float('nan')):.6g} s ({sim.get('dt_fraction', float('nan')):.4g} t_ray, "
                         f"t_ray = {sim.get('rayleigh_time', float('nan')):.6g} s), duration {sim.get('duration')} s "
                         f"= {sim.get('n_steps')} steps")
        c = r.get("container", {})
        g = r.get("grains", {})
        d = r.get("drive", {})
        if c:
            lines.append(f"  container {c.get('kind')}, {self.attrs.get('n_grains', g.get('count'))} grains "
                         f"({g.get('fill')}), drive {d.get('kind')}"
                         + (f" f = {d['frequency']:g} Hz, Gamma = {d['gamma']:.4g}" if d.get("kind") == "sine" else ""))
        for name, n in self.lengths.items():
            t = self.observables[name]["time"] if name != "frames" else self.frames["time"]
            span = f"t = {t[0]:.6g} .. {t[-1]:.6g} s" if n else "empty"
            every = r.get("record", {}).get(name, {}).get("interval")
            lines.append(f"  {name:<20} {n:>10} samples, {span}" + (f", every {every:.6g} s" if every else ""))
        if self.checkpoint is None:
            lines.append("  no checkpoint")
        else:
            ck = self.checkpoint
            n_steps = sim.get("n_steps") or 0
            lines.append(f"  checkpoint: step {ck['step']} of {n_steps} (t = {ck['time']:.6g} s), status {ck['status']}")
        return "\n".join(lines)


def open_run(path: str | os.PathLike) -> RunFile:
    """Open a run file: ``granrust.open(path).observables["vane"]["theta"]``."""
    return RunFile(path)


#: ``granrust.open`` (named so as the Python API mirrors the command line).
open = open_run  # noqa: A001

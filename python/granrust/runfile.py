"""Run files (HDF5): layout, the crash-safe writer, the reader and the checkpoint.

Layout of ``RUN.h5`` (read by :mod:`granrust.analysis.report` too)::

    attrs: scene (TOML as given), resolved (JSON of the resolved scene), version, seed,
           axis_origin (2 floats), dt, n_steps, n_grains
    /observables/<name>/time          (n,)            float64, s
    /observables/<name>/<field>       (n, ...)        float64, first axis = time
    /frames/time, /frames/step        (n_frames,)
    /frames/tags                      (n_sub,)        grain tags (indices as given)
    /frames/radius, /frames/species   (n_sub,)        m; index into the resolved [[species]]
    /frames/position|velocity|omega   (n_frames, n_sub, 3)   positions unwrapped
    /frames/wall_displacement         (n_frames,)     the drive's, m (granrust.frames)
    /frames/vane_theta, /frames/lid_z (n_frames, n_vanes), (n_frames,)   with a vane, a lid

Every time-series dataset is chunked (at most 64 KiB a chunk, and no more rows than the
run will record) and resizable (``maxshape`` None), and not compressed: see "File size".

Crash safety. ``RUN.h5`` is written in HDF5's single-writer/multiple-reader (SWMR) mode:
all datasets are created before the file is switched to SWMR and are then only extended.
HDF5 orders its metadata writes in that mode so that the file on disk is consistent at every
instant; a writer killed at any moment (SIGKILL included) leaves a file that opens
(:func:`open_h5` reads such a file in SWMR mode) with every sample that was flushed intact.
The file is created under a temporary name and moved into place with ``os.replace`` only
once it is complete, so ``RUN.h5`` never exists half-created; a temporary file of a run
that fails to start is removed.

The checkpoint is a separate HDF5 file ``RUN.h5.ckpt``, written to ``RUN.h5.ckpt.tmp``,
fsync'ed and moved over the previous one with ``os.replace``: it is always either the old or
the new checkpoint, never a mixture. It holds the arrays of the kernel's
``System.snapshot()`` (``Snapshot.to_arrays()``, read back by ``Snapshot.from_arrays``), the
driver's state (next sample step and number of samples of every channel) and the
scene; it is written only after the samples it counts have been flushed to
``RUN.h5``. ``resume`` rewrites ``RUN.h5`` truncated to those counts (under a temporary
name, then ``os.replace``) and continues, so the resumed file is, sample for sample, the
file of an uninterrupted run.

File size. A flush rewrites the last, partly filled chunk of every dataset. In SWMR mode
HDF5 never frees a chunk's old place in the file when the chunk is rewritten at another
size (a reader may still hold an index that points there): with compressed chunks, whose
size changes at every rewrite, each flush left about a chunk per dataset of dead space (a
2 MB run grew to 32 MB with 68 checkpoints). Uncompressed chunks keep their size and are
rewritten in place, so the file is its data plus at most one partly filled chunk per
dataset, for any number of flushes (tested). Compression saved about a quarter on these
float series; a finished file can still be compressed (``h5repack -f SHUF -f GZIP=4``).

Reading. A file its writer closed is opened plainly: HDF5 then checks the file's length
against its header and reports a truncated file at once. A file that HDF5 still marks as
open for writing (its writer is running, or was killed) refuses a plain open and is read
in SWMR mode, whose reader retries a metadata block that fails its checksum (a live writer
may be rewriting it) with a sleep that doubles at every attempt: HDF5's default of 100
attempts sleeps for ever on a damaged file, :data:`SWMR_READ_ATTEMPTS` keeps the retries
to milliseconds. Every failure to read raises :class:`~granrust.errors.RunFileError`
naming the file (run file or checkpoint) and what looks wrong.
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import io
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np

from granrust.errors import RunFileError
from granrust.observables import REGISTRY

FRAME_FIELDS = ("position", "velocity", "omega")
#: Datasets of /frames written once (not series).
FRAME_CONSTANTS = ("tags", "radius", "species")
#: Bytes per chunk of a time series (fewer when the run records fewer samples).
CHUNK_BYTES = 1 << 16
#: Metadata read attempts of an SWMR reader. HDF5 doubles its sleep after every failed
#: attempt: 30 attempts sleep about 1 s in all, 40 more than 2 minutes, its default of 100
#: for ever; 24 sleep at most ~17 ms per metadata block, ample for a live writer's update.
SWMR_READ_ATTEMPTS = 24


def checkpoint_path(path: str | os.PathLike) -> str:
    return os.fspath(path) + ".ckpt"


def field_shapes(name: str, n_grains: int) -> dict[str, tuple[int, ...]]:
    return REGISTRY[name].field_shapes(n_grains)


def _chunks(shape: tuple[int, ...], expected: int | None) -> tuple[int, ...]:
    """Chunk shape of a series of ``shape`` samples: CHUNK_BYTES, and no more rows than the
    ``expected`` number of samples (a short series then wastes no partly filled chunk)."""
    per_row = 8 * int(np.prod(shape, dtype=np.int64)) if shape else 8
    rows = max(1, CHUNK_BYTES // per_row)
    if expected is not None:
        rows = max(1, min(rows, int(expected)))
    return (rows, *shape)


def _create_series(group: Any, name: str, shape: tuple[int, ...], expected: int | None) -> Any:
    # not compressed: a compressed chunk changes size when a flush rewrites it, and SWMR
    # mode never reuses its old place in the file (module docstring, "File size")
    return group.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape), dtype="f8",
                                chunks=_chunks(shape, expected))


def _channel_group(h5: Any, channel: str) -> Any:
    return h5["frames"] if channel == "frames" else h5["observables"][channel]


# ----------------------------------------------------------------------------- opening for reading
def open_h5(path: str | os.PathLike, what: str = "run file") -> Any:
    """Open a run file for reading (``what`` names the file in errors: "run file",
    "checkpoint"), also while it is being written or after its writer was killed. A
    truncated or damaged file raises :class:`RunFileError` at once (module docstring,
    "Reading"); prefer :func:`reading`, which also names the file when a later read fails."""
    import h5py

    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{what} {path}: no such file")
    try:
        return h5py.File(path, "r", locking=False)
    except OSError as plain:
        if _is_final(plain):
            raise RunFileError(f"{what} {path}: {_what_is_wrong(path, plain)}") from None
    try:  # marked open for writing: a running or killed writer's file
        return _open_swmr(path)
    except OSError as exc:
        raise RunFileError(f"{what} {path}: {_what_is_wrong(path, exc)}") from None


@contextlib.contextmanager
def reading(path: str | os.PathLike, what: str = "run file") -> Iterator[Any]:
    """:func:`open_h5` as a context manager: an HDF5 error while reading raises
    :class:`RunFileError` naming the file too (other errors of the body pass unchanged)."""
    path = os.fspath(path)
    h5 = open_h5(path, what)
    try:
        yield h5
    except (OSError, KeyError) as exc:
        if isinstance(exc, RunFileError) or not _from_hdf5(exc):
            raise
        raise RunFileError(f"{what} {path}: {_what_is_wrong(path, exc, what)}") from None
    finally:
        h5.close()


def _from_hdf5(exc: OSError | KeyError) -> bool:
    """Whether an error is HDF5's (h5py's messages start "Unable to ..."; an operating
    system's error, such as a full disk while writing figures, has an errno)."""
    if isinstance(exc, KeyError):
        return str(exc.args[0] if exc.args else "").startswith("Unable to")
    return exc.errno is None


def _is_final(exc: OSError) -> bool:
    """Whether a failed plain open says all there is to say (not HDF5, truncated): reading
    the file in SWMR mode would only retry."""
    text = str(exc)
    return "file signature not found" in text or "truncated file" in text


def _what_is_wrong(path: str, exc: BaseException, what: str = "run file") -> str:
    """What an HDF5 error says about the file at ``path``, with its likely cause."""
    if isinstance(exc, KeyError):
        return f"not a granrust {what}, or damaged ({exc.args[0] if exc.args else exc})"
    text = str(exc)
    if "file signature not found" in text:
        return f"not an HDF5 file (no HDF5 signature in its {os.path.getsize(path)} bytes)"
    truncated = re.search(r"truncated file: eof = (\d+).*stored_eof = (\d+)", text)
    if truncated:
        have, need = int(truncated[1]), int(truncated[2])
        return (f"truncated: {have} of its {need} bytes are there ({100 * have / need:.0f} %; an interrupted "
                "copy or a full disk?)")
    return f"damaged or truncated, HDF5 cannot read it ({text})"


def _open_swmr(path: str) -> Any:
    """An SWMR read-only open with SWMR_READ_ATTEMPTS metadata read attempts (HDF5's default
    when the HDF5 library cannot be reached to set them)."""
    import h5py

    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    fapl.set_libver_bounds(h5py.h5f.LIBVER_EARLIEST, h5py.h5f.LIBVER_LATEST)
    fapl.set_file_locking(False, False)
    if not _set_read_attempts(fapl, SWMR_READ_ATTEMPTS):
        return h5py.File(path, "r", swmr=True, locking=False)
    fid = h5py.h5f.open(os.fsencode(path), h5py.h5f.ACC_RDONLY | h5py.h5f.ACC_SWMR_READ, fapl=fapl)
    return h5py.File(fid)


def _set_read_attempts(fapl: Any, attempts: int) -> bool:
    """``H5Pset_metadata_read_attempts`` on an h5py property list: h5py does not wrap it,
    so it is called in the HDF5 library h5py runs on. False if that library is not found
    (a property list id means nothing to another copy of the library, which refuses it)."""
    library = _hdf5_library()
    return library is not None and library.H5Pset_metadata_read_attempts(fapl.id, attempts) >= 0


@functools.lru_cache(maxsize=1)
def _hdf5_library() -> ctypes.CDLL | None:
    """The first candidate library that has ``H5Pset_metadata_read_attempts``, or None."""
    for candidate in _hdf5_library_candidates():
        try:
            library = ctypes.CDLL(candidate)
            setter = library.H5Pset_metadata_read_attempts
        except (OSError, AttributeError):
            continue
        setter.argtypes = (ctypes.c_int64, ctypes.c_uint)  # hid_t, unsigned
        setter.restype = ctypes.c_int  # herr_t
        return library
    return None


def _hdf5_library_candidates() -> list[str]:
    """Where h5py's HDF5 library may be: the copy loaded in this process (Linux), the copies
    bundled with h5py's wheels (Linux, macOS, Windows), the system's."""
    import h5py

    loaded: list[str] = []
    with contextlib.suppress(OSError), io.open("/proc/self/maps") as maps:  # (open is open_run here)
        loaded = sorted({fields[-1] for fields in map(str.split, maps)
                         if len(fields) >= 6 and _is_hdf5_library(fields[-1])})
    package = Path(h5py.__file__).parent
    folders = [f for f in (package / ".dylibs", package.parent / "h5py.libs", package) if f.is_dir()]
    bundled = sorted(str(p) for folder in folders for p in folder.iterdir() if _is_hdf5_library(p.name))
    system = ctypes.util.find_library("hdf5")
    return list(dict.fromkeys([*loaded, *bundled, *([system] if system else [])]))


def _is_hdf5_library(path: str) -> bool:
    """libhdf5-1a2b.so.320, libhdf5.so.310, libhdf5_serial.so.103, libhdf5.310.dylib,
    hdf5.dll; not the high-level library libhdf5_hl."""
    name = os.path.basename(path)
    return bool(re.match(r"(lib)?hdf5(_serial)?[-.]", name) and re.search(r"\.(so|dylib|dll)\b", name))


# ----------------------------------------------------------------------------- writer
class RunWriter:
    """Appends samples to a run file in SWMR mode. Samples are buffered in memory and reach
    the file at :meth:`flush`; :attr:`counts` is the number of samples of each channel
    that are in the file.

    Build it with :meth:`create` (a temporary file), then :meth:`publish` moves it to its
    final name once the first checkpoint exists (or :meth:`discard` deletes it)."""

    def __init__(self, h5: Any, tmp: str, final: str, shapes: dict[str, dict[str, tuple[int, ...]]],
                 counts: dict[str, int]) -> None:
        self._h5, self._tmp, self._final = h5, tmp, final
        self._published = False
        self._shapes = shapes
        self.counts = dict(counts)
        self._buffers: dict[str, dict[str, list]] = {c: {f: [] for f in ("time", *fs)} for c, fs in shapes.items()}
        self._pending = 0
        self.pending_bytes = 0

    @classmethod
    def create(cls, path: str | os.PathLike, *, attrs: Mapping[str, Any],
               shapes: dict[str, dict[str, tuple[int, ...]]], frame_tags: np.ndarray | None = None,
               copy_from: str | None = None, counts: Mapping[str, int] | None = None,
               expected: Mapping[str, int] | None = None,
               frame_constants: Mapping[str, np.ndarray] | None = None) -> "RunWriter":
        """Create ``path`` (under ``path + '.tmp'``) with the given root attributes and one
        group per channel (``shapes``: channel -> field -> per-sample shape; the channel
        ``frames`` goes to ``/frames``). With ``copy_from``, the first ``counts[channel]``
        samples of each channel are copied from that file (resume). ``expected`` (channel ->
        number of samples the run will record) keeps the chunks of short series short.
        ``frame_constants`` (tags, radius, species) are written to /frames once. A
        failure removes the temporary file."""
        import h5py

        final = os.fspath(path)
        tmp = final + ".tmp"
        if os.path.exists(tmp):
            os.remove(tmp)  # left by a writer killed before it published
        h5 = h5py.File(tmp, "w", libver="latest", locking=False)
        try:
            _lay_out(h5, attrs, shapes, {"tags": frame_tags, **(frame_constants or {})}, expected or {})
            start = dict.fromkeys(shapes, 0)
            if copy_from is not None and any((counts or {}).values()):
                start.update(_copy_samples(copy_from, h5, shapes, counts or {}))
            h5.flush()
            h5.swmr_mode = True
        except BaseException:
            h5.close()
            os.remove(tmp)
            raise
        return cls(h5, tmp, final, shapes, start)

    def publish(self) -> None:
        """Move the file to its final name (atomic; the open handle stays valid)."""
        os.replace(self._tmp, self._final)
        self._published = True
        _fsync_dir(self._final)

    def discard(self) -> None:
        """Close the file and delete it if it was never published (a run that failed to start)."""
        if self._h5 is not None:
            self._h5.close()
            self._h5 = None
        if not self._published and os.path.exists(self._tmp):
            os.remove(self._tmp)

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
            group = _channel_group(self._h5, channel)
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


def _lay_out(h5: Any, attrs: Mapping[str, Any], shapes: dict[str, dict[str, tuple[int, ...]]],
             frame_constants: Mapping[str, np.ndarray | None], expected: Mapping[str, int]) -> None:
    """The root attributes and every (empty) dataset of a run file."""
    for k, v in attrs.items():
        h5.attrs[k] = v
    obs = h5.create_group("observables")
    for channel, fields in shapes.items():
        group = h5.create_group("frames") if channel == "frames" else obs.create_group(channel)
        n = expected.get(channel)
        _create_series(group, "time", (), n)
        if channel == "frames":
            _create_series(group, "step", (), n)
            for name, values in frame_constants.items():
                group.create_dataset(name, data=np.asarray(values, dtype=np.float64 if name == "radius" else np.int64))
        for f, shape in fields.items():
            _create_series(group, f, shape, n)


def _copy_samples(source: str, h5: Any, shapes: Mapping[str, Any], counts: Mapping[str, int]) -> dict[str, int]:
    """Copy the first ``counts[channel]`` samples of every channel from the run file
    ``source`` into ``h5``, in blocks of at most 64 MiB; returns the counts copied."""
    copied = {}
    with reading(source) as src:
        for channel in shapes:
            n = int(counts.get(channel, 0))
            if n == 0:
                continue
            sg, dg = _channel_group(src, channel), _channel_group(h5, channel)
            for name in dg:
                if name in FRAME_CONSTANTS:
                    continue
                s, d = sg[name], dg[name]
                if s.shape[0] < n:
                    raise RunFileError(f"run file {source}: {s.name} has {s.shape[0]} samples, its checkpoint "
                                       f"counts {n} (was the run file replaced by an older copy?)")
                _copy_rows(s, d, n)
            copied[channel] = n
    return copied


def _copy_rows(source: Any, dest: Any, n: int) -> None:
    """The first ``n`` rows of dataset ``source`` into ``dest``, in blocks of at most 64 MiB."""
    block = max(1, (64 << 20) // max(1, 8 * int(np.prod(dest.shape[1:], dtype=np.int64))))
    with _writing(dest.file.filename):
        dest.resize((n, *dest.shape[1:]))
    for a in range(0, n, block):
        rows = source[a:min(n, a + block)]
        with _writing(dest.file.filename):  # not the source's fault (reading() would say so)
            dest[a:a + len(rows)] = rows


@contextlib.contextmanager
def _writing(path: str) -> Iterator[None]:
    try:
        yield
    except OSError as exc:
        raise RunFileError(f"{path}: cannot write ({exc}; is the disk full?)") from None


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
    """A checkpoint: kernel ``state`` (System.snapshot(), a :class:`granrust._core.Snapshot`),
    ``driver`` state, the scene and the run ``status`` ("running", "complete",
    "interrupted")."""

    state: Any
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
        _put(g, "state", ckpt.state.to_arrays())
        _put(g, "driver_arrays", ckpt.driver.get("arrays", {}))
    with io.open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)
    _fsync_dir(final)


def read_checkpoint(path: str | os.PathLike) -> Checkpoint | None:
    """The checkpoint at ``path``, or None if there is none; :class:`RunFileError` naming
    it if it cannot be read."""
    if not os.path.exists(path):
        return None
    with reading(path, "checkpoint") as h5:
        g = h5["checkpoint"]
        driver = json.loads(g.attrs["driver"])
        driver["arrays"] = _get(g["driver_arrays"])
        state = _snapshot(path, _get(g["state"]))
        return Checkpoint(state=state, driver=driver, scene=_text(g.attrs["scene"]),
                          resolved=_text(g.attrs["resolved"]), status=_text(g.attrs["status"]))


def _snapshot(path: str | os.PathLike, arrays: dict) -> Any:
    """The kernel snapshot stored as ``arrays`` in the checkpoint ``path``; a field of the
    wrong type or shape is a :class:`RunFileError` naming the file and the field."""
    from granrust import _core

    try:
        return _core.Snapshot.from_arrays(arrays)
    except ValueError as exc:
        raise RunFileError(f"checkpoint {os.fspath(path)}: {exc}") from None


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
    ``checkpoint`` the last checkpoint's summary (or None; ``checkpoint_error`` then says
    why if there is a checkpoint that cannot be read), ``open_for_writing`` whether HDF5
    marks the file as still open by its writer (running, or killed).

    A file that cannot be read raises :class:`RunFileError` naming it."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = os.fspath(path)
        with reading(self.path) as h5:
            self.open_for_writing = bool(h5.swmr_mode)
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
        self.checkpoint: dict[str, Any] | None = None
        self.checkpoint_error: str | None = None
        try:
            ck = read_checkpoint(checkpoint_path(self.path))
        except RunFileError as exc:  # the samples are still readable
            self.checkpoint_error = str(exc)
        else:
            self.checkpoint = None if ck is None else {
                "step": ck.step, "time": float(ck.driver.get("time", float("nan"))), "status": ck.status,
                "counts": dict(ck.driver.get("counts", {})), "path": checkpoint_path(self.path)}

    @staticmethod
    def _consistent_length(group: Any) -> int:
        return min((group[k].shape[0] for k in group if k not in FRAME_CONSTANTS), default=0)

    def _read_group(self, name: str) -> dict[str, np.ndarray]:
        with reading(self.path) as h5:
            g = h5[name]
            n = self._consistent_length(g)
            return {k: (g[k][()] if k in FRAME_CONSTANTS else g[k][:n]) for k in g}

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
            span = f"t = {t[0]:.6g} .. {t[-1]:.6g} s" if len(t) else "empty"  # (a live file may be replaced)
            every = r.get("record", {}).get(name, {}).get("interval")
            lines.append(f"  {name:<20} {n:>10} samples, {span}" + (f", every {every:.6g} s" if every else ""))
        if self.checkpoint_error is not None:
            lines.append(f"  checkpoint unreadable: {self.checkpoint_error}")
        elif self.checkpoint is None:
            lines.append(f"  no checkpoint ({checkpoint_path(self.path)} does not exist)")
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

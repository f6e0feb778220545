"""The run driver: steps the kernel in chunks, samples observables exactly, writes the run
file and its checkpoints, resumes bitwise, reports progress and stops cleanly on Ctrl-C.

Sampling is exact: a channel (an observable or the frames) recorded every ``k`` steps is
sampled at steps 0, k, 2k, ... (see :func:`granrust.scenefile._every` for how ``k`` follows
from the interval); the driver steps the kernel exactly to the next step at which some
channel is due (or a checkpoint, the end, or a chunk of about a quarter of a second of wall
time for progress and Ctrl-C), then reads the due observables. Nothing is averaged.

Observables come from the kernel, ``System.observe(name)`` at sample steps only; those
that accumulate every step (Theta_c, the energy balance, wall forces) are switched on when
the scene is built, and only when recorded. Unrecorded observables are never computed.
"""
from __future__ import annotations

import json
import math
import os
import signal
import sys
import time as _time
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from granrust import frames, runfile, scenefile
from granrust.errors import RunFileError, SceneError, SimulationDiverged

#: Default checkpoint period, seconds of wall time.
DEFAULT_CHECKPOINT_WALL = 600.0
#: Buffered samples are flushed to the file at least this often (wall seconds) ...
FLUSH_WALL = 5.0
#: ... or when this many samples, or bytes, are pending.
FLUSH_SAMPLES = 50_000
FLUSH_BYTES = 64 << 20
#: Target wall time of one kernel call (progress and Ctrl-C granularity).
CHUNK_WALL = 0.25


def _version() -> str:
    import granrust

    try:
        from granrust import _core
        core = getattr(_core, "__version__", "")
    except ImportError:  # pragma: no cover - the driver needs the kernel anyway
        core = ""
    return granrust.__version__ + (f" (core {core})" if core and core != granrust.__version__ else "")


# ----------------------------------------------------------------------------- schedule
@dataclass(frozen=True)
class CheckpointEvery:
    """Checkpoint period: ``seconds`` of wall time or every ``steps`` time steps."""

    seconds: float | None = DEFAULT_CHECKPOINT_WALL
    steps: int | None = None

    @classmethod
    def parse(cls, text: str | float | int | None) -> "CheckpointEvery":
        """``"600"``/``"600s"`` -> wall seconds; ``"20000steps"`` -> steps."""
        if text is None:
            return cls()
        if isinstance(text, (int, float)):
            value, unit = float(text), "s"
        else:
            s = str(text).strip().lower()
            unit = "steps" if s.endswith("steps") else "s"
            num = s[:-5] if unit == "steps" else s.rstrip("s")
            try:
                value = float(num)
            except ValueError:
                raise SceneError(f"--checkpoint-every = {text!r}: expected seconds of wall time (e.g. 600 or 600s) "
                                 "or a number of steps (e.g. 20000steps)") from None
        if not value > 0 or not math.isfinite(value):
            raise SceneError(f"--checkpoint-every = {text!r}: must be positive")
        if unit == "steps":
            if value != int(value):
                raise SceneError(f"--checkpoint-every = {text!r}: a number of steps must be an integer")
            return cls(seconds=None, steps=int(value))
        return cls(seconds=value, steps=None)


@dataclass
class RunResult:
    """What a run ended with: ``status`` is "complete", "interrupted" (Ctrl-C or wall-time
    limit; resumable) or "diverged" (``error`` holds the kernel's SimulationDiverged)."""

    path: str
    status: str
    step: int
    n_steps: int
    wall: float
    particle_steps_per_s: float
    error: BaseException | None = None


# ----------------------------------------------------------------------------- observables
def _check_observables(record: Mapping[str, Any]) -> None:
    """Refuse, before the (possibly long) build, a scene that records what the installed
    kernel cannot compute."""
    from granrust.system import System

    if not hasattr(System, "observe") and any(name != "frames" for name in record):
        name = next(name for name in record if name != "frames")
        raise SceneError(f"[record].{name} needs the kernel's System.observe({name!r}), which this "
                         "installation does not provide yet")


class Observers:
    """Samples the recorded observables of a built scene from the kernel
    (``System.observe``), with the options of the scene (the tolerance of ``coordination``
    and ``bottom_layer``, the wall of ``wall_force`` and ``bottom_layer``). The accumulating
    observables (Theta_c, energy balance, wall forces) were switched on when the system was
    built (:func:`granrust.scenefile.build`); their accumulators are part of the kernel's
    snapshot. Nothing else is computed."""

    def __init__(self, built: scenefile.Built, record: Mapping[str, Any]) -> None:
        self.system = built.system
        self.names = [n for n in record if n != "frames"]
        self.options: dict[str, dict[str, Any]] = {name: {} for name in self.names}
        for name in self.names:
            if "tolerance" in record[name]:
                self.options[name]["tolerance"] = float(record[name]["tolerance"])
            if "wall" in record[name]:
                self.options[name]["wall"] = built.wall_index(record[name]["wall"], key=f"[record].{name}.wall")

    def sample(self, name: str) -> dict[str, Any]:
        return self.system.observe(name, **self.options[name])


# ----------------------------------------------------------------------------- the run
class _Progress:
    def __init__(self, n_steps: int, start: int, n_grains: int, quiet: bool) -> None:
        self.n_steps, self.n_grains, self.quiet = n_steps, n_grains, quiet
        self.t0 = _time.perf_counter()
        self.start = start
        self.last = self.t0
        self.bar = None
        self.residual: float | None = None
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=n_steps, initial=start, unit="step", dynamic_ncols=True, file=sys.stderr,
                            smoothing=0.05)
        self._shown = start

    def update(self, step: int, sim_time: float, force: bool = False) -> None:
        if self.quiet:
            return
        now = _time.perf_counter()
        period = 0.5 if self.bar is not None else 10.0
        if not force and now - self.last < period:
            return
        self.last = now
        rate = (step - self.start) / max(now - self.t0, 1e-9)
        extra = f", residual {self.residual:.3g} J" if self.residual is not None else ""
        text = f"{rate * self.n_grains:.3g} particle-steps/s, t = {sim_time:.5g} s{extra}"
        if self.bar is not None:
            self.bar.update(step - self._shown)
            self._shown = step
            self.bar.set_postfix_str(text, refresh=True)
        else:
            eta = (self.n_steps - step) / rate if rate > 0 else float("inf")
            print(f"step {step}/{self.n_steps} ({100 * step / max(self.n_steps, 1):.1f} %), {rate:.4g} steps/s, "
                  f"{text}, ETA {eta:.0f} s", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class _Interrupt:
    """SIGINT (Ctrl-C) and SIGTERM (a batch system's stop) -> a flag checked between kernel
    calls (the kernel's own signal check then runs this handler instead of raising); the
    previous handlers are restored on exit."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.hit = False
        self._old: dict = {}

    def __enter__(self) -> "_Interrupt":
        if _is_main_thread():
            self._old = {s: signal.signal(s, self._handle) for s in self.SIGNALS}
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        if self.hit:  # a second Ctrl-C: stop now
            raise KeyboardInterrupt
        self.hit = True

    def __exit__(self, *exc: Any) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)


def _is_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


class _Run:
    """One run or resumed run of a scene into a file."""

    def __init__(self, scene: scenefile.Scene, out: str, *, threads: int | None, quiet: bool,
                 checkpoint_every: CheckpointEvery, wall_limit: float | None, stop_step: int | None = None) -> None:
        self.scene = scene
        self.stop_step = stop_step
        self.out = os.fspath(out)
        self.ckpt_path = runfile.checkpoint_path(self.out)
        self.quiet = quiet
        self.every = checkpoint_every
        self.wall_limit = wall_limit
        _check_observables(scene.resolved["record"])  # before the (possibly long) build
        self.built = scenefile.build(scene, threads=threads)
        self.system = self.built.system
        rec = scene.resolved["record"]
        self.observers = Observers(self.built, rec)
        self.n = int(self.system.n)
        self.n_steps = scene.n_steps
        self.period = {name: int(entry["every"]) for name, entry in rec.items()}
        self.next = {name: 0 for name in self.period}
        self.expected = {name: self.n_steps // every + 1 for name, every in self.period.items()}
        self.shapes = {name: runfile.field_shapes(name, self.n) for name in self.observers.names}
        self.tags = None
        self.frame_constants = None
        if "frames" in rec:
            subset = rec["frames"]["subset"]
            if subset == "all" or subset >= self.n:
                self.tags = np.arange(self.n)
            else:
                rng = np.random.default_rng(scene.resolved["simulation"]["seed"] + 7919)
                self.tags = np.sort(rng.choice(self.n, size=subset, replace=False))
            self.shapes["frames"] = frames.frame_shapes(self.system, len(self.tags))
            self.frame_constants = frames.frame_constants(self.system, scene.resolved, self.tags)
        resolved = dict(scene.resolved, build=self.built.info, version=_version())
        self.attrs = {
            "scene": scene.text, "resolved": json.dumps(resolved, sort_keys=True), "version": _version(),
            "seed": int(scene.resolved["simulation"]["seed"]), "axis_origin": np.asarray(self.built.axis, dtype=np.float64),
            "dt": float(scene.dt), "n_steps": int(self.n_steps), "n_grains": self.n,
            "geometry": json.dumps(frames.geometry(self.system, scene.resolved)),
        }
        self.writer: runfile.RunWriter | None = None
        self.wall_before = 0.0
        self.progress: _Progress | None = None

    # -- file and checkpoint -------------------------------------------------------
    def create(self, force: bool) -> None:
        if os.path.exists(self.out) and not force:
            raise FileExistsError(f"{self.out} exists: resume it with `granrust resume {self.out}` or pass --force "
                                  "to overwrite")
        for stale in (self.ckpt_path, self.ckpt_path + ".tmp"):
            if os.path.exists(stale):
                os.remove(stale)
        writer = self._open_writer()
        try:  # the first checkpoint exists before the file gets its name
            self.checkpoint("running")
            writer.publish()
        except BaseException:
            writer.discard()
            raise

    def reopen(self, ckpt: runfile.Checkpoint) -> None:
        self.system.restore(ckpt.state)
        self.next = {k: int(v) for k, v in ckpt.driver["next"].items()}
        self.wall_before = float(ckpt.driver.get("wall", 0.0))
        if int(self.system.step) != ckpt.step:
            raise SceneError(f"{self.ckpt_path}: restored step {self.system.step} != checkpoint step {ckpt.step}")
        self._open_writer(copy_from=self.out, counts=ckpt.driver["counts"]).publish()

    def _open_writer(self, **copy: Any) -> runfile.RunWriter:
        self.writer = runfile.RunWriter.create(self.out, attrs=self.attrs, shapes=self.shapes, frame_tags=self.tags,
                                               frame_constants=self.frame_constants, expected=self.expected, **copy)
        return self.writer

    def checkpoint(self, status: str, wall: float = 0.0) -> None:
        self.writer.flush()
        driver = {"step": int(self.system.step), "time": float(self.system.time), "next": dict(self.next),
                  "counts": dict(self.writer.counts), "wall": self.wall_before + wall, "n_steps": self.n_steps,
                  "arrays": {}}
        runfile.write_checkpoint(self.ckpt_path, runfile.Checkpoint(
            state=self.system.snapshot(), driver=driver, scene=self.scene.text,
            resolved=json.dumps(self.scene.resolved, sort_keys=True), status=status))

    # -- the loop ------------------------------------------------------------------
    def sample_due(self, step: int) -> None:
        t = float(self.system.time)
        for name, nxt in self.next.items():
            if nxt != step:
                continue
            if name == "frames":
                self.writer.append("frames", t, frames.sample(self.system, self.tags), step=step)
            else:
                values = self.observers.sample(name)
                self.writer.append(name, t, values)
                if name == "energy_balance" and self.progress is not None:
                    self.progress.residual = float(values["residual"])
            self.next[name] = nxt + self.period[name]

    def loop(self) -> RunResult:
        system = self.system
        step = int(system.step)
        start_step = step
        t0 = _time.perf_counter()
        last_flush = last_ckpt = t0
        chunk = 64
        self.progress = _Progress(self.n_steps, step, self.n, self.quiet)
        status, error = "complete", None
        with _Interrupt() as interrupt:
            try:
                self.sample_due(step)
                while step < self.n_steps:
                    target = min([self.n_steps, step + chunk, *(v for v in self.next.values() if v > step)])
                    if self.stop_step is not None and self.stop_step > step:
                        target = min(target, self.stop_step)
                    if self.every.steps is not None:
                        target = min(target, (step // self.every.steps + 1) * self.every.steps)
                    c0 = _time.perf_counter()
                    system.run(target - step)
                    elapsed = _time.perf_counter() - c0
                    if target - step >= chunk // 2:
                        chunk = int(min(max(16, (target - step) * CHUNK_WALL / max(elapsed, 1e-6)), 1 << 22))
                    step = int(system.step)
                    self.sample_due(step)
                    now = _time.perf_counter()
                    if self.every.steps is not None and step % self.every.steps == 0 and step < self.n_steps:
                        self.checkpoint("running", now - t0)
                        last_flush = now
                    elif self.every.seconds is not None and now - last_ckpt >= self.every.seconds:
                        self.checkpoint("running", now - t0)
                        last_ckpt = last_flush = now
                    elif now - last_flush >= FLUSH_WALL or self.writer.pending >= FLUSH_SAMPLES \
                            or self.writer.pending_bytes >= FLUSH_BYTES:
                        self.writer.flush()
                        last_flush = now
                    self.progress.update(step, float(system.time))
                    if interrupt.hit or (self.wall_limit is not None and now - t0 >= self.wall_limit) \
                            or (self.stop_step is not None and step >= self.stop_step):
                        status = "interrupted"
                        break
            except SimulationDiverged as exc:
                status, error = "diverged", exc
            finally:
                self.progress.update(int(system.step), float(system.time), force=True)
                self.progress.close()
        wall = _time.perf_counter() - t0
        if status == "diverged":
            self.writer.close()  # the samples so far; the last checkpoint stays the one before the fault
        else:
            self.checkpoint(status, wall)
            self.writer.close()
        done = int(system.step) - start_step
        return RunResult(path=self.out, status=status, step=int(system.step), n_steps=self.n_steps, wall=wall,
                         particle_steps_per_s=done * self.n / max(wall, 1e-9), error=error)


# ----------------------------------------------------------------------------- entry points
def _as_scene(scene: Any, overrides: Mapping[str, Any] | None) -> scenefile.Scene:
    if isinstance(scene, scenefile.Scene):
        if overrides:
            raise SceneError("overrides need a scene file, text or mapping, not a loaded Scene")
        return scene
    return scenefile.load(scene, overrides=overrides)


def execute(scene: Any, out: str | os.PathLike, *, threads: int | None = None, quiet: bool = True,
            checkpoint_every: Any = None, wall_limit: float | None = None, force: bool = False,
            overrides: Mapping[str, Any] | None = None, stop_step: int | None = None) -> RunResult:
    """Run a scene into ``out`` and report how it ended (the CLI's ``run``). ``wall_limit``
    (s) or ``stop_step`` end the run early, resumable, with status "interrupted"."""
    sc = _as_scene(scene, overrides)
    every = checkpoint_every if isinstance(checkpoint_every, CheckpointEvery) else CheckpointEvery.parse(checkpoint_every)
    run = _Run(sc, os.fspath(out), threads=threads, quiet=quiet, checkpoint_every=every, wall_limit=wall_limit,
               stop_step=stop_step)
    run.create(force)
    return run.loop()


def execute_resume(path: str | os.PathLike, *, threads: int | None = None, quiet: bool = True,
                   checkpoint_every: Any = None, wall_limit: float | None = None,
                   stop_step: int | None = None, restart: bool = False) -> RunResult:
    """Continue ``path`` from its last checkpoint (the CLI's ``resume``). A run that cannot
    be continued (no checkpoint, or a checkpoint or run file that cannot be read) is
    refused with :class:`RunFileError`, unless ``restart``: its scene is then run again
    from the start, overwriting ``path``. Both files are checked before the (possibly
    long) build."""
    path = os.fspath(path)
    every = checkpoint_every if isinstance(checkpoint_every, CheckpointEvery) else CheckpointEvery.parse(checkpoint_every)

    def new_run(scene: scenefile.Scene) -> _Run:
        return _Run(scene, path, threads=threads, quiet=quiet, checkpoint_every=every, wall_limit=wall_limit,
                    stop_step=stop_step)

    try:
        ckpt = _continuable_checkpoint(path)
    except RunFileError as exc:
        scene = _recorded_scene(path)
        if scene is None:
            raise RunFileError(f"{exc}\n  and neither file holds a readable scene to start again from: run the "
                               f"scene file again (granrust run SCENE.toml --out {path} --force)") from None
        if not restart:
            raise RunFileError(f"{exc}\n  `granrust resume --restart {path}` runs its scene again from the start, "
                               f"overwriting {path}") from None
        run = new_run(scene)
        run.create(force=True)
        return run.loop()
    scene = scenefile.Scene.from_resolved(ckpt.scene, json.loads(ckpt.resolved))
    if ckpt.status == "complete":
        return RunResult(path=path, status="complete", step=ckpt.step, n_steps=scene.n_steps, wall=0.0,
                         particle_steps_per_s=0.0)
    run = new_run(scene)
    run.reopen(ckpt)
    return run.loop()


def _continuable_checkpoint(path: str) -> runfile.Checkpoint:
    """The checkpoint of the run file ``path`` if the run can continue from it: it exists
    and reads, and the run file holds the samples it counts; else RunFileError saying why
    (FileNotFoundError if neither file exists)."""
    ckpt_path = runfile.checkpoint_path(path)
    if not os.path.exists(path) and not os.path.exists(ckpt_path):
        raise FileNotFoundError(f"{path}: no such run file (and no checkpoint {ckpt_path})")
    ckpt = runfile.read_checkpoint(ckpt_path)
    if ckpt is None:
        runfile.open_run(path)  # a broken run file is reported as such
        raise RunFileError(f"run file {path}: no checkpoint to continue from ({ckpt_path} does not exist; was it "
                           "copied without it?)")
    counts = {c: int(n) for c, n in ckpt.driver["counts"].items() if int(n) > 0}
    if counts:  # (none: killed before its first sample, the run file is not needed)
        if not os.path.exists(path):
            raise RunFileError(f"run file {path}: missing, and its checkpoint {ckpt_path} counts samples in it")
        lengths = runfile.open_run(path).lengths
        short = {c: (lengths.get(c, 0), n) for c, n in counts.items() if lengths.get(c, 0) < n}
        if short:
            channel, (have, need) = next(iter(short.items()))
            raise RunFileError(f"run file {path}: {channel} has {have} samples, its checkpoint {ckpt_path} counts "
                               f"{need} (was the run file replaced by an older copy?)")
    return ckpt


def _recorded_scene(path: str) -> scenefile.Scene | None:
    """The scene of a run, from its checkpoint or else its run file; None if neither file
    holds a readable one."""
    try:
        ckpt = runfile.read_checkpoint(runfile.checkpoint_path(path))
        if ckpt is not None:
            return scenefile.Scene.from_resolved(ckpt.scene, json.loads(ckpt.resolved))
    except RunFileError:
        pass
    try:
        run = runfile.open_run(path)
    except (RunFileError, FileNotFoundError):
        return None
    if not run.scene or not run.resolved:  # an HDF5 file, but not a run file
        return None
    return scenefile.Scene.from_resolved(run.scene, _scene_part(run.resolved))


def _scene_part(resolved: dict) -> dict:
    return {k: v for k, v in resolved.items() if k not in ("build", "version")}


def _finish(result: RunResult) -> runfile.RunFile:
    if result.status == "diverged":
        raise result.error
    if result.status == "interrupted" and result.step < result.n_steps:
        raise KeyboardInterrupt(f"run interrupted at step {result.step} of {result.n_steps}; the checkpoint is "
                                f"written, continue with granrust.resume({result.path!r})")
    return runfile.open_run(result.path)


def run(scene: Any, out: str | os.PathLike, *, threads: int | None = None, quiet: bool = False,
        checkpoint_every: Any = None, force: bool = False, overrides: Mapping[str, Any] | None = None,
        wall_limit: float | None = None) -> runfile.RunFile:
    """Run a scene (path to a TOML file, TOML text, a mapping or a loaded Scene) into the
    HDF5 file ``out`` and return it opened (``granrust.run``). Ctrl-C writes a checkpoint
    and raises KeyboardInterrupt; a diverging run raises SimulationDiverged (its step and
    grain) after the samples so far are written."""
    return _finish(execute(scene, out, threads=threads, quiet=quiet, checkpoint_every=checkpoint_every,
                           force=force, overrides=overrides, wall_limit=wall_limit))


def resume(path: str | os.PathLike, *, threads: int | None = None, quiet: bool = False,
           checkpoint_every: Any = None, wall_limit: float | None = None, restart: bool = False) -> runfile.RunFile:
    """Continue a run file from its last checkpoint and return it opened (``granrust.resume``);
    ``restart`` runs its scene again from the start when it cannot be continued."""
    return _finish(execute_resume(path, threads=threads, quiet=quiet, checkpoint_every=checkpoint_every,
                                  wall_limit=wall_limit, restart=restart))

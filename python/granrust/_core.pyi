"""Type stubs of the compiled kernel binding (crates/dem-py). Use granrust.System instead."""
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = ["System", "Snapshot", "Contact", "Wall", "Drive", "Clump", "Lid", "Tracking", "Grains", "Domain",
           "rayleigh_time", "stiffness_from_materials", "mesh_probe", "observables", "drive_start", "__version__",
           "target_features"]

__version__: str
# The x86-64-v3 processor features the kernel was compiled to use (.cargo/config.toml).
target_features: list[str]

def rayleigh_time(radius_min: float, density: float, young: float, poisson: float) -> float: ...
def stiffness_from_materials(young_a: float, poisson_a: float, young_b: float, poisson_b: float) -> tuple[float, float]: ...
def mesh_probe(
    vertices: npt.NDArray[np.float64], triangles: npt.NDArray[np.int64], points: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
def observables() -> list[dict[str, Any]]: ...
def drive_start(drive: Drive) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

_Vec3 = tuple[float, float, float]

@final
class Contact:
    def __new__(cls, kn: float, kt: float, gamma_n: float, gamma_t: float, mu: float, alpha_n: float,
                clip_attraction: bool = False) -> Contact: ...
    kn: float
    kt: float
    gamma_n: float
    gamma_t: float
    mu: float
    alpha_n: float
    clip_attraction: bool

@final
class Wall:
    @staticmethod
    def plane(point: _Vec3, normal: _Vec3, contact: Contact, *, tangential: bool = True, arm: str = "contact",
              driven: bool = False) -> Wall: ...
    @staticmethod
    def cylinder(radius: float, axis: tuple[float, float], contact: Contact, *, tangential: bool = True,
                 arm: str = "contact", driven: bool = False) -> Wall: ...
    @staticmethod
    def cone(apex: _Vec3, slope: float, contact: Contact, *, tangential: bool = True, arm: str = "contact",
             driven: bool = False) -> Wall: ...
    @staticmethod
    def mesh(vertices: npt.NDArray[np.float64], triangles: npt.NDArray[np.int64], contact: Contact, *,
             tangential: bool = True, arm: str = "contact", driven: bool = False) -> Wall: ...
    kind: str
    driven: bool

@final
class Drive:
    @staticmethod
    def sine(amplitude: float, frequency: float, phase: float, direction: _Vec3) -> Drive: ...
    @staticmethod
    def noise(gamma: float, band: tuple[float, float], components: int, seed: int, direction: _Vec3,
              g: float) -> Drive: ...
    kind: str

@final
class Clump:
    def __new__(cls, members: list[int], centre: _Vec3, omega: float = 0.0, torque: float = 0.0) -> Clump: ...

@final
class Lid:
    def __new__(cls, wall: Wall, mass: float) -> Lid: ...

@final
class Tracking:
    def __new__(cls, collective_axis: tuple[float, float] | None = None, energy: bool = False,
                walls: list[int] = ...) -> Tracking: ...

@final
class Grains:
    def __new__(cls, position: npt.NDArray[np.float64], velocity: npt.NDArray[np.float64],
                omega: npt.NDArray[np.float64], radius: npt.NDArray[np.float64], mass: npt.NDArray[np.float64],
                species: npt.NDArray[np.int64]) -> Grains: ...
    n: int

@final
class Domain:
    def __new__(cls, lo: _Vec3, hi: _Vec3, periodic: tuple[bool, bool, bool] = ...) -> Domain: ...

@final
class Snapshot:
    @staticmethod
    def from_arrays(arrays: dict[str, Any]) -> Snapshot: ...
    def to_arrays(self) -> dict[str, Any]: ...
    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]: ...
    tag: npt.NDArray[np.uint32]
    position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    omega: npt.NDArray[np.float64]
    force: npt.NDArray[np.float64]
    torque: npt.NDArray[np.float64]
    reference: npt.NDArray[np.float64]
    damping: npt.NDArray[np.float64]
    shear: npt.NDArray[np.float64]
    normal_force: npt.NDArray[np.float64]
    normal_damping: npt.NDArray[np.float64]
    image: npt.NDArray[np.int32]
    pairs: npt.NDArray[np.uint32]
    wall_shear: list[npt.NDArray[np.float64]]
    wall_normal_force: list[npt.NDArray[np.float64]]
    wall_normal_damping: list[npt.NDArray[np.float64]]
    drive_phasor: npt.NDArray[np.float64]
    clumps: npt.NDArray[np.float64]
    lid: list[float] | None
    collective: list[float] | None
    energy: list[float] | None
    step: int
    builds: int

@final
class System:
    def __new__(
        cls,
        grains: Grains,
        pair_params: npt.NDArray[np.float64],
        domain: Domain,
        gravity: _Vec3,
        dt: float,
        *,
        clip_attraction: bool = False,
        walls: list[Wall] = ...,
        drive: Drive | None = None,
        bodies: list[Clump] = ...,
        lid: Lid | None = None,
        tracking: Tracking | None = None,
        skin: float | None = None,
        threads: int = 0,
        max_initial_overlap: float = ...,  # dem_core::DEFAULT_MAX_INITIAL_OVERLAP (0.02)
        rebuild_every_step: bool = False,
        start_time: float = 0.0,
        lammps_legacy: bool = False,
        edge_correction: bool = True,
    ) -> System: ...
    def run(self, steps: int) -> None: ...
    n: int
    time: float
    step: int
    dt: float
    stable_dt: float
    skin: float
    threads: int
    neighbour_builds: int
    position: npt.NDArray[np.float64]
    unwrapped_position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    omega: npt.NDArray[np.float64]
    force: npt.NDArray[np.float64]
    torque: npt.NDArray[np.float64]
    radius: npt.NDArray[np.float64]
    mass: npt.NDArray[np.float64]
    def set_velocities(self, velocity: npt.NDArray[np.float64], omega: npt.NDArray[np.float64]) -> None: ...
    def kinetic_energy(self) -> tuple[float, float]: ...
    def elastic_energy(self) -> tuple[float, float]: ...
    def potential_energy(self) -> float: ...
    def momentum(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def drive_state(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def stage_times(self) -> dict[str, float]: ...
    def observe(self, name: str, axis: tuple[float, float] = ..., wall: int | None = None,
                tolerance: float = 0.0, body: int = 0) -> dict[str, Any]: ...
    def contact_count(self) -> int: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...
    def set_drive(self, drive: Drive | None, driven: list[bool]) -> None: ...
    def add_lid(self, lid: Lid) -> None: ...
    def remove_lid(self) -> None: ...
    def add_wall(self, wall: Wall) -> None: ...
    def set_applied_torque(self, body: int, torque: float) -> None: ...
    def set_tracking(self, tracking: Tracking) -> None: ...
    def set_domain(self, domain: Domain) -> None: ...
    def restart_clock(self, time: float) -> None: ...
    def translate(self, shift: tuple[float, float, float]) -> None: ...
    def start_from(self, snapshot: Snapshot, time: float) -> None: ...

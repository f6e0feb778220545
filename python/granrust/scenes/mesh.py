"""Triangle meshes of simple surfaces for :class:`~granrust.system.MeshWall`, and STL output.

Triangles are wound counter-clockwise seen from the side the normal points to (the
kernel's mesh walls repel grains on both sides, so the winding only matters for other
tools reading the STL).
"""
from __future__ import annotations

import hashlib
import math
import struct
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from granrust.errors import SceneError

if TYPE_CHECKING:
    from granrust.resolved import MeshContainer, ResolvedScene
    from granrust.scenes.scene import Built


def _frame(normal: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = np.asarray(normal, dtype=np.float64)
    norm = np.linalg.norm(n)
    if not norm > 0:
        raise SceneError(f"normal = {normal}: must be non-zero")
    n = n / norm
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u), n


def plane_mesh(point: Sequence[float], normal: Sequence[float], half_size: float,
               divisions: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A square of side ``2 half_size`` centred on ``point`` in the plane of ``normal``,
    split into ``divisions^2`` squares of two triangles each: (vertices, triangles)."""
    if divisions < 1 or not half_size > 0:
        raise SceneError(f"plane_mesh needs divisions >= 1 and half_size > 0, got {divisions}, {half_size}")
    u, v, _ = _frame(normal)
    s = np.linspace(-half_size, half_size, divisions + 1)
    a, b = np.meshgrid(s, s, indexing="ij")
    vertices = np.asarray(point, dtype=np.float64) + a.reshape(-1, 1) * u + b.reshape(-1, 1) * v
    k = divisions + 1
    tris = []
    for i in range(divisions):
        for j in range(divisions):
            p00, p10, p01, p11 = i * k + j, (i + 1) * k + j, i * k + j + 1, (i + 1) * k + j + 1
            tris += [(p00, p10, p11), (p00, p11, p01)]
    return vertices, np.array(tris, dtype=np.int64)


def box_mesh(lo: Sequence[float], hi: Sequence[float], *, open_top: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The faces of the box ``[lo, hi]`` (without the top face if ``open_top``)."""
    lo_, hi_ = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    if np.any(hi_ <= lo_):
        raise SceneError(f"box_mesh: need lo < hi, got {lo}, {hi}")
    corners = np.array([[x, y, z] for z in (lo_[2], hi_[2]) for y in (lo_[1], hi_[1]) for x in (lo_[0], hi_[0])])
    # corner index = 4 z + 2 y + x (0/1 each); faces as quads wound outward
    quads = [(0, 2, 3, 1), (0, 1, 5, 4), (1, 3, 7, 5), (3, 2, 6, 7), (2, 0, 4, 6)]
    if not open_top:
        quads.append((4, 5, 7, 6))
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return corners, np.array(tris, dtype=np.int64)


def cone_cylinder_mesh(radius: float, cone_height: float, height: float, *, segments: int = 96,
                       axis: Sequence[float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """The funnel (apex at z = 0) and the cylinder up to ``height``, with ``segments``
    facets around: a polyhedral stand-in for the cone and cylinder walls (its facets lie
    inside the true surfaces, by at most radius (1 - cos(pi / segments)))."""
    if segments < 3:
        raise SceneError(f"segments = {segments}: must be >= 3")
    phi = 2 * math.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(phi) + axis[0], radius * np.sin(phi) + axis[1]], axis=1)
    apex = np.array([[axis[0], axis[1], 0.0]])
    low = np.column_stack([ring, np.full(segments, cone_height)])
    high = np.column_stack([ring, np.full(segments, height)])
    vertices = np.concatenate([apex, low, high])
    tris = []
    for i in range(segments):
        j = (i + 1) % segments
        tris.append((0, 1 + j, 1 + i))
        a, b, c, d = 1 + i, 1 + j, 1 + segments + j, 1 + segments + i
        tris += [(a, c, b), (a, d, c)]
    return vertices, np.array(tris, dtype=np.int64)


def inside_sites(vertices: np.ndarray, triangles: np.ndarray, spacing: float, clearance: float) -> np.ndarray:
    """Sites of a simple cubic lattice of ``spacing`` over the mesh's bounding box that lie
    inside the container and at least ``clearance`` from every triangle, ordered from the
    bottom up (z, then y, then x), shape (N, 3).

    Inside means that a vertical ray from the site downwards crosses the mesh an odd number
    of times: the interior of a closed mesh, and the space above the floor of a container
    open at the top (a cup), where a closed-mesh test would have no answer.
    """
    from granrust import _core
    from granrust.system import check_mesh

    if not (spacing > 0 and clearance >= 0):
        raise SceneError(f"inside_sites needs spacing > 0 and clearance >= 0, got {spacing}, {clearance}")
    check_mesh(vertices, triangles, "inside_sites")
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    t = np.ascontiguousarray(triangles, dtype=np.int64)
    lo, hi = v.min(axis=0) + clearance, v.max(axis=0) - clearance
    if np.any(hi < lo):
        return np.zeros((0, 3))
    # (the 1e-9 keeps a site that lies exactly at the clearance from the far side)
    axes = [lo[a] + spacing * np.arange(int((hi[a] - lo[a]) / spacing + 1e-9) + 1) for a in range(3)]
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    sites = np.ascontiguousarray(np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1))
    distance, crossings = _core.mesh_probe(v, t, sites)
    return sites[(crossings % 2 == 1) & (distance >= clearance)]


def write_stl(path: str, vertices: np.ndarray, triangles: np.ndarray, *, name: str = "granrust") -> None:
    """Write a binary STL file."""
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    corners = v[t]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    with open(path, "wb") as f:
        f.write(name.encode()[:80].ljust(80, b" "))
        f.write(struct.pack("<I", len(t)))
        for n, c in zip(normals, corners):
            f.write(struct.pack("<12fH", *n, *c.ravel(), 0))


def read_mesh_file(path: Path, where: str) -> tuple[str, np.ndarray, np.ndarray]:
    """(sha256 of the file, vertices, triangles) of an STL file; errors start with ``where``."""
    from granrust.system import parse_stl

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SceneError(f"{where}: cannot read {path}: {exc.strerror}") from None
    try:
        vertices, triangles = parse_stl(data, str(path))
    except SceneError as exc:
        raise SceneError(f"{where}: {exc}") from None
    return hashlib.sha256(data).hexdigest(), vertices, triangles


def container_mesh(container: MeshContainer) -> tuple[np.ndarray, np.ndarray]:
    """The container's mesh (scaled to m), after checking that the file is the one the
    scene was resolved with (a resumed run must see the same walls)."""
    where = f"[container].path = {container.path!r}"
    digest, vertices, triangles = read_mesh_file(Path(container.path), where)
    if digest != container.sha256:
        raise SceneError(f"{where}: the mesh file changed since the scene was resolved "
                         f"(sha256 {digest[:12]}..., expected {container.sha256[:12]}...)")
    return vertices * container.scale, triangles


def build_mesh(r: ResolvedScene, threads: int) -> Built:
    """A container given as a triangle mesh (STL), moved as a whole by the drive. Grains
    start on a simple cubic lattice over the mesh's bounding box, at the sites inside the
    container (:func:`granrust.scenes.mesh.inside_sites`) from the bottom up: ``pour``
    leaves a gap of 5 % of a diameter and lets them fall, ``lattice`` packs them 0.1 %
    apart with Gaussian velocities of ``velocity_sigma``. The builder of
    ``[container].kind = "mesh"``."""
    from granrust.scenes import sections
    from granrust.scenes.box import domain_margin, grain_arguments, seeded_radii
    from granrust.scenes.scene import Built
    from granrust.system import MeshWall, System

    c, g = r.container, r.grains
    rng, radii = seeded_radii(r)
    rmax = float(radii.max())
    vertices, triangles = container_mesh(c)
    spacing = 2 * rmax * (1.05 if g.fill == "pour" else 1.001)
    sites = inside_sites(vertices, triangles, spacing, 1.001 * rmax)
    if len(sites) < g.count:
        raise SceneError(f"[grains].count = {g.count} does not fit in the mesh container {c.path}: room for "
                         f"{len(sites)} grains at a lattice spacing of {spacing:g} m")
    pos = sites[: g.count].copy()
    wall = MeshWall(vertices=vertices, triangles=triangles, params=sections.params(c.walls),
                    tangential=c.walls.tangential, arm=c.walls.arm, driven=r.drive.kind != "none")
    margin = domain_margin(r, rmax)
    lo_m, hi_m = np.min(vertices, axis=0), np.max(vertices, axis=0)
    lo = [float(x) - margin for x in lo_m]
    hi = [float(hi_m[0]) + margin, float(hi_m[1]) + margin, float(hi_m[2]) + max(0.1, 20 * rmax)]
    axis = (0.5 * float(lo_m[0] + hi_m[0]), 0.5 * float(lo_m[1] + hi_m[1]))
    names_w = {"mesh": 0}
    system = System(walls=[wall], **grain_arguments(r, threads, rng, radii, pos, names_w, 1, (lo, hi),
                                                    (False, False, False), axis))
    return Built(system=system, axis=axis, walls=names_w,
                 info={"builder": "granrust.scenes.mesh", "triangles": int(len(triangles)),
                       "domain": [lo, hi]})

"""A triangle-mesh wall at the position of a plane wall gives the same bouncing grain (issue 3).

The reference is the plane wall: a grain dropped with a horizontal velocity and spin onto
a square of triangles lying in the plane z = 0 must follow the plane's trajectory to
1e-9 (relative to the grain's radius for positions, to its speed for velocities), through
several bounces with friction; the mesh is given as arrays, and read back from an STL file.
"""
from __future__ import annotations

import numpy as np
import pytest

from granrust.scenes.mesh import box_mesh, plane_mesh, write_stl
from granrust.scenes.parameters import TABLE_A1
from granrust.system import MeshWall, PlaneWall, SineMotion, System

R = 2e-3
START = np.array([[0.001, -0.002, 0.006]])
V0 = np.array([[0.05, 0.02, -0.3]])
W0 = np.array([[10.0, -30.0, 5.0]])


def trajectory(wall, steps: int = 6000, every: int = 50) -> np.ndarray:
    s = System(START, R, contacts=TABLE_A1.grain, velocities=V0, omegas=W0, walls=[wall],
               domain=((-0.03, -0.03, -0.01), (0.03, 0.03, 0.03)))
    out = []
    for _ in range(steps // every):
        s.run(every)
        out.append(np.concatenate([s.position[0], s.velocity[0], s.omega[0]]))
    return np.array(out)


def compare(a: np.ndarray, b: np.ndarray) -> None:
    assert np.max(np.abs(a[:, :3] - b[:, :3])) <= 1e-9 * R
    assert np.max(np.abs(a[:, 3:6] - b[:, 3:6])) <= 1e-9 * 0.3
    assert np.max(np.abs(a[:, 6:] - b[:, 6:])) <= 1e-9 * 0.3 / R


@pytest.mark.parametrize("divisions", [1, 4])
def test_mesh_plane_bounces_a_grain_like_the_plane(divisions):
    plane = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), params=TABLE_A1.wall)
    v, t = plane_mesh((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.025, divisions)
    mesh = MeshWall(vertices=v, triangles=t, params=TABLE_A1.wall)
    a, b = trajectory(plane), trajectory(mesh)
    assert np.ptp(a[:, 2]) > 0.5 * R       # it bounces
    assert np.min(a[:, 2]) < R             # and touches
    compare(a, b)


def test_vibrating_mesh_plane_matches_the_vibrating_plane():
    motion = SineMotion.from_gamma(3.0, 100.0)
    plane = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), params=TABLE_A1.wall, motion=motion)
    v, t = plane_mesh((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.025, 2)
    mesh = MeshWall(vertices=v, triangles=t, params=TABLE_A1.wall, motion=motion)
    compare(trajectory(plane, 8000), trajectory(mesh, 8000))


def test_mesh_from_stl_file_matches_the_plane(tmp_path):
    # an open box whose floor is the plane z = 0; coordinates exact in float32
    v, t = box_mesh((-0.0625, -0.0625, 0.0), (0.0625, 0.0625, 0.0625))
    path = tmp_path / "box.stl"
    write_stl(str(path), v, t)
    mesh = MeshWall.from_stl(str(path), params=TABLE_A1.wall)
    assert len(mesh.triangles) == 10
    plane = PlaneWall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), params=TABLE_A1.wall)
    compare(trajectory(plane), trajectory(mesh))

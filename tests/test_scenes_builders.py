"""What every builder returns: a ready system and a plain, sourced record of its inputs."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granrust.errors import SceneError
from granrust.scenes import Scene, periodic_box, quasi2d_layer, vibrated_cylinder
from granrust.system import ConeWall, CylinderWall, PlaneWall


def plain(scene: Scene) -> dict:
    return json.loads(json.dumps(scene.resolved))


def test_cylinder_scene_record():
    scene = vibrated_cylinder(60, gamma=19.5, freq=200.0, vane="free", top=True, seed=3, max_pour_time=0.4,
                              track=["collective_rotation"])
    r = plain(scene)
    assert r["container"]["slope_deg"] == pytest.approx(15.7987, abs=1e-4)
    assert r["parameters"]["table"] == "table A.1" and r["parameters"]["wall"]["source"] == "table A.1 (sp)"
    assert r["drive"]["amplitude"] == pytest.approx(19.5 * 9.81 / (2 * math.pi * 200) ** 2)
    assert r["vane"]["inertia"] == pytest.approx(351.88e-9, rel=1e-4)
    assert r["dt"] == pytest.approx(0.2 * r["t_ray"]) and r["t_ray"] == pytest.approx(6.7467e-5, rel=1e-4)
    assert isinstance(scene.walls[0], ConeWall) and isinstance(scene.walls[1], CylinderWall)
    assert isinstance(scene.walls[2], PlaneWall) and scene.bottom_wall == 0 and scene.axis == (0.0, 0.0)
    assert all(w.driven for w in scene.walls) and scene.system.drive is scene.drive
    assert "vane" in scene.observables and scene.lid is None
    assert scene.preparation["pour"]["seed"] == 3
    scene.system.run(10)
    assert math.isfinite(scene.system.observe("collective_rotation")["theta_c"])


def test_chapter_6_set_up_uses_table_a3():
    scene = vibrated_cylinder(80, vane="torque", lid=True, seed=1, max_pour_time=0.4)
    r = plain(scene)
    assert r["parameters"]["table"] == "table A.3" and r["vane"]["torque"] == 6e-3
    assert r["lid"]["mass"] == 0.218 and scene.lid_wall == len(scene.walls)
    assert scene.preparation["lid"]["settled_height"] < scene.preparation["lid"]["initial_height"] + 1e-9
    assert scene.system.observe("lid")["z"] == pytest.approx(r["lid"]["height"])


def test_layer_and_box_records():
    r = plain(quasi2d_layer("SD", gamma=0.8, periodic_x=False))
    assert r["crystal"]["n"] == 63 - 4 - 3 and r["periodic_x"] is False   # the odd rows' boundary sites dropped
    box = periodic_box(40, gamma=2.0, size=(0.03, 0.03), seed=2, top=0.05, max_pour_time=0.4)
    r = plain(box)
    assert r["geometry"]["size"] == [0.03, 0.03] and r["drive"]["phase"] == pytest.approx(math.pi / 2)
    assert len(box.walls) == 2 and not box.walls[1].driven
    p = box.system.position
    assert np.all((p[:, :2] >= -0.015) & (p[:, :2] < 0.015))


def test_builder_errors_name_the_argument():
    with pytest.raises(SceneError, match="vane"):
        vibrated_cylinder(10, vane="spinning")
    with pytest.raises(SceneError, match="lid"):
        vibrated_cylinder(0, lid=True)
    with pytest.raises(SceneError, match="track"):
        vibrated_cylinder(0, track=["msd"])
    with pytest.raises(SceneError, match="positions"):
        vibrated_cylinder(3, positions=np.zeros((2, 3)))
    with pytest.raises(SceneError, match="gamma"):
        periodic_box(10)

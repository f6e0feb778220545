"""The typed sections of a resolved scene (:mod:`granrust.resolved`) and their dict form.

The dict form is what run files record and campaign hashes digest; it must stay the
resolved dict the scene files had before the sections were typed (recorded from main at
bcb0311 in ``tests/data/resolved_examples.json``), or old run files and campaign hashes
would no longer match.
"""
import dataclasses
import json
from pathlib import Path

import pytest

from granrust import campaign, scenefile
from granrust.resolved import ResolvedScene, SineDrive, WallsSection
from granrust.system import STANDARD_GRAVITY

OLD = json.loads((Path(__file__).parent / "data" / "resolved_examples.json").read_text())


def _portable(resolved: dict) -> dict:
    """The mesh file's path is absolute: compare its name only."""
    if resolved["container"]["kind"] == "mesh":
        resolved["container"]["path"] = Path(resolved["container"]["path"]).name
    return resolved


@pytest.mark.parametrize("name", scenefile.examples())
def test_dict_form_is_the_old_resolved_dict(name):
    scene = scenefile.load(name)
    assert _portable(scene.resolved) == OLD[name]
    # and its JSON (run files, campaign hashes) is the old one, byte for byte
    assert json.dumps(_portable(scene.resolved), sort_keys=True) == json.dumps(OLD[name], sort_keys=True)


@pytest.mark.parametrize("name", scenefile.examples())
def test_dict_form_reads_back_to_the_same_sections(name):
    scene = scenefile.load(name)
    again = ResolvedScene.from_dict(json.loads(scene.resolved_json()))
    assert again == scene.sections
    assert campaign.scene_hash(scenefile.Scene.from_resolved(scene.text, again.to_dict())) == campaign.scene_hash(scene)


def test_sections_are_typed_and_frozen():
    scene = scenefile.load("quasi2d_hex", overrides={"container.walls.mu": 0.25, "drive.frequency": 80.0})
    s = scene.sections
    assert isinstance(s.container.walls, WallsSection) and s.container.walls.mu == 0.25
    assert isinstance(s.drive, SineDrive) and s.drive.frequency == 80.0
    assert s.drive.amplitude == pytest.approx(s.drive.gamma * STANDARD_GRAVITY / (2 * 3.141592653589793 * 80.0) ** 2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.container.walls.mu = 0.5  # type: ignore[misc]


def test_optional_keys_stay_out_of_the_dict_form():
    """Keys the old dict had only when they applied (a restitution's, a hex layout's, a
    record entry's options) are left out when None."""
    scene = scenefile.load("box", overrides={"container.walls.restitution": 0.5, "container.walls.damping": "tsuji",
                                             "record.coordination": {"interval": 0.01}})
    walls = scene.resolved["container"]["walls"]
    assert walls["restitution"] == 0.5 and "reference_speed" not in walls and "reff" not in walls
    assert "defects" not in scene.resolved["grains"]
    assert scene.resolved["record"]["coordination"]["tolerance"] == 0.0
    assert "wall" not in scene.resolved["record"]["coordination"]

"""The layers and the periodic box are prepared as one system's history (issue 11): the pour's
System is the run's, and the run starts with the contact histories the pour left (a rebuild
from the poured positions would start them from zero)."""
from __future__ import annotations

import numpy as np
import pytest

from granrust.scenes import layer
from granrust.scenes.layer import periodic_box, quasi2d_layer


@pytest.fixture
def pours(monkeypatch):
    """Each pour's System and its state at the pour's end, as the builder gets them."""
    seen: list[dict] = []
    real = layer.pour

    def recording(*args, **kwargs):
        result, system = real(*args, **kwargs)
        seen.append({"system": system, "state": system.snapshot(), "time": system.time, "step": system.step})
        return result, system

    monkeypatch.setattr(layer, "pour", recording)
    return seen


def pair_shear(state) -> dict[tuple[int, int], tuple[float, ...]]:
    """The tangential history of each grain pair in contact, by the grains' tags, seen from
    the lower tag (a snapshot is in the kernel's order, which may change between two
    snapshots; the history of the pair (j, i) is minus that of (i, j))."""
    state = state.to_arrays()
    tag = np.asarray(state["tag"])
    out = {}
    for (i, j), shear in zip(np.asarray(state["pairs"]).reshape(-1, 2), np.asarray(state["shear"]).reshape(-1, 3)):
        a, b = int(tag[i]), int(tag[j])
        out[(min(a, b), max(a, b))] = tuple(shear if a < b else -shear)
    return out


def wall_shear(state, wall: int) -> np.ndarray:
    """Wall ``wall``'s tangential history of each grain, in tag order."""
    state = state.to_arrays()
    tag = np.asarray(state["tag"])
    out = np.empty((len(tag), 3))
    out[tag] = np.asarray(state["wall_shear"][wall])
    return out


def check_one_history(scene, pours: list[dict]) -> None:
    assert len(pours) == 1
    poured = pours[0]
    system = scene.system
    assert system is poured["system"], "the run's System is the pour's"
    assert poured["time"] > 0 and poured["step"] > 0, "the pour ran"
    assert system.time == 0.0 and system.step == 0, "the run's clock starts at 0"
    before, after = pair_shear(poured["state"]), pair_shear(system.snapshot())
    sheared = [k for k, v in before.items() if any(v)]
    assert len(sheared) >= 10, "the settled grains hold shear between them"
    assert {k: after[k] for k in sheared} == {k: before[k] for k in sheared}
    floor_before = wall_shear(poured["state"], 0)
    assert np.count_nonzero(np.abs(floor_before).sum(axis=1)) >= 3, "grains hold shear on the plate"
    assert np.array_equal(wall_shear(system.snapshot(), 0), floor_before)
    assert system.walls[0].driven and system.drive is scene.drive


def test_random_layer_runs_with_the_pours_contact_histories(pours):
    scene = quasi2d_layer("random", gamma=1.0, seed=2, n_grains=40)
    check_one_history(scene, pours)
    top = scene.walls[-1]
    assert top.normal == (0.0, 0.0, -1.0) and top.point[2] == pytest.approx(0.050), "the top wall comes last"
    assert [w.normal for w in scene.walls[1:3]] == [(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)]


def test_periodic_box_runs_with_the_pours_contact_histories(pours):
    scene = periodic_box(100, gamma=2.0, size=(0.02, 0.02), seed=2, top=0.05, max_pour_time=0.4)
    check_one_history(scene, pours)
    assert len(scene.walls) == 2 and not scene.walls[1].driven


def test_lidded_box_keeps_its_histories_through_the_lid(pours):
    scene = periodic_box(100, gamma=2.0, size=(0.02, 0.02), seed=2, lid=0.01, max_pour_time=0.4)
    system = scene.system
    assert system is pours[0]["system"] and system.step == 0 and scene.lid is not None
    # the lid settled on the pile in the same system: the run starts with sheared contacts
    # (a system rebuilt from the positions would start with none), most of them the pour's
    before, after = pair_shear(pours[0]["state"]), pair_shear(system.snapshot())
    sheared_before = {k for k, v in before.items() if any(v)}
    sheared_after = {k for k, v in after.items() if any(v)}
    assert len(sheared_before) >= 10
    assert len(sheared_after & sheared_before) >= 0.5 * len(sheared_before), (len(sheared_after), len(sheared_before))
    assert scene.system.observe("lid")["z"] == pytest.approx(scene.resolved["lid"]["height"])

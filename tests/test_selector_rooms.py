"""The offline selector in a room nobody tuned it on: a room of `vlmppi scenes generate` (seed 9037, turned
by 90 degrees so the mission runs along +y and "left" is -x). Its things are read from the loaded scene's
geoms, its sides from the scene's mission frame, and the candidates of the real planner are judged there."""

import numpy as np
import pytest

from vlmppi.config import OfflineSelectorConfig, Settings
from vlmppi.grounding.selectors.base import Candidates
from vlmppi.grounding.selectors.geometry import scene_objects

SEED = 9037  # features: axis boxes, a table, an ellipsoid; turned


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    from vlmppi.world.generate import write_rooms
    from vlmppi.world.scene import load_scene

    out = tmp_path_factory.mktemp("rooms")
    row = write_rooms(1, SEED, out, Settings())[0]
    fmt = lambda p: ",".join(f"{v:.3f}" for v in p)  # noqa: E731
    scene = load_scene(str(out / row["room"] / "scene.xml"), Settings().world.scenes_dir,
                       start=fmt(row["start"]), goal=fmt(row["goal"]))  # fmt: skip
    return scene


@pytest.fixture(scope="module")
def offline():
    from vlmppi.grounding.selectors.offline import OfflineSelector

    return OfflineSelector(OfflineSelectorConfig())


def test_the_rooms_things_come_from_its_geoms(room):
    objects = scene_objects(room)
    words = set().union(*(o.words for o in objects))
    assert {"table", "wall", "ceiling", "box", "ellipsoid"} <= words
    assert "floor" not in {o.name for o in objects}  # a plane is no thing to fly over
    table = [o for o in objects if "table" in o.words]
    assert len(table) == 5  # the top and its four legs, each with its world box
    top = max(table, key=lambda o: o.hi[2])
    assert 0.66 < top.hi[2] < 0.83 and all(o.hi[2] <= top.hi[2] + 1e-6 for o in table)


def candidates_past(room, thing, objects):
    """Six 3 m straight candidates past ``thing`` along the room's mission axis: shortest, safe_center and
    aggressive over it (0.25 m above its top), left_hug 1.2 m to its left, right_hug 1.2 m to its right,
    high_fly over it at 1.9 m."""
    m = room.mission
    c = 0.5 * (thing.lo + thing.hi)
    s = np.linspace(-1.5, 1.5, 33)
    lateral = (0.0, 0.0, 1.2, -1.2, 0.0, 0.0)
    z = np.array([0.25, 0.25, 0.25, 0.25, 0.0, 0.25]) + thing.hi[2]
    z[4] = 1.9
    states = np.zeros((6, 33, 7))
    for k in range(6):
        p = c[None, :] + s[:, None] * m.n_long[None, :] + lateral[k] * m.n_lat[None, :]
        states[k, :, 0:3] = p
        states[k, :, 2] = z[k]
        states[k, :, 3:6] = (1.6 if k == 5 else 1.0) * m.n_long
    return Candidates(states, np.ones(6, bool), np.full(6, 0.3), m.start, m.n_lat, m.n_long, objects=objects)


def test_object_phrases_in_the_unseen_room(room, offline):
    assert abs(room.mission.n_long[1]) > 0.95  # the mission runs along y: left and right are -x and +x
    objects = scene_objects(room)
    top = max((o for o in objects if "table" in o.words), key=lambda o: o.hi[2])
    c = offline.select(None, "pass the table on its left", candidates_past(room, top, objects), "")
    assert c.key == "left_hug" and "left of the table" in c.reason, c.reason
    c = offline.select(None, "keep the table on your left", candidates_past(room, top, objects), "")
    assert c.key == "right_hug" and "right of the table" in c.reason, c.reason  # the drone passes right of it
    c = offline.select(None, "go up over the table", candidates_past(room, top, objects), "")
    assert c.key == "high_fly" and "over the table" in c.reason, c.reason
    # high_fly not on offer: a feasible one that does go over the table's top is taken
    cands = candidates_past(room, top, objects)
    cands.feasible[4] = False
    c = offline.select(None, "go up over the table", cands, "")
    assert c.key in ("shortest", "safe_center", "aggressive"), c.reason
    # a thing this room does not have: the words decide, and the reason does not pretend otherwise
    c = offline.select(None, "pass the sofa on its right", candidates_past(room, top, objects), "")
    assert c.key == "right_hug" and "sofa" not in c.reason


def test_the_planners_candidates_in_the_unseen_room(room, offline):
    """From the start, after 30 iterations of the real (routed, smoothed) ensemble: each side, height and
    speed request gets a feasible candidate that does it within the documented tolerance."""
    from vlmppi.planning.ensemble import MppiEnsemble, heading_to_goal
    from vlmppi.runtime.flight import world_for

    s = Settings()
    esdf = world_for(room, s)
    planner = MppiEnsemble(s.planning, s.modes, esdf, room.mission, s.vehicle.radius_m, seed=1)
    x = np.concatenate([room.mission.start, [0.0, 0.0, 0.0], [heading_to_goal(room.mission)]])
    for _ in range(30):
        plan = planner.step(x)
    m = room.mission
    objects = scene_objects(room)
    cands = Candidates(plan.states, plan.feasible, plan.min_gap, m.start, m.n_lat, m.n_long, objects=objects)
    available = cands.available
    assert len(available) >= 4, plan.feasible
    p = plan.states[:, :, 0:3]
    lat = ((p - m.start) @ m.n_lat).mean(1)
    height = p[:, :, 2].mean(1)
    speed = np.linalg.norm(plan.states[:, :, 3:6], axis=2).mean(1)
    for text, value, tolerance in (
        ("keep to the left side", lat, 0.15),
        ("stay on the right", -lat, 0.15),
        ("climb high", height, 0.2),
        ("as quick as you can", speed, 0.4 * speed[available].max()),
    ):
        c = offline.select(None, text, cands, "")
        assert c.index in available, (text, c.reason)
        if text in ("keep to the left side", "stay on the right"):  # the hug while it is clearly on that side
            hug = 2 if "left" in text else 3
            if hug in available and value[hug] >= 0.15:
                assert c.index == hug, (text, c.reason, value)
                continue
        assert value[c.index] >= value[available].max() - tolerance - 1e-9, (text, c.reason, value)
    c = offline.select(None, "keep to the left side", cands, "")
    assert c.key == "left_hug" or "falls short" in c.reason or "not feasible" in c.reason, c.reason

"""Per-mode routes (planning/routes.py), the progress watch, generated rooms and safe land.

Rooms here are small MJCF written by the tests: an obstacle centred on the axis (where safe_center used
to hover until the timeout and shortest/aggressive flipped sides with the seed), and a room whose left
side is walled off (left_hug must still arrive, and say its route is a fallback).
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch
import yaml

from conftest import ROOT
from vlmppi.modes import KEYS
from vlmppi.planning.route_tables import RouteTables
from vlmppi.planning.routes import mode_routes
from vlmppi.runtime.flight import fly_mode, world_for
from vlmppi.world import load_scene
from vlmppi.world.generate import generate_room

ROOM = """<mujoco model="{name}">
  <worldbody>
    <geom name="floor" type="plane" size="8 4 0.1"/>
    <geom name="ceiling" type="box" size="5.1 2.6 0.05" pos="4 0 3.05"/>
    <geom name="wall_back" type="box" size="0.05 2.6 1.5" pos="-1.05 0 1.5"/>
    <geom name="wall_front" type="box" size="0.05 2.6 1.5" pos="9.05 0 1.5"/>
    <geom name="wall_left" type="box" size="5.1 0.05 1.5" pos="4 2.55 1.5"/>
    <geom name="wall_right" type="box" size="5.1 0.05 1.5" pos="4 -2.55 1.5"/>
    {extra}
  </worldbody>
</mujoco>"""
# a floor-to-ceiling block centred on the axis: both sides are the same length
PILLAR = '<geom name="pillar" type="box" size="0.4 0.6 1.5" pos="4 0 1.5"/>'
# a partition from the left wall to just right of the axis: the left side is walled off at x = 4
LEFT_WALLED = '<geom name="partition" type="box" size="0.1 1.45 1.5" pos="4 1.05 1.5"/>'


def room(tmp_path, name, extra):
    path = tmp_path / f"{name}.xml"
    path.write_text(ROOM.format(name=name, extra=extra))
    (tmp_path / "mission.yaml").unlink(missing_ok=True)
    return path


@pytest.fixture
def quiet(tmp_path):
    """Settings of this test alone (the session's are shared): no flight record, a fresh route cache."""
    from vlmppi.config import Settings

    s = Settings()
    s.record.enabled = False
    s.planning.routes.cache_dir = tmp_path / "routes"
    return s


def routes_of(settings, scene):
    esdf = world_for(scene, settings)
    return esdf, {
        r.key: r for r in mode_routes(settings.planning, settings.modes, esdf, scene.mission, 0.16, list(KEYS))
    }


def lateral(points, mission):
    return (points - mission.start) @ mission.n_lat


def test_routes_around_an_obstacle_on_the_axis(quiet, tmp_path):
    """The hugs take their side; of the two equal sides the others keep right (the tie rule); every route
    keeps the mode's margin and its cost-to-go falls all along it (a navigation function: no stall)."""
    scene = load_scene(str(room(tmp_path, "pillar", PILLAR)), quiet.world.scenes_dir, start="0,0,1", goal="8,0,1")
    esdf, routes = routes_of(quiet, scene)
    at_pillar = lambda r: lateral(r.points[np.argmin(np.abs(r.points[:, 0] - 4.0))][None], scene.mission)[0]  # noqa: E731
    assert at_pillar(routes["left_hug"]) > 0.6 and at_pillar(routes["right_hug"]) < -0.6
    for k in ("shortest", "safe_center", "high_fly", "aggressive"):
        assert at_pillar(routes[k]) < -0.6, k  # keep right: the tie rule
    for k, r in routes.items():
        assert r.exists and not r.fallback, (k, r.reason)
        gap = esdf.query_planar_np(r.points.T) - 0.16
        assert gap.min() > 0.5 * r.margin_m, k
        v = RouteTables([r], esdf).value_np(0, r.points)
        # falls along the route (within the grid's interpolation) until the goal's own cells (0.15 m)
        assert np.all(np.diff(v[np.linalg.norm(r.points - scene.mission.goal, axis=1) > 0.2]) < 0.02), k
        assert abs(v[0] - r.cost) < 0.05 and v[-1] < 0.3
    assert routes["high_fly"].points[:, 2].max() > 2.2  # it climbs to its cruise altitude (2.35 m)


def test_route_tables_match_the_numpy_lookup(quiet, tmp_path):
    scene = load_scene(str(room(tmp_path, "pillar", PILLAR)), quiet.world.scenes_dir, start="0,0,1", goal="8,0,1")
    esdf, routes = routes_of(quiet, scene)
    rt = RouteTables([routes[k] for k in KEYS], esdf)
    rng = np.random.default_rng(0)
    p = np.stack([rng.uniform(-0.5, 8.5, (6, 40)), rng.uniform(-2, 2, (6, 40)), rng.uniform(0.3, 2.6, (6, 40))])
    i0, f, cell = esdf.locate(torch.tensor(p, dtype=torch.float32))
    V, F = rt.lookup(i0, f, cell, (6, 40))
    want = rt.values_np(np.moveaxis(p, 0, -1))
    assert np.allclose(V.numpy(), want, atol=2e-3)
    for k in range(6):  # e_lat bilinear; the slower channels are cell means, within half a cell of the lerp
        e = np.array([rt.frames_np(q)[k] for q in p[:, k].T])
        assert np.allclose(F[0, k].numpy(), e[:, 0], atol=2e-3)
        assert np.allclose(F[1, k].numpy(), e[:, 1], atol=0.15)  # a climbing route: 0.1 m cell x slope


def test_safe_center_passes_an_obstacle_centred_on_the_axis(quiet, tmp_path):
    """It used to hover in front of the pillar until the 60 s timeout on every seed; shortest passed left
    with one seed and right with another."""
    scene = load_scene(str(room(tmp_path, "pillar", PILLAR)), quiet.world.scenes_dir, start="0,0,1", goal="8,0,1")
    f = fly_mode(quiet, scene, KEYS.index("safe_center"), seed=0, record=False)
    assert f.summary["outcome"] == "goal" and f.summary["stalls"] == 0, f.summary
    assert f.summary["time_s"] < 20
    sides = [fly_mode(quiet, scene, 0, seed=s, record=False).summary["mean_lateral_offset_m"] for s in (0, 1)]
    assert all(x < -0.3 for x in sides), sides  # the same side on both seeds (right: the tie rule)


def test_left_hug_with_its_left_side_walled_off_arrives_and_says_why(quiet, tmp_path):
    scene = load_scene(str(room(tmp_path, "walled", LEFT_WALLED)), quiet.world.scenes_dir, start="0,0,1", goal="8,0,1")
    _, routes = routes_of(quiet, scene)
    r = routes["left_hug"]
    assert r.exists and r.fallback and "left side is blocked" in r.reason
    assert not routes["right_hug"].fallback
    f = fly_mode(quiet, scene, KEYS.index("left_hug"), seed=0, record=False)
    assert f.summary["outcome"] == "goal", f.summary
    assert "left side is blocked" in f.summary["route_fallback"]
    assert any(e["kind"] == "fallback" and e["mode"] == "left_hug" for e in f.result.events)
    # it keeps its character where the room allows: left of the axis before and after the partition
    p = np.array([s.p for s in f.result.track])
    e = lateral(p, scene.mission)
    assert e[p[:, 0] < 3.0].max() > 0.3 and e[p[:, 0] > 5.5].mean() > 0.2


def test_a_hug_crossing_to_the_other_side_through_one_opening_keeps_off_its_edges(quiet, tmp_path):
    """Generated room 9021: a partition whose one opening is on the right; left_hug's route passes it and
    crosses back left. With the side terms in its cost-to-go (J_nav) the field pulled the drone back left
    as soon as it was through, round the partition's end: seeds 0 and 1 touched it. The route carries
    the side; the field leads along it."""
    scene = generated_scene(quiet, tmp_path, 9021)
    for seed in (0, 1):
        f = fly_mode(quiet, scene, KEYS.index("left_hug"), seed=seed, record=False)
        assert f.summary["outcome"] == "goal", f.summary
        assert "left side is blocked" in f.summary["route_fallback"]


def test_a_fast_mode_through_a_window_keeps_room_for_its_tracking(quiet, tmp_path):
    """Generated room 8263: a partition whose one window is routed with 0.06 m to spare. aggressive's plans
    grazed the window frame (hull gap 0.001 m) at 1.4 m/s and the tracked flight touched it (seeds 2 and 3
    of five). The contact check's hull grows with the speed (planning.collision.speed_margin_s): the plans
    keep room to track, and every seed passes the window with a positive gap."""
    scene = generated_scene(quiet, tmp_path, 8263)
    for seed in (2, 3):
        f = fly_mode(quiet, scene, KEYS.index("aggressive"), seed=seed, record=False)
        assert f.summary["outcome"] == "goal" and f.summary["min_clearance_m"] > 0.0, f.summary


def test_aggressive_keeps_to_its_route_across_seeds(quiet, tmp_path):
    """Generated room 8434: aggressive's route goes round an ellipsoid that a fast climb clears; without
    its route term two seeds of five overflew it and three went round (RMSE 0.38-0.44 m). With it every
    seed takes the route's way (RMSE <= 0.25 m, the paper's repeatability)."""
    from vlmppi.runtime.metrics import intra_mode_rmse

    scene = generated_scene(quiet, tmp_path, 8434)
    tracks = []
    for seed in range(5):
        f = fly_mode(quiet, scene, KEYS.index("aggressive"), seed=seed, record=False)
        assert f.summary["outcome"] == "goal", f.summary
        tracks.append(np.array([s.p for s in f.result.track]))
    assert intra_mode_rmse(tracks) <= 0.25


def _csv(v):
    return ",".join(f"{x:.4f}" for x in v)


def generated_scene(settings, tmp_path, seed: int):
    """The generated room of ``seed`` (vlmppi scenes generate), written and loaded with its mission."""
    room_ = generate_room(seed)
    path = tmp_path / "room.xml"
    path.write_text(room_.xml)
    return load_scene(str(path), settings.world.scenes_dir, start=_csv(room_.start), goal=_csv(room_.goal))


def test_the_progress_watch_reports_a_stall_and_recovers(quiet, tmp_path):
    """A safe_center tuned to love clearance (w_clr at its maximum) hovers where the room is widest: the watch
    marks it stalled (telemetry, events, the selector's menu), it descends its cost-to-go, and arrives."""
    from vlmppi.planning.ensemble import MppiEnsemble
    from vlmppi.runtime.mission import MissionLoop
    from vlmppi.sim.vehicle import MujocoVehicle

    quiet.modes.safe_center.w_clr, quiet.modes.safe_center.d_max_m = 200.0, 3.0
    scene = load_scene(str(room(tmp_path, "pillar", PILLAR)), quiet.world.scenes_dir, start="0,0,1", goal="8,0,1")
    esdf = world_for(scene, quiet)
    loop = MissionLoop(
        settings=quiet,
        scene=scene,
        esdf=esdf,
        vehicle=MujocoVehicle(scene, quiet),
        planner=MppiEnsemble(quiet.planning, quiet.modes, esdf, scene.mission, 0.16),
        mode=KEYS.index("safe_center"),
    )
    seen_stalled = seen_recovering = False
    while loop.outcome is None:
        loop.tick()
        if loop.step_count % loop.pid_every == 0:
            tel = loop.telemetry(loop.vehicle.state())
            seen_stalled |= "safe_center" in tel.stalled
            seen_recovering |= tel.recovering == "safe_center"
            assert bool(loop.plan.stalled[1]) == ("safe_center" in tel.stalled)
    assert loop.outcome == "goal"
    kinds = [e["kind"] for e in loop.events if e["mode"] == "safe_center"]
    assert "stall" in kinds and "recovered" in kinds and seen_stalled and seen_recovering
    # the same events are in the console's one event list (source planner; the page's #events), a stall a warning
    listed = [
        (e.kind, e.level) for e in loop.event_log.since(0, 500) if e.source == "planner" and "safe_center" in e.text
    ]
    assert ("stall", "warning") in listed and ("recovered", "info") in listed


def test_generated_rooms_are_seeded_and_varied():
    a, b = generate_room(7), generate_room(7)
    assert a.xml == b.xml and a.start == b.start and a.goal == b.goal
    rooms = [generate_room(s) for s in range(40)]
    assert len({r.xml for r in rooms}) == 40
    assert all(4 <= len(r.features) <= 10 for r in rooms)
    kinds = " ".join(f for r in rooms for f in r.features)
    for k in ("axis", "shelf", "table", "overhang", "gap", "doorway", "window", "mesh", "sphere", "capsule"):
        assert k in kinds, k
    assert 0.3 < np.mean([r.axis_obstacle for r in rooms]) < 0.95


def vlmppi(*args, cwd=ROOT):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    return subprocess.run([sys.executable, "-m", "vlmppi.cli", *args], capture_output=True, text=True, env=env, cwd=cwd)


def test_scenes_generate_and_a_campaign_over_them(tmp_path):
    """The CLI end to end, small: two rooms, then two modes flown in the first (the 100-room campaign is a
    command, run by hand: README)."""
    out = vlmppi("scenes", "generate", "--count", "2", "--seed", "11", "--out", str(tmp_path / "rooms"), "--json")
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout.strip().splitlines()[-1])
    assert info["rooms"] == 2
    folder = tmp_path / "rooms" / "room_00011"
    mission = yaml.safe_load((folder / "mission.yaml").read_text())
    assert {"start", "goal", "route_exists", "route_length_m", "features", "axis_obstacle"} <= set(mission)
    assert (folder / "picture.png").stat().st_size > 1000
    (tmp_path / "one").mkdir()
    (folder).rename(tmp_path / "one" / "room_00011")
    out = vlmppi(
        "eval", "--suite", "modes", "--scenes", str(tmp_path / "one"), "--modes", "shortest,left_hug",
        "--trials", "1", "--workers", "1", "--out", str(tmp_path / "camp"), "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["flights"] == 2 and res["collisions"] == 0 and res["timeouts_unreported"] == 0
    if mission["route_exists"]:
        assert res["reached"] == 2
    report = (tmp_path / "camp" / "report.md").read_text()
    assert "| Shortest |" in report and "| Left Hug |" in report
    assert (tmp_path / "camp" / "contact_sheet.png").stat().st_size > 1000
    rows = json.loads((tmp_path / "camp" / "campaign.json").read_text())["modes"]
    assert [r["mode"] for r in rows] == ["shortest", "left_hug"]


@pytest.mark.parametrize(
    "args,needle",
    [
        (["scenes", "generate", "--count", "0"], "--count"),
        (["eval", "--suite", "modes", "--scenes", "/nonexistent/rooms"], "not a folder"),
        (["eval", "--suite", "language", "--scenes", "."], "--suite modes"),
        (["eval", "--suite", "modes", "--only", "axis_obstacle"], "--scenes"),
    ],
)
def test_bad_campaign_input_is_one_line_and_exit_2(args, needle):
    out = vlmppi(*args)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]


def test_the_selectors_menu_says_which_route_is_a_fallback():
    from vlmppi.grounding.prompt import selection_prompt

    text = selection_prompt("keep left", [0, 1, 3], notes={2: "route fallback: the left side is blocked"})
    line = next(x for x in text.splitlines() if x.startswith("2: "))
    assert "not available now" in line and "the left side is blocked" in line
    assert "blocked" not in next(x for x in text.splitlines() if x.startswith("3: "))

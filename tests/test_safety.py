"""The safety layer around the sim vehicle (it wraps every vehicle): the geofence's arithmetic, a ceiling the
planner plans under, a ceiling that refuses the climb of a planner that does not know it, a start outside the
fence that holds at its edge; and every action in the record."""

import numpy as np

from test_routes import ROOM
from vlmppi.runtime.flight import fly_mode, track_arrays, world_for
from vlmppi.runtime.records import read_record
from vlmppi.vehicle.safety import Geofence
from vlmppi.world import load_scene


def test_geofence_arithmetic():
    f = Geofence.from_bounds([-1.0, -2.0, 0.0], [9.0, 2.0, 3.0], margin_m=0.5, ceiling_m=2.0)
    assert np.allclose(f.hi, [8.5, 1.5, 2.0]) and f.lo[0] == -0.5 and f.lo[2] == -np.inf  # no floor to the fence
    assert f.contains([0.0, 0.0, 0.1]) and not f.contains([0.0, 0.0, 2.1])
    assert f.why_outside([0.0, 0.0, 2.5]) == "altitude 2.50 m is above the ceiling 2.00 m"
    assert f.why_outside([8.7, 0.0, 1.0]) == "x = 8.70 m is beyond the fence at 8.50 m"
    # 0.5 m below the ceiling with a 0.5 s lookahead: at most 1 m/s up (it arrives as the lookahead ends)
    v, why = f.limit_velocity([0.0, 0.0, 1.5], [0.3, 0.0, 2.0], 0.5)
    assert np.allclose(v, [0.3, 0.0, 1.0]) and why == "climb refused at the ceiling 2.00 m"
    v, why = f.limit_velocity([0.0, 0.0, 1.5], [0.3, 0.0, -2.0], 0.5)  # down is never refused
    assert np.allclose(v, [0.3, 0.0, -2.0]) and why == ""
    v, why = f.limit_velocity([8.5, 1.0, 1.0], [1.0, 1.0, 0.0], 0.5)  # at the x fence: x stops, y to its own edge
    assert np.allclose(v, [0.0, 1.0, 0.0]) and "+x refused" in why
    assert f.as_dict()["lo"][2] is None  # JSON has no infinity
    thin = Geofence.from_bounds([0, 0, 0], [1, 8, 3], margin_m=0.6)  # 1 m wide: x is not fenced
    assert thin.lo[0] == -np.inf and thin.hi[0] == np.inf and thin.hi[1] == 7.4


def test_the_planner_plans_under_the_ceiling_and_says_why_high_fly_stays_low(settings, apartment, tmp_path):
    """The geofence is folded into the planner's map (world_for, Esdf.within_fence): high_fly (cruise 2.35 m)
    under a 1.4 m ceiling routes and flies below it over the boxes, on every seed, without the safety layer
    having to cut a climb; the route says why the mode cannot keep its altitude."""
    s = settings.model_copy(deep=True)
    s.safety.ceiling_m = 1.4
    esdf = world_for(apartment, s)
    assert esdf.unfenced is not None and esdf.distance_at([2.0, 0.0, 1.45]) < s.vehicle.radius_m  # past the fence
    assert esdf.obstacles.distance_at([2.0, 0.0, 1.45]) > 0.3  # free of obstacles there
    assert bool(np.all(esdf.grid <= esdf.obstacles.grid))
    for seed in range(3):
        f = fly_mode(s, apartment, 4, seed=seed, esdf=esdf, record=tmp_path / f"under-{seed}.mcap")
        _, p, _, _ = track_arrays(f.result)
        assert f.summary["reached_goal"] and not f.summary["collided"], f.summary
        assert p[:, 2].max() < 1.4, (seed, p[:, 2].max())
        assert f.summary["min_clearance_m"] > 0.05  # the boxes' clearance: the fence is no obstacle to the metric
        assert "the room and the geofence keep the route below" in f.summary["route_fallback"]
        assert "/safety" not in read_record(f.record).messages  # nothing to refuse


EMPTY = ROOM.format(name="empty", extra="")  # walls, floor and ceiling only


def test_a_ceiling_refuses_the_climb_and_the_flight_goes_on_below_it(settings, tmp_path):
    """A planner that does not know the fence (planned on the map without it: an operator's own planner, a
    fence set after the plan): the safety layer refuses every climb past the ceiling. In an empty room, so
    that flying lower than planned hits nothing (over furniture it would: that is why the planner's map
    folds the fence in, the test above)."""
    (tmp_path / "empty.xml").write_text(EMPTY)
    room = load_scene(str(tmp_path / "empty.xml"), settings.world.scenes_dir, start="0,0,1", goal="8,0,1")
    s = settings.model_copy(deep=True)
    unfenced = world_for(room, s)
    s.safety.ceiling_m = 1.4  # high_fly cruises at 2.35 m: every climb above 1.4 m is refused
    f = fly_mode(s, room, 4, seed=0, esdf=unfenced, record=tmp_path / "ceiling.mcap")
    _, p, _, _ = track_arrays(f.result)
    assert f.summary["reached_goal"] and not f.summary["collided"], f.summary
    assert p[:, 2].max() < 1.4 + 0.1  # the velocity is cut to arrive at the fence, not past it
    rec = read_record(f.record)
    events = [m for _, m in rec.messages["/safety"]]
    assert events and all((e["action"], e["cause"]) == ("refuse", "geofence") for e in events)  # refused, no hold
    assert events[0]["reason"] == "climb refused at the ceiling 1.40 m"
    logged = [m.message for _, m in rec.messages["/log"]]
    assert any("safety refuse (geofence): climb refused" in x for x in logged)
    tel = [m for _, m in rec.messages["/telemetry"]]
    assert tel[-1]["safety"]["geofence"]["hi"][2] == 1.4 and tel[-1]["vehicle"]["kind"] == "sim"


def test_a_start_outside_the_fence_holds_at_its_edge_then_flies_on(settings, tmp_path):
    s = settings.model_copy(deep=True)
    s.safety.ceiling_m = 1.3
    scene = load_scene("apartment", s.world.scenes_dir, start="0,0,1.6", goal="8,0,1")
    f = fly_mode(s, scene, 0, seed=0, record=tmp_path / "outside.mcap")
    t, p, _, _ = track_arrays(f.result)
    assert f.summary["reached_goal"] and not f.summary["collided"], f.summary
    assert p[t > 2.0, 2].max() < 1.3 + 0.1  # back under the ceiling, and kept there
    rec = read_record(f.record)
    actions = [(m["action"], m["cause"]) for _, m in rec.messages["/safety"]]
    assert actions[0] == ("hold", "geofence") and ("resume", "safety") in actions
    first = rec.messages["/safety"][0][1]
    assert (
        "altitude 1.60 m is above the ceiling 1.30 m" in first["reason"]
        and "holding at (0.00, 0.00, 1.30)" in first["reason"]
    )
    held = [m for _, m in rec.messages["/telemetry"] if m["flight_state"] == "holding"]
    assert held and held[0]["hold_reason"].startswith("safety: outside the geofence")

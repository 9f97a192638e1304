"""Safe land: from a hold above the floor and above an obstacle the drone lands on free floor, with no
contact but the touchdown and no faster than 0.5 m/s down; with no free floor it refuses and holds."""

import numpy as np
import pytest

from test_routes import ROOM
from vlmppi.config import Settings
from vlmppi.planning.ensemble import MppiEnsemble
from vlmppi.runtime.flight import world_for
from vlmppi.runtime.mission import MissionLoop
from vlmppi.sim.vehicle import MujocoVehicle
from vlmppi.world import load_scene


def loop_at(scene_name: str, start: str, goal: str = "8,0,1") -> MissionLoop:
    s = Settings()
    s.record.enabled = False
    scene = load_scene(scene_name, s.world.scenes_dir, start=start, goal=goal)
    esdf = world_for(scene, s)
    return MissionLoop(
        settings=s,
        scene=scene,
        esdf=esdf,
        vehicle=MujocoVehicle(scene, s),
        planner=MppiEnsemble(s.planning, s.modes, esdf, scene.mission, s.vehicle.radius_m),
        mode=0,
    )


def hold_then(loop: MissionLoop, seconds: float = 2.0) -> None:
    for _ in range(5):
        loop.tick()
    loop.hold(loop.vehicle.state(), "test hold", kind="operator")
    t_end = loop.vehicle.state().t + seconds
    while loop.vehicle.state().t < t_end:
        loop.tick()


@pytest.mark.parametrize(
    "start,moves",
    [
        ("1.5,0,1.0", False),  # above the floor
        ("2.8,-0.4,2.0", True),  # above the moving boxes (their top at 1.5 m): it moves off them first
    ],
)
def test_land_from_a_hold_onto_free_floor(start, moves):
    loop = loop_at("apartment", start)
    hold_then(loop)
    held = loop.vehicle.state().p.copy()
    t0 = loop.vehicle.state().t
    assert loop.land(loop.vehicle.state()) is None
    assert loop.flight_state == "landing"
    while loop.outcome is None and loop.vehicle.state().t < t0 + 30:
        loop.tick()
    assert loop.outcome == "landed", (loop.outcome, loop.vehicle.contact_geom)
    assert not loop.vehicle.collided() and loop.vehicle.contact_geom is None
    tr = np.array([[s.t, *s.p, *s.v] for s in loop.track if s.t >= t0])
    assert (-tr[:, 6]).max() <= 0.5  # never faster than 0.5 m/s down
    final = loop.vehicle.state()
    assert final.p[2] < 0.06 and np.linalg.norm(final.v) < 0.05  # at rest on the floor (centre 2.5 cm up)
    assert loop.vehicle.touched_down
    moved = np.hypot(*(final.p[:2] - held[:2]))
    assert (moved > 0.3) == moves, moved
    if moves:  # the spot it landed on is free floor beside the boxes (x 2.45..3.15, y -1.0..0.2)
        x, y = final.p[:2]
        assert not (2.45 - 0.16 < x < 3.15 + 0.16 and -1.0 - 0.16 < y < 0.2 + 0.16)


COVERED = ROOM.format(name="covered", extra='<geom name="slab" type="box" size="5 2.5 0.025" pos="4 0 0.6"/>')


def test_land_refuses_without_free_floor_and_holds(tmp_path):
    """A slab over the whole floor (a platform at 0.6 m under which the floor cannot be reached): no free
    floor, so the landing is refused with the reason and the drone keeps holding."""
    (tmp_path / "covered.xml").write_text(COVERED)
    loop = loop_at(str(tmp_path / "covered.xml"), "0,0,1.2", "8,0,1.2")
    hold_then(loop, 0.5)
    why = loop.land(loop.vehicle.state())
    assert why and "no free floor" in why
    assert loop.flight_state == "holding" and loop.hold_reason.startswith("land refused")
    for _ in range(100):
        loop.tick()
    assert loop.outcome is None and not loop.vehicle.collided()

"""The real Betaflight 4.6 firmware (SITL build) flying MuJoCo's quadrotor: real processes, real UDP/TCP.

Nothing here depends on wall-clock speed: physics and firmware run in lockstep in simulated time, and every
wait is for a state (armed, a height, a flag) with a deadline in simulated time. The firmware is built by
`make setup` (with the lockstep patch); without it these tests skip, except in CI (VLMPPI_REQUIRE_SITL=1),
where they fail.
"""

import json
import os
import signal
import socket
import time

import numpy as np
import pytest

from vlmppi.config import Settings
from vlmppi.vehicle.betaflight import fc, msp
from vlmppi.vehicle.betaflight.firmware import FirmwareUnavailable, find_binary
from vlmppi.world.scene import load_scene

try:
    find_binary()
    HAVE_SITL = True
except FirmwareUnavailable as e:
    HAVE_SITL = False
    WHY = str(e)

if not HAVE_SITL:
    if os.environ.get("VLMPPI_REQUIRE_SITL"):
        raise RuntimeError(f"VLMPPI_REQUIRE_SITL is set but {WHY}")
    pytest.skip(WHY, allow_module_level=True)

ROOM = """<mujoco model="sitl_room">
  <worldbody>
    <geom name="floor" type="plane" size="6 6 0.1" rgba="0.8 0.8 0.8 1"/>
    <geom name="wall_left" type="box" size="4 0.05 1.5" pos="1.5 2.0 1.5"/>
    <geom name="wall_right" type="box" size="4 0.05 1.5" pos="1.5 -2.0 1.5"/>
    <geom name="crate" type="box" size="0.3 0.3 0.4" pos="1.5 -1.2 0.4"/>
  </worldbody>
</mujoco>"""


@pytest.fixture
def settings(tmp_path):
    s = Settings()
    s.world.cache_dir = tmp_path / "esdf"
    s.record.dir = tmp_path / "runs"
    s.planning.threads = 1
    s.mission.timeout_s = 40.0
    return s


@pytest.fixture
def room(tmp_path, settings):
    path = tmp_path / "room.xml"
    path.write_text(ROOM)
    return load_scene(str(path), settings.world.scenes_dir, start="0,0,1.0", goal="2.5,0,1.0")


def test_arm_and_a_short_flight_through_the_firmware(settings, room):
    """Arm once the flags clear, take off, fly 1.5 m forward and 0.6 m left by body-velocity commands (the
    PID's interface), hold, land, disarm: the firmware flies every metre of it. On the left leg the companion
    stalls 0.15 s of wall time before every step (a planner on a loaded machine): in lockstep that only slows
    the simulation, so the height holds as on the forward leg and simulated time is exactly what was asked."""
    from vlmppi.sim.betaflight_sitl import BetaflightSitlVehicle

    v = BetaflightSitlVehicle(room, settings)
    try:
        st = v.status()
        assert st.firmware == "Betaflight 4.6.0 (SITL)" and not st.armed and st.link_ok and "on_ground" in st.flags
        v.arm()
        assert v.status().armed and "ANGLE" in v.status().autopilot_mode
        v.takeoff(1.0)  # in lockstep it returns once the drone holds at 1 m
        z0 = v.state().p[2]
        assert abs(z0 - 1.0) < 0.06 and "on_ground" not in v.status().flags
        v.restart_clock()
        z_fwd, z_left = [], []
        for _ in range(60):  # 3 s of 0.5 m/s forward
            v.command(np.array([0.5, 0.0, 0.0]), 0.0)
            v.advance(0.05)
            z_fwd.append(v.state().p[2])
        wall0 = time.monotonic()
        for _ in range(40):  # 2 s of 0.3 m/s to the left, the companion slow
            time.sleep(0.15)
            v.command(np.array([0.0, 0.3, 0.0]), 0.0)
            v.advance(0.05)
            z_left.append(v.state().p[2])
        assert time.monotonic() - wall0 > 40 * 0.15
        assert v.now() == pytest.approx(5.0, abs=0.021)  # one outer-loop step at most past what was asked
        v.hold()
        v.pause(1.0)
        p = v.state().p
        assert p[0] > 1.2 and p[1] > 0.4, p  # it went forward, then left (our frame: y is left)
        # velocity commands only (no altitude feedback): the hover estimate alone keeps the height
        assert max(abs(z - z0) for z in z_fwd) < 0.12, (min(z_fwd), max(z_fwd))
        assert max(abs(z - z0) for z in z_left) < 0.12, (min(z_left), max(z_left))
        assert not v.collided()
        figures = v.sim_figures()
        assert figures["sitl_clock"] == "lockstep"
        assert figures["fdm_unanswered"] <= figures["sitl_boots"]  # at most each boot's very first packet
        v.land()
        assert not v.status().armed and v.state().p[2] < 0.1
    finally:
        v.close()
    assert v.rig.sitl is None and v.rig.bridge is None


def test_short_mission_flown_by_the_firmware(settings, room, capsys):
    """`vlmppi fly --vehicle betaflight-sitl`: arm, take off, the planner and the PID fly the mission in the
    test room (past a crate on the right), the SITL flying; land. The JSON and the record name the vehicle
    and the firmware."""
    from vlmppi.cli import main
    from vlmppi.runtime.records import read_record

    settings_env = {
        "VLMPPI_WORLD__CACHE_DIR": str(settings.world.cache_dir),
        "VLMPPI_RECORD__DIR": str(settings.record.dir),
    }
    old = {k: os.environ.get(k) for k in settings_env}
    os.environ.update(settings_env)
    try:
        rc = main(
            [
                "fly",
                "--vehicle",
                "betaflight-sitl",
                "--scene",
                str(room.path),
                "--start",
                "0,0,1.0",
                "--goal",
                "2.5,0,1.0",
                "--mode",
                "shortest",
                "--timeout",
                "40",
                "--json",
            ]
        )
    finally:
        for k, x in old.items():
            os.environ.pop(k) if x is None else os.environ.__setitem__(k, x)
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["outcome"] == "goal" and not s["collided"], s
    assert s["vehicle"] == "betaflight-sitl" and s["firmware"] == "Betaflight 4.6.0 (SITL)"
    assert s["sitl_clock"] == "lockstep" and s["sitl_boots"] >= 1 and s["real_time_factor"] > 0
    assert abs(s["mean_altitude_m"] - 1.0) < 0.15
    meta = read_record(s["record"], topics={"/telemetry"}).metadata["vlmppi.flight"]
    assert meta["vehicle"] == "betaflight-sitl" and meta["firmware"].startswith("Betaflight 4.6")


def test_boot_stall_is_detected_and_recovered(settings, room):
    """A boot that stalls (here: the first SITL process frozen with SIGSTOP, a real stall) is detected,
    killed and the SITL started again until a boot is healthy (the second, or a later one should a boot stall
    by itself), which arms."""
    from vlmppi.sim.betaflight_sitl import BetaflightSitlVehicle

    settings.betaflight.sitl_boot_timeout_s = 3.0

    def freeze_first(attempt, proc):
        if attempt == 1:
            os.kill(proc.pid, signal.SIGSTOP)

    v = BetaflightSitlVehicle(room, settings, on_launch=freeze_first)
    try:
        assert v.rig.boot_attempts >= 2 and len(v.rig.boot_log) == v.rig.boot_attempts
        assert "stalled" in v.rig.boot_log[0] and "healthy" in v.rig.boot_log[-1]
        st = v.status()
        assert st.kind == "betaflight-sitl" and st.link_ok and not st.armed
        v.arm()
        assert v.status().armed and v.status().autopilot_mode == "ANGLE"
    finally:
        v.close()
    assert v.rig.sitl is None  # the firmware process is gone


def test_msp_link_loss_triggers_the_fc_failsafe(settings, room):
    """The companion's MSP link (and so its RC stream) drops mid-air: the FC holds the sticks
    failsafe_delay_s, then AUTO-LAND (level, a slow descent) and disarms on its own; the vehicle reports the
    link lost. An observer on the FC's MSP port watches, while simulated time goes on."""
    from vlmppi.sim.betaflight_sitl import MSP_PORT, BetaflightSitlVehicle

    settings.betaflight.failsafe_landing_time_s = 10
    v = BetaflightSitlVehicle(room, settings)
    try:
        v.arm()
        v.takeoff(1.2)
        v.pause(0.5)
        z0 = v.state().p[2]
        v.client.close()  # the cable is pulled: no RC, no MSP
        v.pause(0.1)
        st = v.status()
        assert not st.link_ok and "MSP_LINK_LOST" in st.flags
        probe = msp.MspClient.connect(f"tcp:127.0.0.1:{MSP_PORT}")
        seen: list[fc.FcStatus] = []
        probe.listen(msp.MSP_STATUS_EX, lambda f: seen.append(fc.decode_status_ex(f.payload)))
        try:
            box_ids = v.box_ids  # the same FC: the ids it gave the companion
            seen_failsafe, upright, z_min, disarmed_at = False, True, z0, None
            t_lost = v.clock()
            while v.clock() - t_lost < 20.0:
                probe.send(msp.MSP_STATUS_EX)
                v.pause(0.1)
                o = v.odometry.latest()
                z_min = min(z_min, o.p[2])
                upright &= o.R[2, 2] > np.cos(np.radians(35))  # ANGLE mode keeps it level
                if seen:
                    flags = seen[-1].flags()
                    seen_failsafe |= "FAILSAFE" in flags or "RXLOSS" in flags
                    if fc.BOX_ARM not in seen[-1].active_boxes(box_ids) and o.p[2] < 0.1:
                        disarmed_at = v.clock() - t_lost
                        break
            assert seen_failsafe, [s.flags() for s in seen[-3:]]
            assert disarmed_at is not None, "the FC did not land and disarm"
            assert disarmed_at > settings.betaflight.failsafe_delay_s  # stage 1 first: the sticks held
            assert z_min < z0 - 0.9 and upright
        finally:
            probe.close()
    finally:
        v.close()


@pytest.mark.slow
def test_apartment_left_hug_through_the_firmware(settings, capsys):
    """The issue's done-when: `vlmppi fly --vehicle betaflight-sitl --scene apartment --mode left_hug --json`."""
    from vlmppi.cli import main

    os.environ["VLMPPI_RECORD__DIR"] = str(settings.record.dir)
    try:
        assert (
            main(["fly", "--vehicle", "betaflight-sitl", "--scene", "apartment", "--mode", "left_hug", "--json"]) == 0
        )
    finally:
        os.environ.pop("VLMPPI_RECORD__DIR")
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["outcome"] == "goal" and not s["collided"], s
    assert s["mean_lateral_offset_m"] > 0.3  # keeps left of the axis
    assert s["vehicle"] == "betaflight-sitl" and s["firmware"] == "Betaflight 4.6.0 (SITL)"


@pytest.mark.slow  # real time (the console's clock): ~50 s, and a loaded machine only slows it
def test_serve_betaflight_sitl_arm_takeoff_mission_land_and_emergency_stop(tmp_path, room):
    """`vlmppi serve --vehicle betaflight-sitl`: the console's vehicle panel on the firmware, in real time
    (the SITL paced by its own thread): the vehicle and the FC's flags in telemetry, Arm, a guarded Take off,
    a mission from where the drone is, Land (the drone comes down and disarms), a guarded emergency stop."""
    import httpx

    from console_server import ConsoleServer

    env = {
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "VLMPPI_PLANNING__THREADS": "1",
        "VLMPPI_WORLD__CACHE_DIR": str(tmp_path / "esdf"),
        "VLMPPI_RECORD__DIR": str(tmp_path / "runs"),
    }
    args = ("--vehicle", "betaflight-sitl", "--scene", str(room.path), "--start", "0,0,1.0", "--goal", "2.5,0,1.0")
    with ConsoleServer(*args, env=env) as server:
        post = lambda path, body=None: httpx.post(server.url + path, json=body, timeout=60)  # noqa: E731
        assert httpx.get(server.url + "/api/health", timeout=5).json()["vehicle"] == "betaflight-sitl"
        s = server.wait_for(lambda s: s["vehicle"]["link_ok"], 30, "the MSP link")
        v = s["vehicle"]
        assert v["kind"] == "betaflight-sitl" and not v["armed"] and v["firmware"] == "Betaflight 4.6.0 (SITL)"
        assert "on_ground" in v["flags"]
        r = post("/api/mission/start", {})
        assert r.status_code == 409 and "disarmed" in r.json()["detail"]
        r = post("/api/vehicle/emergency-stop", {})
        assert r.status_code == 422 and "falls" in r.json()["detail"]
        r = post("/api/vehicle/arm")
        assert r.status_code == 200, r.text
        server.wait_for(lambda s: s["vehicle"]["armed"] and "ANGLE" in s["vehicle"]["autopilot_mode"], 20, "armed")
        assert post("/api/vehicle/takeoff", {}).status_code == 422  # not confirmed
        r = post("/api/vehicle/takeoff", {"confirm": True})
        assert r.status_code == 200, r.text
        server.wait_for(lambda s: "on_ground" not in s["vehicle"]["flags"] and s["position"][2] > 0.9, 60, "the climb")
        r = post("/api/mission/start", {})
        assert r.status_code == 200, r.text
        server.wait_for(lambda s: s["flight_state"] == "flying" and s["position"][0] > 0.5, 90, "under way")
        r = post("/api/mission/land", {})
        assert r.status_code == 200, r.text
        s = server.wait_for(lambda s: not s["vehicle"]["armed"], 90, "landed and disarmed")
        assert s["position"][2] < 0.15


def test_a_taken_msp_port_is_a_clear_error_not_a_boot_loop(settings, room):
    """Another process on TCP 5761 (a SITL left behind, someone else's): refused at once, with what to do."""
    from vlmppi.sim.betaflight_sitl import MSP_PORT, BetaflightSitlVehicle, SitlError

    squatter = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    squatter.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    squatter.bind(("127.0.0.1", MSP_PORT))
    squatter.listen(1)
    try:
        with pytest.raises(SitlError, match=f"TCP {MSP_PORT} is taken"):
            BetaflightSitlVehicle(room, settings)
    finally:
        squatter.close()

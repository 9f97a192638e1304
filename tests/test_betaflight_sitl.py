"""The real Betaflight 4.6 firmware (SITL build) flying MuJoCo's quadrotor: real processes, real UDP/TCP.

Nothing here depends on wall-clock speed: every wait is for a state (armed, a height, a flag), with
generous deadlines; the SITL runs in real time whatever the machine's load (that is what it is built
to survive). The firmware is built by `make setup`; without it these tests skip, except in CI
(VLMPPI_REQUIRE_SITL=1), where they fail.
"""

import os
import signal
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
    """Arm once the flags clear, take off, fly 1 m forward and 0.5 m left by body-velocity commands (the
    PID's interface), hold, land, disarm: the firmware flies every metre of it."""
    from vlmppi.vehicle.betaflight.sitl import BetaflightSitlVehicle

    v = BetaflightSitlVehicle(room, settings)
    try:
        st = v.status()
        assert st.firmware == "Betaflight 4.6.0 (SITL)" and not st.armed and st.link_ok
        v.arm()
        assert v.status().armed and "ANGLE" in v.status().autopilot_mode
        v.takeoff(1.0)
        v.start_mission()
        z = []
        for _ in range(60):  # ~3 s of 0.5 m/s forward
            v.command(np.array([0.5, 0.0, 0.0]), 0.0)
            v.advance(0.05)
            z.append(v.state().p[2])
        for _ in range(40):  # ~2 s of 0.3 m/s to the left
            v.command(np.array([0.0, 0.3, 0.0]), 0.0)
            v.advance(0.05)
            z.append(v.state().p[2])
        v.hold()
        time.sleep(1.0)
        p = v.state().p
        assert p[0] > 0.8 and p[1] > 0.25, p  # it went forward, then left (our frame: y is left)
        assert min(z) > 0.4  # it stayed in the air (velocity commands only: no altitude feedback here)
        assert not v.collided()
        v.land()
        assert not v.status().armed and v.state().p[2] < 0.1
    finally:
        v.close()


@pytest.mark.slow
def test_short_mission_flown_by_the_firmware(settings, room):
    """Arm, take off to the start, fly the mission with the planner and the PID, the SITL flying; land."""
    from vlmppi.runtime.flight import fly_mode
    from vlmppi.runtime.records import read_record

    flight = fly_mode(settings, room, 0, vehicle_kind="betaflight-sitl")
    s = flight.summary
    assert s["outcome"] == "goal", s
    assert not s["collided"]
    assert s["vehicle"] == "betaflight-sitl"
    assert s["firmware"].startswith("Betaflight 4.6.0") and "SITL" in s["firmware"]
    assert s["sitl_boots"] >= 1
    meta = read_record(flight.record, topics={"/telemetry"}).metadata["vlmppi.flight"]
    assert meta["vehicle"] == "betaflight-sitl" and meta["firmware"].startswith("Betaflight 4.6")


def test_boot_stall_is_detected_and_recovered(settings, room):
    """A boot that stalls (here: the first SITL process frozen with SIGSTOP, a real stall) is detected,
    killed and the SITL started again; the second boot is healthy and arms."""
    from vlmppi.vehicle.betaflight.sitl import BetaflightSitlVehicle

    settings.betaflight.sitl_boot_timeout_s = 3.0

    def freeze_first(attempt, proc):
        if attempt == 1:
            os.kill(proc.pid, signal.SIGSTOP)

    v = BetaflightSitlVehicle(room, settings, on_launch=freeze_first)
    try:
        assert v.rig.boot_attempts == 2
        assert "stalled" in v.rig.boot_log[0] and "healthy" in v.rig.boot_log[1]
        st = v.status()
        assert st.kind == "betaflight-sitl" and st.link_ok and not st.armed
        v.arm()
        assert v.status().armed and v.status().autopilot_mode == "ANGLE"
    finally:
        v.close()
    assert v.rig.sitl is None  # the firmware process is gone


@pytest.mark.slow
def test_msp_link_loss_triggers_the_fc_failsafe(settings, room):
    """The companion's MSP link (and so its RC stream) drops mid-air: the FC holds the sticks
    failsafe_delay_s, then AUTO-LAND (level, altitude-controlled descent) and disarms on its own."""
    from vlmppi.vehicle.betaflight.sitl import MSP_PORT, BetaflightSitlVehicle

    settings.betaflight.failsafe_landing_time_s = 12
    v = BetaflightSitlVehicle(room, settings)
    try:
        v.arm()
        v.takeoff(1.2)
        time.sleep(1.0)
        z0 = v.state().p[2]
        v.client.close()  # the cable is pulled: no RC, no MSP
        deadline = time.monotonic() + 3.0
        while v.status().link_ok and time.monotonic() < deadline:
            time.sleep(0.05)
        st = v.status()
        assert not st.link_ok and "MSP_LINK_LOST" in st.flags
        # an observer on the FC's MSP port sees the failsafe and the landing
        probe = msp.MspClient.connect(f"tcp:127.0.0.1:{MSP_PORT}")
        try:
            box_ids = fc.read_box_ids(probe)
            seen_failsafe, min_tilt_ok, z_min = False, True, z0
            deadline = time.monotonic() + 25.0
            while time.monotonic() < deadline:
                status = fc.decode_status_ex(probe.request(msp.MSP_STATUS_EX))
                o = v.odometry.latest()
                z_min = min(z_min, o.p[2])
                min_tilt_ok &= o.R[2, 2] > np.cos(np.radians(35))  # stays upright (ANGLE mode levels it)
                seen_failsafe |= "FAILSAFE" in status.flags() or "RXLOSS" in status.flags()
                if fc.BOX_ARM not in status.active_boxes(box_ids) and o.p[2] < 0.1:
                    break
                time.sleep(0.1)
            assert seen_failsafe
            assert fc.BOX_ARM not in status.active_boxes(box_ids), "the FC did not disarm"
            assert o.p[2] < 0.1 and z_min < z0 - 0.9, "it did not come down"
            assert min_tilt_ok
        finally:
            probe.close()
    finally:
        v.close()


@pytest.mark.slow
def test_apartment_left_hug_through_the_firmware(settings):
    """The issue's done-when: the apartment mission in left_hug, the firmware flying."""
    from vlmppi.modes import resolve_mode
    from vlmppi.runtime.flight import fly_mode

    scene = load_scene("apartment", settings.world.scenes_dir)
    s = fly_mode(settings, scene, resolve_mode("left_hug").index, vehicle_kind="betaflight-sitl").summary
    assert s["outcome"] == "goal" and not s["collided"], s
    assert s["mean_lateral_offset_m"] > 0.3  # keeps left of the axis

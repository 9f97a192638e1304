"""The sim-vehicle speaks MAVLink as PX4 does: checked with MAVSDK (an independent client, its C++ core in
process), then our MavlinkVehicle against it (arming, take-off, frames, an autopilot that refuses offboard)."""

import math
import time

import numpy as np
import pytest

from sim_vehicle import SimVehicle, until


def test_mavsdk_conformance_connect_telemetry_arm_offboard_velocity_body_land():
    mavsdk = pytest.importorskip("mavsdk")
    from mavsdk.plugins.action import Action
    from mavsdk.plugins.offboard import Offboard, OffboardError, VelocityBodyYawspeed
    from mavsdk.plugins.telemetry import FlightMode, LandedState, Telemetry

    with SimVehicle() as sv:
        md = mavsdk.Mavsdk(mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION))
        md.add_any_connection(f"udpin://127.0.0.1:{sv.udp_port}")
        system = md.first_autopilot(60.0)
        assert system is not None, "MAVSDK found no autopilot"
        tel, act, off = Telemetry(system), Action(system), Offboard(system)
        # telemetry: on the floor, disarmed, in Hold, a full 4S battery
        until(lambda: tel.landed_state() == LandedState.ON_GROUND, 20, "landed state")
        assert not tel.armed() and tel.flight_mode() == FlightMode.HOLD
        pv = tel.position_velocity_ned()
        assert (
            abs(pv.position.down_m + 0.025) < 0.02 and abs(pv.position.north_m) < 0.05
        )  # the frame rests on the floor
        bat = until(lambda: tel.battery() if tel.battery().voltage_v > 0 else None, 10, "battery")
        assert 16.0 < bat.voltage_v < 16.9 and bat.remaining_percent > 95  # 4 cells at ~4.2 V

        with pytest.raises(OffboardError):  # MAVSDK itself refuses offboard before any setpoint
            off.start()
        act.arm()
        until(tel.armed, 10, "armed")
        # climb in offboard velocity-body: down is negative z of FRD
        off.set_velocity_body(VelocityBodyYawspeed(0.0, 0.0, -0.8, 0.0))
        off.start()
        until(lambda: tel.flight_mode() == FlightMode.OFFBOARD, 10, "offboard mode")
        until(lambda: tel.position_velocity_ned().position.down_m < -0.9, 15, "climbing above 0.9 m")
        assert tel.in_air()
        # forward = north at yaw 0 = our +x; right = east = our -y (the sim-vehicle reports our frame)
        off.set_velocity_body(VelocityBodyYawspeed(0.6, 0.0, 0.0, 0.0))
        s = until(lambda: (s := sv.status())["position"][0] > 0.8 and s, 15, "flying forward")
        assert abs(s["position"][1]) < 0.15
        off.set_velocity_body(VelocityBodyYawspeed(0.0, 0.6, 0.0, 0.0))
        s = until(lambda: (s := sv.status())["position"][1] < -0.6 and s, 15, "flying right")
        # a positive (clockwise, FRD) yaw rate turns our heading negative
        yaw0 = sv.status()["yaw"]
        off.set_velocity_body(VelocityBodyYawspeed(0.0, 0.0, 0.0, 30.0))
        until(lambda: sv.status()["yaw"] < yaw0 - math.radians(20), 15, "yawing clockwise")
        off.set_velocity_body(VelocityBodyYawspeed(0.0, 0.0, 0.0, 0.0))
        att = tel.attitude_euler()
        assert abs(math.radians(att.yaw_deg) + sv.status()["yaw"]) < 0.2  # NED yaw = minus ours
        act.land()
        until(lambda: tel.flight_mode() == FlightMode.LAND, 10, "land mode")
        until(lambda: not tel.armed(), 40, "disarmed after the touchdown")
        assert tel.landed_state() == LandedState.ON_GROUND
        s = sv.status()
        assert s["crashes"] == [] and s["position"][2] < 0.05 and not s["armed"]
        md.destroy()


def test_mavlink_vehicle_state_arming_takeoff_and_refusals(settings):
    from vlmppi.vehicle.base import VehicleError
    from vlmppi.vehicle.mavlink import MavlinkVehicle

    with SimVehicle(camera=True) as sv:
        v = MavlinkVehicle(sv.connect, settings.mavlink).connect(timeout_s=60)
        try:
            st = v.state()
            truth = np.array(sv.status()["position"])
            assert np.linalg.norm(st.p - truth) < 0.02  # NED on the wire, ours inside: the same point
            s = v.status()
            assert s.kind == "mavlink" and not s.armed and s.autopilot_mode == "AUTO.LOITER"
            assert s.link_ok and s.message_rate_hz > 20 and s.odometry_age_s < 0.3
            assert s.firmware.startswith("PX4 v1.15") and 16.0 < s.battery_v < 16.9 and s.battery_pct > 95
            with pytest.raises(VehicleError, match="arm first"):
                v.takeoff(1.0)
            v.arm()
            v.takeoff(1.2)
            until(lambda: v.takeoff_reached(1.2), 40, "take-off to 1.2 m")
            assert v.status().autopilot_mode == "OFFBOARD"
            assert abs(sv.status()["position"][2] - 1.2) < 0.2
            # the loop's velocity: +y is our left = west in NED
            t0 = time.monotonic()
            while time.monotonic() - t0 < 2.0:
                v.command(np.array([0.0, 0.5, 0.0]), 0.0)
                v.advance(0.02)
            assert sv.status()["position"][1] > 0.5
            v.hold()
            assert v.status().autopilot_mode == "AUTO.LOITER"
            v.resume()
            assert v.status().autopilot_mode == "OFFBOARD"
            v.land()
            until(lambda: not sv.status()["armed"], 40, "landed and disarmed")
        finally:
            v.close()


def test_an_autopilot_refusing_offboard_is_a_clear_error(settings):
    from vlmppi.vehicle.base import VehicleError
    from vlmppi.vehicle.mavlink import MavlinkVehicle

    with SimVehicle("--refuse-offboard", camera=True) as sv:
        v = MavlinkVehicle(sv.connect, settings.mavlink).connect(timeout_s=60)
        try:
            v.arm()
            with pytest.raises(VehicleError, match="refused mode OFFBOARD: DENIED.*[Oo]ffboard"):
                v.takeoff(1.0)
            s = sv.status()
            assert s["mode"] != "OFFBOARD" and s["position"][2] < 0.1  # nothing moved
        finally:
            v.close()


def test_no_autopilot_on_the_port_is_a_clear_error(settings):
    from sim_vehicle import free_udp_port
    from vlmppi.vehicle.base import VehicleError
    from vlmppi.vehicle.mavlink import MavlinkVehicle

    v = MavlinkVehicle(f"udpin:127.0.0.1:{free_udp_port()}", settings.mavlink)
    try:
        with pytest.raises(VehicleError, match="no autopilot heartbeat"):
            v.connect(timeout_s=1.5)
    finally:
        v.close()


def test_ardupilot_gcs_failsafe_watches_the_gcs_heartbeat_not_the_companions(settings, apartment):
    """The ArduCopter personality in process (MuJoCo physics, no sockets): in GUIDED at 1 m, heartbeats from the
    companion (system 1) do not arm the GCS failsafe; once the GCS (SYSID_MYGCS) was heard and falls silent for
    FS_GCS_TIMEOUT, it lands where it is and disarms on the floor."""
    from vlmppi.sim.autopilot import SimAutopilot
    from vlmppi.sim.vehicle import MujocoVehicle

    v = MujocoVehicle(apartment, settings, start=np.array([0.0, 0.0, 0.03]), yaw=0.0)
    ap = SimAutopilot(v, params={"FS_GCS_TIMEOUT": 2.0}, personality="ardupilot")
    n = 10  # physics steps per mode-logic tick

    def run(seconds, each=None):
        for _ in range(int(seconds / (n * v.dt))):
            if each:
                each()
            ap.step(n)

    assert ap.wire_mode == "STABILIZE"
    assert ap.takeoff(1.0)[0] == 4  # not armed: refused
    assert ap.arm() == (0, "") and ap.set_mode("GUIDED") == (0, "")
    assert ap.takeoff(1.0) == (0, "") and ap.wire_mode == "GUIDED"
    run(4.0, lambda: ap.heartbeat_from(1))
    assert abs(v.state().p[2] - 1.0) < 0.15 and ap.wire_mode == "GUIDED"
    run(3.0, lambda: ap.heartbeat_from(1))  # the companion's heartbeat alone: no GCS, no GCS failsafe
    assert ap.wire_mode == "GUIDED" and ap.failsafe is None
    run(1.0, lambda: ap.heartbeat_from(255))  # a GCS speaks, then falls silent
    run(1.5)
    assert ap.wire_mode == "GUIDED"
    run(1.0)
    assert ap.wire_mode == "LAND" and ap.failsafe == "GCS heartbeat lost"
    assert ("GCS Failsafe: Landing" in [t for _, t in ap.texts]) and ap.set_mode("GUIDED") == (0, "")
    assert ap.land() == (0, "")
    run(8.0)
    assert not ap.armed and v.state().p[2] < 0.06 and ap.crashes == []

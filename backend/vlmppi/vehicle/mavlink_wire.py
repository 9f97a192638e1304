"""What the MAVLink vehicle and the sim-vehicle share: pymavlink loaded for MAVLink 2, and the autopilots' modes.

PX4 packs its mode into HEARTBEAT.custom_mode as main_mode << 16 | sub_mode << 24 (px4_custom_mode.h, as
MAVSDK and QGroundControl read it); ArduCopter's custom_mode is its mode number.
"""

from __future__ import annotations

import os

os.environ.setdefault("MAVLINK20", "1")  # ODOMETRY (id 331) exists only in MAVLink 2; set before pymavlink loads

from pymavlink import mavutil

mavlink = mavutil.mavlink

PX4_MAIN = {"MANUAL": 1, "ALTCTL": 2, "POSCTL": 3, "AUTO": 4, "ACRO": 5, "OFFBOARD": 6, "STABILIZED": 7, "RATTITUDE": 8}
PX4_AUTO_SUB = {"READY": 1, "TAKEOFF": 2, "LOITER": 3, "MISSION": 4, "RTL": 5, "LAND": 6, "RTGS": 7, "FOLLOW": 8}
ARDUCOPTER = {
    0: "STABILIZE",
    2: "ALT_HOLD",
    3: "AUTO",
    4: "GUIDED",
    5: "LOITER",
    6: "RTL",
    9: "LAND",
    16: "POSHOLD",
    17: "BRAKE",
}
ARDUCOPTER_NUMBER = {v: k for k, v in ARDUCOPTER.items()}

RESULTS = {
    0: "ACCEPTED",
    1: "TEMPORARILY_REJECTED",
    2: "DENIED",
    3: "UNSUPPORTED",
    4: "FAILED",
    5: "IN_PROGRESS",
    6: "CANCELLED",
}


def px4_custom_mode(name: str) -> int:
    """ "OFFBOARD", "AUTO.LOITER", ... -> HEARTBEAT.custom_mode."""
    main, _, sub = name.partition(".")
    return (PX4_MAIN[main] << 16) | ((PX4_AUTO_SUB[sub] if sub else 0) << 24)


def px4_mode_name(custom_mode: int) -> str:
    main = (int(custom_mode) >> 16) & 0xFF
    sub = (int(custom_mode) >> 24) & 0xFF
    names = {v: k for k, v in PX4_MAIN.items()}
    name = names.get(main, f"MAIN{main}")
    if name == "AUTO":
        subs = {v: k for k, v in PX4_AUTO_SUB.items()}
        return f"AUTO.{subs.get(sub, sub)}"
    return name


def mode_name(autopilot: int, custom_mode: int) -> str:
    if autopilot == mavlink.MAV_AUTOPILOT_PX4:
        return px4_mode_name(custom_mode)
    if autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA:
        return ARDUCOPTER.get(int(custom_mode), f"MODE{custom_mode}")
    return f"MODE{custom_mode}"


def connection(url: str, source_system: int, source_component: int, **kw):
    """pymavlink's connection from a URL: udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, tcpin:..., or a
    serial device /dev/ttyX[:baud] (also serial:/dev/ttyX:baud)."""
    baud = 57600
    if url.startswith("serial:"):
        url = url[len("serial:") :]
    if url.startswith("/dev/") and url.count(":") == 1:
        url, b = url.split(":")
        baud = int(b)
    return mavutil.mavlink_connection(
        url, source_system=source_system, source_component=source_component, baud=baud, autoreconnect=True, **kw
    )

"""Which vehicle a flight flies, its map and its camera: `--vehicle KIND --connect URL --map FILE --camera URL`.

``VEHICLE_KINDS`` maps a kind to its factory ``(settings, scene, connect, yaw) -> Vehicle``; every vehicle comes
back wrapped in the safety layer with the geofence of its map. Kinds: sim, mavlink, betaflight (MSP),
betaflight-sitl (the firmware flying MuJoCo); another kind adds one entry with ``register_vehicle``.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..config import Settings
from ..vehicle.base import VehicleError
from ..vehicle.safety import Geofence, SafetyLayer
from ..world.scene import Mission, Scene

log = logging.getLogger(__name__)


def _sim(settings: Settings, scene: Scene, connect: str | None = None, yaw: float = 0.0):
    from ..sim.vehicle import MujocoVehicle

    if connect:
        raise VehicleError("--connect is for a real vehicle; the sim vehicle runs in this process")
    return MujocoVehicle(scene, settings, yaw=yaw)


def _mavlink(settings: Settings, scene: Scene, connect: str | None = None, yaw: float = 0.0):
    from ..vehicle.mavlink import MavlinkVehicle

    if not connect:
        raise VehicleError(
            "--vehicle mavlink needs --connect URL: udpin:0.0.0.0:14540 (a companion listening for PX4), "
            "udpout:HOST:PORT, tcp:HOST:PORT or /dev/ttyX:BAUD"
        )
    v = MavlinkVehicle(connect, settings.mavlink, link_timeout_s=settings.safety.link_timeout_s)
    try:
        return v.connect()
    except Exception:
        v.close()
        raise


def _betaflight(settings: Settings, scene: Scene, connect: str | None = None, yaw: float = 0.0):
    """A Betaflight FC over MSP (--connect, default betaflight.connect), its state from MAVLink ODOMETRY on
    betaflight.odometry (a VIO or LiDAR-odometry bridge)."""
    from ..vehicle.betaflight.vehicle import connect_betaflight

    return connect_betaflight(connect or settings.betaflight.connect, settings.betaflight)


def _betaflight_sitl(settings: Settings, scene: Scene, connect: str | None = None, yaw: float = 0.0):
    """The Betaflight SITL firmware flying MuJoCo's quadrotor, from the ground below the scene's start."""
    from ..sim.betaflight_sitl import sitl_vehicle_or_error

    if connect:
        raise VehicleError("--connect is for a real vehicle; betaflight-sitl starts its own firmware and physics")
    return sitl_vehicle_or_error(scene, settings, yaw)


VEHICLE_KINDS: dict[str, Callable] = {
    "sim": _sim,
    "mavlink": _mavlink,
    "betaflight": _betaflight,
    "betaflight-sitl": _betaflight_sitl,
}


def register_vehicle(kind: str, factory: Callable) -> None:
    VEHICLE_KINDS[kind] = factory


def is_real(kind: str) -> bool:
    """A vehicle in wall time with an autopilot to arm (every kind but the in-process sim)."""
    return kind != "sim"


def make_vehicle(kind: str, settings: Settings, scene: Scene, connect: str | None = None, yaw: float = 0.0):
    """The vehicle of ``kind``, connected, inside the safety layer with its geofence (fence_of)."""
    factory = VEHICLE_KINDS.get(kind)
    if factory is None:
        raise VehicleError(f"unknown vehicle {kind!r}; known: {', '.join(VEHICLE_KINDS)}")
    fence = fence_of(kind, scene, settings)
    vehicle = factory(settings, scene, connect=connect, yaw=yaw)
    # the watchdogs count in the vehicle's own time where it has one (the SITL's is simulated)
    return SafetyLayer(vehicle, settings.safety, fence, clock=getattr(vehicle, "clock", time.monotonic))


# --- the map ------------------------------------------------------------------------------------------------


def map_bounds(scene: Scene, settings: Settings) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of what the planner flies on: the scan's points with --map, else the scene's geoms."""
    w = settings.world
    if w.map_file is not None:
        from ..world.scan import load_or_build_map

        m = load_or_build_map(w.map_file, w.voxel_m, w.padding_m, w.cache_dir, w.scan_sample_m)
        return np.asarray(m.lo), np.asarray(m.hi)
    return scene.bounds()


def fence_of(kind: str, scene: Scene, settings: Settings) -> Geofence | None:
    """The geofence the safety layer keeps a vehicle of ``kind`` in (None: unfenced), which the planner's map
    folds in too (runtime/flight.world_for). The sim has its walls in the physics: it is fenced only when
    asked (a ceiling, or a scan as its map), so an open MJCF whose obstacles do not bound the room flies as
    it always did."""
    fenced = is_real(kind) or settings.safety.ceiling_m is not None or settings.world.map_file is not None
    return geofence_for(scene, settings) if fenced else None


def geofence_for(scene: Scene, settings: Settings) -> Geofence:
    lo, hi = map_bounds(scene, settings)
    s = settings.safety
    try:
        return Geofence.from_bounds(lo, hi, s.geofence_margin_m, s.ceiling_m)
    except ValueError as e:
        raise VehicleError(str(e)) from None


def map_scene(path: Path, settings: Settings, start, goal) -> Scene:
    """A world that is only a scan (a real vehicle with --map and no MJCF): no geoms, the scan's bounds."""
    from ..world.scan import load_or_build_map

    w = settings.world
    m = load_or_build_map(path, w.voxel_m, w.padding_m, w.cache_dir, w.scan_sample_m)
    return Scene(
        name=Path(path).stem,
        path=Path(path).resolve(),
        mission=Mission(start=np.asarray(start, dtype=float), goal=np.asarray(goal, dtype=float)),
        geoms=[],
        notes=f"a scan: {m.n_points} points",
        extent=(np.asarray(m.lo), np.asarray(m.hi)),
    )


def with_start(scene: Scene, start) -> Scene:
    """The scene with the mission starting where the vehicle is (a real vehicle starts where it stands)."""
    from dataclasses import replace

    return replace(scene, mission=Mission(start=np.asarray(start, dtype=float), goal=scene.mission.goal))


# --- the camera ----------------------------------------------------------------------------------------------


def make_camera(settings: Settings, source: str | None, calibration: Path | None = None):
    """(the StreamCamera or None, the PinholeCamera the overlay projects with). Without a calibration file the
    stream is taken to match `camera.*` (as the sim-vehicle's does)."""
    from ..grounding.camera import PinholeCamera

    if calibration is not None:
        from ..grounding.stream import load_calibration

        cfg, pinhole, dist = load_calibration(calibration, settings.camera)
        settings.camera = cfg  # the record's calibration and the overlay follow the file
    else:
        pinhole, dist = PinholeCamera.from_config(settings.camera), None
    if not source:
        return None, pinhole
    from ..grounding.stream import StreamCamera

    return StreamCamera(source, pinhole, dist, max_age_s=settings.camera.max_age_s), pinhole

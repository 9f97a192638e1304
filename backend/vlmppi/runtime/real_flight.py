"""A headless flight of a real vehicle (`vlmppi fly --vehicle mavlink ...`): connect, optionally arm and take off
to the goal's altitude, fly the mission from where the drone is, then hand it to the autopilot's land over free
floor (``land_safely``: above a table it first moves to the nearest free spot, as the sim's Land does).

The mission loop is the sim's: the vehicle's clock is its odometry's, and ``advance`` waits in wall time.
"""

from __future__ import annotations

import logging
import sys
import time

import numpy as np

from ..config import Settings
from ..vehicle.base import VehicleError
from ..world.geometry import yaw_matrix
from ..world.landing import LandingPlan, plan_landing
from ..world.scene import Scene, SceneError
from .flight import Flight, check_mission, fly_language, fly_mode, world_for
from .vehicles import geofence_for, make_camera, make_vehicle, with_start

log = logging.getLogger(__name__)


def say(text: str) -> None:
    print(f"vlmppi fly: {text}", file=sys.stderr, flush=True)


def fly_real(
    settings: Settings,
    scene: Scene,
    kind: str,
    connect: str,
    *,
    mode: int | None = None,
    instructions: list | None = None,
    selector=None,
    camera_source: str | None = None,
    calibration=None,
    takeoff: bool = False,
    land: bool = True,
    seed: int = 0,
) -> Flight:
    esdf = world_for(scene, settings, check=False, vehicle=kind)
    r = settings.vehicle.radius_m
    check_mission(scene, esdf, r, which=("goal",))  # before anything moves
    why = geofence_for(scene, settings).why_outside(scene.mission.goal)
    if why:
        raise VehicleError(f"the goal is outside the geofence: {why}")
    camera, _ = make_camera(settings, camera_source, calibration)
    vehicle = None
    try:
        say(f"connecting to {connect or kind} ...")
        vehicle = make_vehicle(kind, settings, scene, connect=connect)
        st0 = vehicle.status()
        say(f"connected: {st0.firmware or st0.kind}, {st0.autopilot_mode}, {'armed' if st0.armed else 'disarmed'}")
        goal_z = float(scene.mission.goal[2])
        if takeoff:
            vehicle.arm()
            say(f"armed; taking off to {goal_z:.2f} m")
            vehicle.takeoff(goal_z)
            _wait_climb(vehicle, goal_z, settings.mavlink.takeoff_timeout_s)
        else:
            st = vehicle.status()
            if not st.armed:
                raise VehicleError("the vehicle is disarmed: arm it and take off first (or pass --takeoff)")
            if hasattr(vehicle, "start_offboard"):
                vehicle.start_offboard()
        if camera is not None:
            _wait_camera(camera, settings.camera.max_age_s)
        here = vehicle.state().p
        flown = with_start(scene, here)
        check_mission(flown, esdf, r, which=("start",))
        vehicle.restart_clock()
        say(f"flying from ({here[0]:.2f}, {here[1]:.2f}, {here[2]:.2f})")
        if instructions is not None:
            flight = fly_language(
                settings, flown, instructions, selector=selector, seed=seed, esdf=esdf, vehicle=vehicle, camera=camera
            )
        else:
            flight = fly_mode(settings, flown, mode or 0, seed=seed, esdf=esdf, vehicle=vehicle)
        outcome = flight.result.outcome
        say(f"the flight ended: {outcome}")
        if land and outcome not in ("emergency_stop", "link_lost", "odometry_lost"):
            try:
                land_safely(vehicle, esdf, settings)
                say("the autopilot lands the drone")
            except VehicleError as e:
                say(f"landing refused: {e}; the drone is the pilot's now")
        flight.summary["vehicle"] = kind
        flight.summary["firmware"] = st0.firmware
        if hasattr(vehicle, "sim_figures"):  # the SITL: real-time factor, boots
            flight.summary.update(vehicle.sim_figures())
        return flight
    except SceneError:
        _safe_end(vehicle, land)
        raise
    except VehicleError:
        _safe_end(vehicle, land)
        raise
    finally:
        if camera is not None:
            camera.close()
        if vehicle is not None:
            vehicle.close()


def landing_plan(vehicle, esdf, settings: Settings) -> LandingPlan:
    """Where a real drone can land from where it is (world/landing.py, the same plan as the sim's Land)."""
    return plan_landing(esdf, vehicle.state().p, settings.vehicle.radius_m, rest_height_m=0.0)


def land_safely(
    vehicle,
    esdf,
    settings: Settings,
    max_speed_mps: float = 0.5,
    timeout_s: float = 30.0,
    note=say,
    plan: LandingPlan | None = None,
) -> float:
    """The autopilot's LAND over free floor. An autopilot lands straight down where it is; above a table or boxes
    that is onto them, so the drone first moves at its altitude to the nearest free spot the map shows
    (``landing_plan``; ``plan`` when the caller has made it), with our velocity setpoints at <= max_speed_mps, and
    LAND starts there. With no free floor within reach it is refused (VehicleError): the drone is left hovering.
    Returns how far it moved."""
    plan = plan or landing_plan(vehicle, esdf, settings)
    if not plan.ok:
        raise VehicleError(f"no landing here: {plan.reason}")
    if plan.moved_m > 0:
        spot = plan.waypoints[-2]
        note(f"moving {plan.moved_m:.1f} m to free floor before landing (the floor below is not free)")
        deadline = time.monotonic() + timeout_s
        while True:
            st = vehicle.state()
            d = spot - st.p
            if np.linalg.norm(d) < 0.1 and np.linalg.norm(st.v) < 0.15:
                break
            if time.monotonic() > deadline:
                vehicle.command(np.zeros(3), 0.0)
                raise VehicleError(f"did not reach the free spot ({spot[0]:.2f}, {spot[1]:.2f}) in {timeout_s:.0f} s")
            dist = float(np.linalg.norm(d))
            v = d / max(dist, 1e-9) * min(max_speed_mps, 1.5 * dist)  # straight at it, slowing in its last 0.3 m
            vehicle.command(yaw_matrix(st.yaw).T @ v, 0.0)  # in the heading frame
            vehicle.advance(0.05)
        vehicle.command(np.zeros(3), 0.0)
    vehicle.land()
    return plan.moved_m


def _wait_climb(vehicle, z_m: float, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if vehicle.takeoff_reached(z_m):
            return
        if not vehicle.status().link_ok:
            raise VehicleError("link lost during the take-off")
        time.sleep(0.05)
    raise VehicleError(f"the take-off did not reach {z_m:.2f} m within {timeout_s:.0f} s")


def _wait_camera(camera, max_age_s: float, timeout_s: float = 20.0) -> None:
    """Give a stream that is still connecting its chance (a dead one is reported and flown without)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        f = camera.latest()
        if f is not None and f.age_s <= max_age_s:
            return
        time.sleep(0.1)
    say(f"camera {camera.describe()}: flying on; the selector is not asked until frames arrive")


def _safe_end(vehicle, land: bool) -> None:
    """Something went wrong before or after the loop: leave an armed drone to the autopilot's land."""
    if vehicle is None:
        return
    try:
        if vehicle.status().armed and land and vehicle.state().p is not None:
            vehicle.land()
            say("the autopilot lands the drone")
    except Exception as e:
        say(f"could not hand the drone to the autopilot's land: {e}")

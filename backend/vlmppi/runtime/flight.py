"""A whole headless flight of one mode: scene -> ESDF -> sim vehicle -> ensemble -> loop -> metrics."""

from __future__ import annotations

import csv
import json
import statistics
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import Settings
from ..eval.metrics import flight_summary
from ..modes import MODES
from ..planning.ensemble import MppiEnsemble, heading_to_goal
from ..sim.vehicle import MujocoVehicle
from ..world.esdf import Esdf, load_or_build_esdf
from ..world.scene import Scene, SceneError
from .clock import SimClock, WallClock
from .mission import FlightResult, MissionLoop
from .recording import NullRecorder, open_recorder


def world_for(scene: Scene, settings: Settings) -> Esdf:
    w = settings.world
    esdf = load_or_build_esdf(scene, w.voxel_m, w.padding_m, w.cache_dir)
    check_mission(scene, esdf, settings.vehicle.radius_m)
    return esdf


def check_mission(scene: Scene, esdf: Esdf, radius_m: float) -> None:
    """Start and goal must lie inside the map and in free space with room for the drone."""
    for what, p in (("start", scene.mission.start), ("goal", scene.mission.goal)):
        if not esdf.contains(p):
            raise SceneError(f"{what} {fmt(p)} is outside the map {fmt(esdf.lo)} .. {fmt(esdf.hi)}")
        d = float(esdf.query_np(p[None])[0])
        if d < radius_m:
            where = "inside an obstacle" if d < 0 else f"only {d:.2f} m from an obstacle"
            raise SceneError(f"{what} {fmt(p)} is {where}; the drone needs {radius_m:.2f} m of free space")
    _ = scene.mission.n_long  # raises when start and goal coincide horizontally


def fmt(p) -> str:
    return "(" + ", ".join(f"{float(x):.2f}" for x in p) + ")"


@dataclass
class Flight:
    result: FlightResult
    summary: dict
    record: Path | None = None  # the flight's MCAP file, when it was recorded


def recorder_for(settings: Settings, scene: Scene, record: bool | Path, meta: dict):
    """record: True = a new run folder under settings.record.dir, a Path = that file, False = none."""
    if record is False:
        return NullRecorder()
    return open_recorder(settings, scene, "fly", meta, path=None if record is True else Path(record))


VEHICLE_KINDS = ("sim", "betaflight-sitl")


def make_flight_vehicle(kind: str, scene: Scene, settings: Settings, yaw: float):
    """The vehicle a headless flight or the console flies (kind -> factory; i12's make_vehicle folds these in)."""
    if kind == "sim":
        return MujocoVehicle(scene, settings, yaw=yaw)
    if kind == "betaflight-sitl":
        from ..vehicle.betaflight.sitl import sitl_vehicle_or_error

        return sitl_vehicle_or_error(scene, settings, yaw)
    raise ValueError(f"unknown vehicle {kind!r}; known: {', '.join(VEHICLE_KINDS)}")


def take_off_for_mission(vehicle, scene: Scene) -> None:
    """A real vehicle (one that arms) starts on the ground below the start: arm, climb to the start's height.
    The mission's clock and contact watch start once it holds there."""
    if not hasattr(vehicle, "arm"):
        return
    vehicle.arm()
    vehicle.takeoff(float(scene.mission.start[2]))
    if hasattr(vehicle, "start_mission"):
        vehicle.start_mission()


def land_after_mission(vehicle) -> None:
    if hasattr(vehicle, "land") and getattr(vehicle, "armed", False):
        vehicle.land()


def vehicle_meta(vehicle) -> dict:
    st = vehicle.status()
    return {"vehicle": st.kind, "firmware": st.firmware or "vlmppi sim flight controller"}


def fly_mode(
    settings: Settings,
    scene: Scene,
    mode: int,
    seed: int = 0,
    esdf: Esdf | None = None,
    record: bool | Path = True,
    time_scale: float = 0.0,
    vehicle_kind: str = "sim",
) -> Flight:
    """time_scale > 0 paces the flight to that multiple of real time (WallClock); 0 flies as fast as it can
    (a real-time vehicle such as betaflight-sitl paces itself)."""
    esdf = esdf or world_for(scene, settings)
    yaw0 = heading_to_goal(scene.mission)
    vehicle = make_flight_vehicle(vehicle_kind, scene, settings, yaw0)
    try:
        take_off_for_mission(vehicle, scene)
    except BaseException:
        vehicle.close()
        raise
    meta = {"mode": MODES[mode].key, "seed": seed, **vehicle_meta(vehicle)}
    recorder = recorder_for(settings, scene, record, meta)
    planner = MppiEnsemble(settings.planning, settings.modes, esdf, scene.mission, settings.vehicle.radius_m, seed=seed)
    loop = MissionLoop(
        settings=settings,
        scene=scene,
        esdf=esdf,
        vehicle=vehicle,
        planner=planner,
        mode=mode,
        recorder=recorder,
        clock=_clock(time_scale),
    )
    try:
        result = loop.run()
        land_after_mission(vehicle)
    finally:
        recorder.close()
        vehicle.close()
    summary = summarize(result, scene, esdf, settings)
    summary.update(meta_summary(vehicle, meta))
    return Flight(result=result, summary=summary, record=recorder.path)


def meta_summary(vehicle, meta: dict) -> dict:
    out = {"vehicle": meta["vehicle"], "firmware": meta["firmware"]}
    if hasattr(vehicle, "real_time_factor"):
        out["real_time_factor"] = vehicle.real_time_factor()
        out["sitl_boots"] = vehicle.rig.boot_attempts
    return out


def fly_language(
    settings: Settings,
    scene: Scene,
    instructions: list[tuple[float, str]],
    selector=None,
    seed: int = 0,
    esdf: Esdf | None = None,
    always_render: bool = False,
    record: bool | Path = True,
    time_scale: float = 0.0,
    vehicle_kind: str = "sim",
) -> Flight:
    """A language-conditioned flight: instructions [(t, text)] go to the selector at those sim times."""
    from ..grounding.camera import PinholeCamera
    from ..grounding.scheduler import GroundingScheduler, check_instruction
    from ..grounding.selectors import make_selector

    for _, text in instructions:
        check_instruction(text, settings.grounding.instruction_max_chars)
    esdf = esdf or world_for(scene, settings)
    selector = selector or make_selector(settings)
    yaw0 = heading_to_goal(scene.mission)
    vehicle = make_flight_vehicle(vehicle_kind, scene, settings, yaw0)
    try:
        take_off_for_mission(vehicle, scene)
    except BaseException:
        vehicle.close()
        raise
    meta = {"selector": selector.name, "seed": seed, "instructions": json.dumps(instructions), **vehicle_meta(vehicle)}
    recorder = recorder_for(settings, scene, record, meta)
    r = settings.vehicle.radius_m
    planner = MppiEnsemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed)
    query_planner = MppiEnsemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed + 7919)
    grounding = GroundingScheduler(
        settings.grounding,
        selector,
        PinholeCamera.from_config(settings.camera),
        sim_time=time_scale <= 0,
        line_width=settings.camera.line_width_px,
        always_render=always_render,
    )
    loop = MissionLoop(
        settings=settings,
        scene=scene,
        esdf=esdf,
        vehicle=vehicle,
        planner=planner,
        mode=0,
        grounding=grounding,
        query_planner=query_planner,
        instructions=sorted(instructions),
        recorder=recorder,
        clock=_clock(time_scale),
    )
    try:
        result = loop.run()
        land_after_mission(vehicle)
    finally:
        vehicle.close()
        recorder.close()
    summary = summarize(result, scene, esdf, settings)
    summary.update(meta_summary(vehicle, meta))
    summary["modes"] = result.modes
    lat = [d["latency_s"] for d in result.decisions if d["outcome"] == "ok" and d["latency_s"] is not None]
    summary["selector_latency_s_mean"] = round(float(np.mean(lat)), 3) if lat else None
    summary["decisions"] = len(result.decisions)
    summary["final_mode"] = MODES[loop.mode].key
    return Flight(result=result, summary=summary, record=recorder.path)


def _clock(time_scale: float):
    return WallClock(time_scale) if time_scale > 0 else SimClock()


def summarize(result: FlightResult, scene: Scene, esdf: Esdf, settings: Settings) -> dict:
    t, p, v, _ = track_arrays(result)
    out = {"reached_goal": result.reached_goal, "collided": result.collided, "outcome": result.outcome}
    if result.contact:
        out["contact_with"] = result.contact
    out.update(flight_summary(t, p, v, scene.mission, esdf, settings.vehicle.radius_m))
    out["planner_ms_median"] = round(statistics.median(result.planner_ms), 3) if result.planner_ms else 0.0
    if result.tracking_error_m:
        e = np.asarray(result.tracking_error_m)
        out["tracking_error_m_rms"] = round(float(np.sqrt(np.mean(e * e))), 4)
        out["tracking_error_m_max"] = round(float(e.max()), 4)
    return out


def track_arrays(result: FlightResult):
    tr = result.track
    t = np.array([s.t for s in tr])
    p = np.array([s.p for s in tr])
    v = np.array([s.v for s in tr])
    yaw = np.array([s.yaw for s in tr])
    return t, p, v, yaw


def write_track_csv(result: FlightResult, path: Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "x", "y", "z", "vx", "vy", "vz", "yaw", "mode"])
        for s in result.track:
            w.writerow(
                [
                    f"{s.t:.4f}",
                    *(f"{x:.4f}" for x in s.p),
                    *(f"{x:.4f}" for x in s.v),
                    f"{s.yaw:.4f}",
                    MODES[s.mode].key,
                ]
            )

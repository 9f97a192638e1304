"""A whole headless flight of one mode: scene -> ESDF -> sim vehicle -> ensemble -> loop -> metrics."""

from __future__ import annotations

import csv
import json
import statistics
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import Settings
from ..modes import MODES
from ..planning.backend import make_ensemble
from ..planning.result import heading_to_goal
from ..world.esdf import Esdf, load_or_build_esdf
from ..world.scene import Scene, SceneError
from .clock import SimClock, WallClock
from .metrics import flight_summary
from .mission import FlightResult, MissionLoop
from .recording import NullRecorder, open_recorder
from .vehicles import fence_of, make_vehicle


def world_for(scene: Scene, settings: Settings, check: bool = True, vehicle: str = "sim") -> Esdf:
    """The ESDF the planner flies on: built from the scan `world.map_file` (--map) when one is given, else from
    the scene's geoms; cached either way; with the geofence of a ``vehicle`` of that kind folded in
    (Esdf.within_fence) when it has one, so the plans stay where the safety layer lets the drone go.
    ``check``: the mission's start and goal must be free (of obstacles: the fence is the safety layer's)."""
    w = settings.world
    if w.map_file is not None:
        from ..world.scan import load_or_build_map

        esdf = load_or_build_map(w.map_file, w.voxel_m, w.padding_m, w.cache_dir, w.scan_sample_m).esdf
    else:
        esdf = load_or_build_esdf(scene, w.voxel_m, w.padding_m, w.cache_dir)
    if check:
        check_mission(scene, esdf, settings.vehicle.radius_m)
    fence = fence_of(vehicle, scene, settings)
    if fence is not None:
        esdf = esdf.within_fence(fence.lo, fence.hi, settings.vehicle.radius_m)
    return esdf


def check_mission(scene: Scene, esdf: Esdf, radius_m: float, which: tuple[str, ...] = ("start", "goal")) -> None:
    """Start and goal must lie inside the map and in free space with room for the drone."""
    esdf = esdf.obstacles
    for what, p in (("start", scene.mission.start), ("goal", scene.mission.goal)):
        if what not in which:
            continue
        if not esdf.contains(p):
            raise SceneError(f"{what} {fmt(p)} is outside the map {fmt(esdf.lo)} .. {fmt(esdf.hi)}")
        d = float(esdf.query_np(p[None])[0])
        if d < radius_m:
            where = "inside an obstacle" if d < 0 else f"only {d:.2f} m from an obstacle"
            raise SceneError(f"{what} {fmt(p)} is {where}; the drone needs {radius_m:.2f} m of free space")
    if "start" in which:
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


def fly_mode(
    settings: Settings,
    scene: Scene,
    mode: int,
    seed: int = 0,
    esdf: Esdf | None = None,
    record: bool | Path = True,
    time_scale: float = 0.0,
    vehicle=None,
) -> Flight:
    """time_scale > 0 paces the flight to that multiple of real time (WallClock); 0 flies as fast as it can.
    ``vehicle``: a real one (runtime/vehicles.py), which runs in wall time and stays the caller's to close."""
    esdf = esdf or world_for(scene, settings)
    r = settings.vehicle.radius_m
    # the planner first: its kernels load before the record opens, so the record's clock starts with the flight
    planner = make_ensemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed)
    meta = {"mode": MODES[mode].key, "seed": seed, **_vehicle_meta(vehicle)}
    recorder = recorder_for(settings, scene, record, meta)
    yaw0 = heading_to_goal(scene.mission)
    own = vehicle is None
    vehicle = vehicle if vehicle is not None else make_vehicle("sim", settings, scene, yaw=yaw0)
    loop = MissionLoop(
        settings=settings,
        scene=scene,
        esdf=esdf,
        vehicle=vehicle,
        planner=planner,
        mode=mode,
        recorder=recorder,
        clock=_clock(time_scale) if own else SimClock(),
    )
    try:
        result = loop.run()
    finally:
        if own:
            vehicle.close()
        recorder.close()
    return Flight(result=result, summary=summarize(result, scene, esdf, settings), record=recorder.path)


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
    vehicle=None,
    camera=None,
) -> Flight:
    """A language-conditioned flight: instructions [(t, text)] go to the selector at those sim times.
    ``vehicle``: a real one (wall time, the caller's to close); ``camera``: a StreamCamera the selector's frames
    come from instead of the sim's rendering."""
    from ..grounding.camera import PinholeCamera
    from ..grounding.scheduler import GroundingScheduler, check_instruction
    from ..grounding.selectors import make_selector

    for _, text in instructions:
        check_instruction(text, settings.grounding.instruction_max_chars)
    esdf = esdf or world_for(scene, settings)
    selector = selector or make_selector(settings)
    r = settings.vehicle.radius_m
    planner = make_ensemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed)
    query_planner = make_ensemble(settings.planning, settings.modes, esdf, scene.mission, r, seed=seed + 7919)
    meta = {"selector": selector.name, "seed": seed, "instructions": json.dumps(instructions), **_vehicle_meta(vehicle)}
    if camera is not None:
        meta["camera"] = camera.source
    recorder = recorder_for(settings, scene, record, meta)
    yaw0 = heading_to_goal(scene.mission)
    own = vehicle is None
    vehicle = vehicle if vehicle is not None else make_vehicle("sim", settings, scene, yaw=yaw0)
    grounding = GroundingScheduler(
        settings.grounding,
        selector,
        camera.camera if camera is not None else PinholeCamera.from_config(settings.camera),
        sim_time=time_scale <= 0 and own,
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
        clock=_clock(time_scale) if own else SimClock(),
        camera=camera,
    )
    try:
        result = loop.run()
    finally:
        if own:
            vehicle.close()
        recorder.close()
    summary = summarize(result, scene, esdf, settings)
    summary["modes"] = result.modes
    lat = [d["latency_s"] for d in result.decisions if d["outcome"] == "ok" and d["latency_s"] is not None]
    summary["selector_latency_s_mean"] = round(float(np.mean(lat)), 3) if lat else None
    summary["decisions"] = len(result.decisions)
    summary["final_mode"] = MODES[loop.mode].key
    return Flight(result=result, summary=summary, record=recorder.path)


def _vehicle_meta(vehicle) -> dict:
    if vehicle is None:
        return {}
    st = vehicle.status()
    return {"vehicle": st.kind, "firmware": st.firmware}


def _clock(time_scale: float):
    return WallClock(time_scale) if time_scale > 0 else SimClock()


def summarize(result: FlightResult, scene: Scene, esdf: Esdf, settings: Settings) -> dict:
    t, p, v, _ = track_arrays(result)
    out = {"reached_goal": result.reached_goal, "collided": result.collided, "outcome": result.outcome}
    if result.contact:
        out["contact_with"] = result.contact
    out.update(flight_summary(t, p, v, scene.mission, esdf, settings.vehicle.radius_m))
    out["planner_ms_median"] = round(statistics.median(result.planner_ms), 3) if result.planner_ms else 0.0
    flown = {MODES[s.mode].key for s in result.track}
    out["stalls"] = sum(1 for e in result.events if e["kind"] == "stall" and e["mode"] in flown)
    out["recoveries"] = sum(1 for e in result.events if e["kind"] == "recovered" and e["mode"] in flown)
    out["route_fallback"] = "; ".join(r["reason"] for r in result.routes if r["fallback"] and r["key"] in flown)
    if result.velocity_error_mps:  # how the vehicle flew the PID's commands (the sim's controller, or Betaflight)
        e = np.asarray(result.velocity_error_mps)
        out["velocity_error_mps_rms"] = round(float(np.sqrt(np.mean(e * e))), 4)
        out["velocity_error_mps_max"] = round(float(e.max()), 4)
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

"""The mission: health, the telemetry snapshot, the bundled scenes, and start / hold / resume / land / reset."""

from __future__ import annotations

from fastapi import APIRouter

from ... import __version__
from ...messages import Ack, Health, SceneInfo, StartRequest, Telemetry
from ...world.scene import SceneError, list_scenes, load_scene
from ..deps import Backend, Control, Options
from ..errors import ERRORS

router = APIRouter(tags=["mission"])


@router.get("/api/health", response_model=Health)
def health(service: Backend, options: Options):
    return Health(
        version=__version__,
        scene=service.scene.name,
        selector=service.selector.name,
        flight_state=service.snapshot().flight_state,
        time_scale=service.time_scale,
        control_requires_token=options.need_token,
        replay=service.is_replay,
        record=service.record_path,
        vehicle=service.vehicle_kind,
    )


@router.get("/api/state", response_model=Telemetry)
def state(service: Backend):
    return service.snapshot()


@router.get("/api/scenes", response_model=list[SceneInfo])
def scenes(service: Backend):
    folder = service.settings.world.scenes_dir
    out = []
    for name in list_scenes(folder):
        try:
            sc = load_scene(name, folder)
        except SceneError:
            continue
        out.append(SceneInfo(name=name, start=tuple(sc.mission.start), goal=tuple(sc.mission.goal), notes=sc.notes))
    return out


@router.post("/api/mission/start", response_model=Ack, responses=ERRORS, dependencies=[Control])
def mission_start(service: Backend, req: StartRequest | None = None):
    req = req or StartRequest()
    return Ack(message="mission started", flight_state=service.start_mission(req.scene, req.start, req.goal))


@router.post("/api/mission/hold", response_model=Ack, responses=ERRORS, dependencies=[Control])
def mission_hold(service: Backend):
    return Ack(message="holding position", flight_state=service.hold())


@router.post("/api/mission/resume", response_model=Ack, responses=ERRORS, dependencies=[Control])
def mission_resume(service: Backend):
    return Ack(message="resumed", flight_state=service.resume())


@router.post("/api/mission/reset", response_model=Ack, responses=ERRORS, dependencies=[Control])
def mission_reset(service: Backend):
    return Ack(message="reset to the start", flight_state=service.reset())


@router.post("/api/mission/land", response_model=Ack, responses=ERRORS, dependencies=[Control])
def mission_land(service: Backend):
    return Ack(message="landing", flight_state=service.land())

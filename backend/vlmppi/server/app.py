"""The console's API and page: REST, the telemetry WebSocket, the FPV frame and MJPEG stream."""

from __future__ import annotations

import asyncio
import ipaddress
import logging
import os
import secrets
import threading
from pathlib import Path

from fastapi import Depends, FastAPI, HTTPException, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from pydantic import ValidationError

from .. import REPO_ROOT, __version__
from ..grounding.scheduler import InstructionError
from ..modes import MODES
from ..runtime.service import CommandError, MissionService
from ..world.scene import SceneError, list_scenes, load_scene
from .models import (
    Ack,
    CommandRequest,
    DecisionOut,
    EmergencyStopRequest,
    ErrorOut,
    Health,
    ModeInfo,
    ModePatch,
    ModeRequest,
    ReplayControl,
    ReplayState,
    SceneInfo,
    StartRequest,
    TakeoffRequest,
    Telemetry,
)

log = logging.getLogger(__name__)
FRONTEND = REPO_ROOT / "frontend"
ERRORS = {
    400: {"model": ErrorOut},
    401: {"model": ErrorOut},
    403: {"model": ErrorOut},
    404: {"model": ErrorOut},
    409: {"model": ErrorOut},
    422: {"model": ErrorOut},
}


def is_loopback(host: str) -> bool:
    if host in ("localhost",):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def create_app(
    service: MissionService,
    host: str = "127.0.0.1",
    viser_port: int | None = None,
    token: str | None = None,
    telemetry_hz: float = 25.0,
) -> FastAPI:
    token = token if token is not None else os.environ.get("VLMPPI_TOKEN") or None
    need_token = not is_loopback(host)
    app = FastAPI(
        title="vlmppi operator console",
        version=__version__,
        description="Language-conditioned drone navigation: mission control, telemetry, FPV overlay.",
    )
    app.state.service = service
    app.state.stopping = stopping = threading.Event()  # set when the server shuts down: streams end
    replay = hasattr(service, "replay_state")

    # --- errors: one clear message, 4xx --------------------------------------------------------------

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError):
        errs = exc.errors()
        parts = []
        for e in errs[:5]:
            where = ".".join(str(x) for x in e.get("loc", []) if x != "body") or "body"
            if e.get("type") == "json_invalid":
                parts.append(f"the body is not valid JSON ({e.get('ctx', {}).get('error', e.get('msg'))})")
            else:
                parts.append(f"{where}: {e.get('msg')}")
        clean = [{k: v for k, v in e.items() if k in ("loc", "msg", "type")} for e in errs]
        return JSONResponse(status_code=422, content={"detail": "; ".join(parts) or "invalid request", "errors": clean})

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException):
        return JSONResponse(
            status_code=exc.status_code,
            content={"detail": str(exc.detail), "errors": []},
            headers=getattr(exc, "headers", None),
        )

    def fail(status: int, message: str):
        raise HTTPException(status_code=status, detail=message)

    def control(request: Request) -> None:
        """Control calls: open on loopback; elsewhere they need the bearer token."""
        if not need_token:
            return
        if not token:
            fail(
                403,
                "control is disabled: the console is bound to a non-loopback address without VLMPPI_TOKEN; "
                "you can watch only",
            )
        auth = request.headers.get("authorization", "")
        given = auth[7:] if auth.lower().startswith("bearer ") else ""
        if not given or not secrets.compare_digest(given, token):
            raise HTTPException(
                status_code=401,
                detail="a valid bearer token is required for control calls",
                headers={"WWW-Authenticate": "Bearer"},
            )

    def run(fn, *a, **kw):
        try:
            return fn(*a, **kw)
        except (InstructionError, ValidationError, ValueError, SceneError) as e:
            if isinstance(e, CommandError):
                fail(e.status, str(e))
            if isinstance(e, ValidationError):
                msgs = "; ".join(f"{'.'.join(map(str, x['loc']))}: {x['msg']}" for x in e.errors()[:5])
                fail(422, msgs)
            fail(422, str(e))
        except TimeoutError:
            fail(503, "the mission loop did not answer in time")

    # --- reads ---------------------------------------------------------------------------------------

    @app.get("/api/health", response_model=Health)
    def health():
        snap = service.snapshot()
        return Health(
            version=__version__,
            scene=service.scene.name,
            selector=service.selector.name,
            flight_state=snap["flight_state"],
            time_scale=service.time_scale,
            control_requires_token=need_token,
            replay=replay,
            record=None if replay or service.loop.recorder.dead else str(service.loop.recorder.path),
            vehicle=getattr(service, "vehicle_kind", "sim"),
        )

    @app.get("/api/modes", response_model=list[ModeInfo])
    def modes():
        return [service.mode_info(m.index) for m in MODES]

    @app.get("/api/scenes", response_model=list[SceneInfo])
    def scenes():
        out = []
        for name in list_scenes(service.settings.world.scenes_dir):
            try:
                sc = load_scene(name, service.settings.world.scenes_dir)
            except SceneError:
                continue
            out.append(SceneInfo(name=name, start=tuple(sc.mission.start), goal=tuple(sc.mission.goal), notes=sc.notes))
        return out

    @app.get("/api/state", response_model=Telemetry)
    def state():
        return service.snapshot()

    @app.get("/api/decisions", response_model=list[DecisionOut])
    def decisions():
        return service.decisions()

    @app.get("/api/fpv.jpg", responses={200: {"content": {"image/jpeg": {}}}, 503: {"model": ErrorOut}})
    async def fpv_jpg():
        fid, frame = service.latest_frame()
        if frame is None:
            fid, frame = await asyncio.to_thread(service.wait_frame, fid, 2.0)
        if frame is None:
            fail(503, "no FPV frame yet")
        return Response(frame, media_type="image/jpeg", headers={"X-Frame-Id": str(fid), "Cache-Control": "no-store"})

    @app.get("/stream/fpv", responses={200: {"content": {"multipart/x-mixed-replace": {}}}})
    async def stream_fpv(request: Request):
        async def frames():
            service.watch(+1)
            last = 0
            try:
                # each part ends with the next boundary at once, and a still image (a paused replay, a hold
                # with no viewer change) is sent again every second: a browser shows a part only once more
                # data follows it, and a proxy keeps a stream open only while bytes flow
                yield b"--frame\r\n"
                while not stopping.is_set() and not await request.is_disconnected():
                    fid, frame = await asyncio.to_thread(service.wait_frame, last, 1.0)
                    if frame is None:
                        continue
                    last = fid
                    yield (
                        b"Content-Type: image/jpeg\r\nContent-Length: "
                        + str(len(frame)).encode()
                        + b"\r\nX-Frame-Id: "
                        + str(fid).encode()
                        + b"\r\n\r\n"
                        + frame
                        + b"\r\n--frame\r\n"
                    )
            finally:
                service.watch(-1)

        return StreamingResponse(
            frames(), media_type="multipart/x-mixed-replace; boundary=frame", headers={"Cache-Control": "no-store"}
        )

    @app.websocket("/ws/telemetry")
    async def ws_telemetry(ws: WebSocket):
        await ws.accept()
        period = 1.0 / telemetry_hz
        last = -1
        loop = asyncio.get_running_loop()
        next_t = loop.time()
        try:
            while not stopping.is_set():
                snap = service.snapshot()
                if snap["seq"] != last:
                    last = snap["seq"]
                    await ws.send_json(snap)
                next_t = max(next_t + period, loop.time() - period)  # a steady rate, no catch-up bursts
                await asyncio.sleep(max(0.0, next_t - loop.time()))
        except (WebSocketDisconnect, RuntimeError, ConnectionError):
            return  # a viewer that leaves costs nothing

    # --- control ---------------------------------------------------------------------------------------

    @app.post("/api/mission/start", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def mission_start(req: StartRequest | None = None):
        req = req or StartRequest()
        st = run(service.start_mission, req.scene, req.start, req.goal)
        return Ack(message="mission started", flight_state=st)

    @app.post("/api/mission/hold", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def mission_hold():
        return Ack(message="holding position", flight_state=run(service.hold))

    @app.post("/api/mission/resume", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def mission_resume():
        return Ack(message="resumed", flight_state=run(service.resume))

    @app.post("/api/mission/reset", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def mission_reset():
        return Ack(message="reset to the start", flight_state=run(service.reset))

    @app.post("/api/mission/land", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def mission_land():
        return Ack(message="landing", flight_state=run(service.land))

    @app.post("/api/command", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def command(req: CommandRequest):
        return Ack(message=run(service.command, req.text))

    @app.post("/api/mode", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def mode(req: ModeRequest):
        key = run(service.lock_mode, req.mode)
        return Ack(message=f"locked {key}" if key else "automatic selection")

    @app.patch("/api/modes/{key}", response_model=ModeInfo, responses=ERRORS, dependencies=[Depends(control)])
    def patch_mode(key: str, req: ModePatch):
        if key not in {m.key for m in MODES}:
            fail(404, f"unknown mode {key!r}; modes: {', '.join(m.key for m in MODES)}")
        return run(service.patch_mode, key, req.enabled, req.params)

    # --- the vehicle's own actions (a real one: serve --vehicle mavlink) ----------------------------------

    @app.post("/api/vehicle/arm", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def vehicle_arm():
        return Ack(message=run(service.arm))

    @app.post("/api/vehicle/takeoff", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def vehicle_takeoff(req: TakeoffRequest):
        return Ack(message=run(service.takeoff, req.z_m, req.confirm))

    @app.post("/api/vehicle/emergency-stop", response_model=Ack, responses=ERRORS, dependencies=[Depends(control)])
    def vehicle_emergency_stop(req: EmergencyStopRequest):
        return Ack(message=run(service.emergency_stop, req.confirm))

    # --- replay: the timeline (reading a record needs no token: it moves nothing) --------------------------

    def need_replay():
        if not replay:
            fail(404, "the console is flying live, not replaying a record (start it with `vlmppi replay FILE`)")

    @app.get("/api/replay", response_model=ReplayState, responses=ERRORS)
    def replay_get():
        need_replay()
        return service.replay_state()

    @app.post("/api/replay", response_model=ReplayState, responses=ERRORS)
    def replay_post(req: ReplayControl):
        need_replay()
        return run(service.replay_control, req.action, req.t, req.speed)

    # --- the page ----------------------------------------------------------------------------------------

    @app.get("/api/console-config", include_in_schema=False)
    def console_config(request: Request):
        host = request.url.hostname or "127.0.0.1"
        return {
            "viser_url": f"http://{host}:{viser_port}" if viser_port else None,
            "control_requires_token": need_token,
            "replay": replay,
        }

    @app.get("/", include_in_schema=False)
    def index():
        return FileResponse(FRONTEND / "index.html", headers={"Cache-Control": "no-store"})

    if Path(FRONTEND).is_dir():
        app.mount("/static", StaticFiles(directory=FRONTEND), name="static")
    return app

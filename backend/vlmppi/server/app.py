"""The console's API and page: the routers (mission, modes, commands, vehicle, streams, replay) over a ConsoleBackend
(the live mission or a replay), the error handlers, the page and its static files."""

from __future__ import annotations

import ipaddress
import os
import threading
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

from .. import REPO_ROOT, __version__
from ..messages import ConsoleConfig
from .backend import ConsoleBackend
from .deps import ConsoleOptions, Options
from .errors import install_error_handlers
from .routes import commands, mission, modes, replay, streams, vehicle

FRONTEND = REPO_ROOT / "frontend"


def is_loopback(host: str) -> bool:
    if host in ("localhost",):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def create_app(
    service: ConsoleBackend,
    host: str = "127.0.0.1",
    viser_port: int | None = None,
    token: str | None = None,
    telemetry_hz: float = 25.0,
) -> FastAPI:
    if not isinstance(service, ConsoleBackend):
        raise TypeError(f"{type(service).__name__} is not a ConsoleBackend")
    app = FastAPI(
        title="vlmppi operator console",
        version=__version__,
        description="Language-conditioned drone navigation: mission control, telemetry, FPV overlay.",
    )
    app.state.service = service
    app.state.options = ConsoleOptions(
        need_token=not is_loopback(host),
        token=token if token is not None else os.environ.get("VLMPPI_TOKEN") or None,
        viser_port=viser_port,
        telemetry_hz=telemetry_hz,
    )
    app.state.stopping = threading.Event()  # set when the server shuts down: streams end
    install_error_handlers(app)
    for r in (mission, modes, commands, vehicle, streams, replay):
        app.include_router(r.router)

    @app.get("/api/console-config", response_model=ConsoleConfig, tags=["page"])
    def console_config(request: Request, options: Options):
        host = request.url.hostname or "127.0.0.1"
        return ConsoleConfig(
            viser_url=f"http://{host}:{options.viser_port}" if options.viser_port else None,
            control_requires_token=options.need_token,
            replay=service.is_replay,
        )

    @app.get("/", include_in_schema=False)
    def index():
        return FileResponse(FRONTEND / "index.html", headers={"Cache-Control": "no-store"})

    if Path(FRONTEND).is_dir():
        app.mount("/static", StaticFiles(directory=FRONTEND), name="static")
    return app

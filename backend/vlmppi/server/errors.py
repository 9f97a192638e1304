"""One clear message for every refusal: request validation, HTTP errors and the domain's own errors, each
mapped once here (a 4xx that says what was wrong; the flight goes on)."""

from __future__ import annotations

from fastapi import FastAPI, HTTPException, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError

from ..grounding.scheduler import InstructionError
from ..messages import ErrorOut
from ..modes import ModeError
from ..runtime.service import CommandError
from ..world.scene import SceneError

ERRORS = {status: {"model": ErrorOut} for status in (400, 401, 403, 404, 409, 422, 503)}


def _error(status: int, detail: str, errors: list | None = None, headers=None) -> JSONResponse:
    return JSONResponse(status_code=status, content={"detail": detail, "errors": errors or []}, headers=headers)


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _request(request: Request, exc: RequestValidationError):
        errs = exc.errors()
        parts = []
        for e in errs[:5]:
            where = ".".join(str(x) for x in e.get("loc", []) if x != "body") or "body"
            if e.get("type") == "json_invalid":
                parts.append(f"the body is not valid JSON ({e.get('ctx', {}).get('error', e.get('msg'))})")
            else:
                parts.append(f"{where}: {e.get('msg')}")
        clean = [{k: v for k, v in e.items() if k in ("loc", "msg", "type")} for e in errs]
        return _error(422, "; ".join(parts) or "invalid request", clean)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException):
        return _error(exc.status_code, str(exc.detail), headers=getattr(exc, "headers", None))

    @app.exception_handler(CommandError)
    async def _command(request: Request, exc: CommandError):
        return _error(exc.status, str(exc))

    @app.exception_handler(ValidationError)  # a mode's parameters out of their ranges
    async def _params(request: Request, exc: ValidationError):
        return _error(422, "; ".join(f"{'.'.join(map(str, x['loc']))}: {x['msg']}" for x in exc.errors()[:5]))

    for domain in (InstructionError, SceneError, ModeError):

        @app.exception_handler(domain)
        async def _domain(request: Request, exc: ValueError):
            return _error(422, str(exc))

    @app.exception_handler(TimeoutError)
    async def _timeout(request: Request, exc: TimeoutError):
        return _error(503, "the mission loop did not answer in time")

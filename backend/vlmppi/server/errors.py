"""One clear message for every refusal: request validation, HTTP errors and the domain's own errors, each
mapped once here (a 4xx that says what was wrong; the flight goes on)."""

from __future__ import annotations

from fastapi import FastAPI, HTTPException, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.routing import Match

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
        for where, e in _one_per_field(errs)[:5]:
            if e.get("type") == "json_invalid":
                parts.append(f"the body is not valid JSON ({e.get('ctx', {}).get('error', e.get('msg'))})")
            else:
                parts.append(f"{where}: {e.get('msg')}")
        clean = [{k: v for k, v in e.items() if k in ("loc", "msg", "type")} for e in errs]
        return _error(422, "; ".join(parts) or "invalid request", clean)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException):
        return _error(exc.status_code, str(exc.detail), headers=getattr(exc, "headers", None))

    @app.exception_handler(StarletteHTTPException)
    async def _starlette(request: Request, exc: StarletteHTTPException):
        headers = dict(getattr(exc, "headers", None) or {})
        if exc.status_code == 405:  # every method the path has (GET and POST of /api/replay are two routes)
            methods = [m for m in _METHODS if _routed(request, m)]
            if methods:
                headers["Allow"] = ", ".join(methods)
        return _error(exc.status_code, str(exc.detail), headers=headers or None)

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


def _one_per_field(errs: list[dict]) -> list[tuple[str, dict]]:
    """A value that fits no branch of a union (a number, a boolean or a list) fails each branch; say it once per
    field: the branch that took the value's type, else the one that got furthest into it, else the first."""
    best: dict[str, tuple[tuple, dict]] = {}
    for e in errs:
        loc = [x for x in e.get("loc", []) if x != "body"]
        names = [str(x) for x in loc if not _is_branch(x)]
        where = ".".join(names) or "body"
        # the branch that took the value's type and refused its value ("finite_number") says the most
        rank = (not str(e.get("type", "")).endswith("_type"), len(loc))
        if where not in best or rank > best[where][0]:
            best[where] = (rank, e)
    # a deeper error (params.bias.1) makes its field's shallower siblings (params.bias) redundant
    keys = [k for k in best if not any(o != k and o.startswith(k + ".") for o in best)]
    return [(k, best[k][1]) for k in keys]


def _is_branch(x) -> bool:
    """pydantic's name of a union branch in an error's loc: 'int', 'list[float]', 'constrained-str', ..."""
    return isinstance(x, str) and (x in {"int", "float", "bool", "str"} or "[" in x or x.startswith("constrained"))


_METHODS = ("GET", "HEAD", "POST", "PUT", "PATCH", "DELETE")


def _routed(request: Request, method: str) -> bool:
    scope = {**request.scope, "method": method}
    return any(route.matches(scope)[0] == Match.FULL for route in request.app.router.routes)

"""The routes' dependencies as ``Annotated`` aliases: the backend, the console's options, the control guard."""

from __future__ import annotations

import secrets
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, HTTPException
from starlette.requests import HTTPConnection

from .backend import ConsoleBackend


@dataclass(frozen=True)
class ConsoleOptions:
    need_token: bool  # bound off loopback: control calls need the bearer token
    token: str | None
    viser_port: int | None
    telemetry_hz: float


def get_backend(conn: HTTPConnection) -> ConsoleBackend:
    return conn.app.state.service


def get_options(conn: HTTPConnection) -> ConsoleOptions:
    return conn.app.state.options


Backend = Annotated[ConsoleBackend, Depends(get_backend)]
Options = Annotated[ConsoleOptions, Depends(get_options)]


def require_control(conn: HTTPConnection, options: Options) -> None:
    """Control calls: open on loopback; elsewhere they need the bearer token."""
    if not options.need_token:
        return
    if not options.token:
        raise HTTPException(
            status_code=403,
            detail="control is disabled: the console is bound to a non-loopback address without VLMPPI_TOKEN; "
            "you can watch only",
        )
    auth = conn.headers.get("authorization", "")
    given = auth[7:] if auth.lower().startswith("bearer ") else ""
    if not given or not secrets.compare_digest(given, options.token):
        raise HTTPException(
            status_code=401,
            detail="a valid bearer token is required for control calls",
            headers={"WWW-Authenticate": "Bearer"},
        )


Control = Depends(require_control)

"""What the operator says: an instruction for the selector, a mode lock (or back to Auto), and the
selector's decision log that answers them."""

from __future__ import annotations

from fastapi import APIRouter

from ...messages import Ack, CommandRequest, Decision, ModeRequest
from ..deps import Backend, Control
from ..errors import ERRORS

router = APIRouter(tags=["commands"])


@router.post("/api/command", response_model=Ack, responses=ERRORS, dependencies=[Control])
def command(req: CommandRequest, service: Backend):
    return Ack(message=service.command(req.text))


@router.post("/api/mode", response_model=Ack, responses=ERRORS, dependencies=[Control])
def lock_mode(req: ModeRequest, service: Backend):
    key = service.lock_mode(req.mode)
    return Ack(message=f"locked {key}" if key else "automatic selection")


@router.get("/api/decisions", response_model=list[Decision])
def decisions(service: Backend):
    return service.decisions()

"""The replay's timeline: where it is, play, pause, seek (reading a record needs no token: it moves nothing)."""

from __future__ import annotations

from fastapi import APIRouter

from ...messages import ReplayControl, ReplayState
from ..deps import Backend
from ..errors import ERRORS

router = APIRouter(tags=["replay"])


@router.get("/api/replay", response_model=ReplayState, responses=ERRORS)
def replay_get(service: Backend):
    return service.replay_state()


@router.post("/api/replay", response_model=ReplayState, responses=ERRORS)
def replay_post(req: ReplayControl, service: Backend):
    return service.replay_control(req.action, req.t, req.speed)

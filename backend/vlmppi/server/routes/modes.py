"""The mode catalog: every registered mode (plug-ins too), whether it is on the selector's menu, its
parameters (with their ranges); a PATCH takes a mode off the menu or tunes it live."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, HTTPException

from ...messages import ModeInfo, ModePatch
from ...modes import BY_KEY, KEYS, MODES, Mode
from ..deps import Backend, Control
from ..errors import ERRORS

router = APIRouter(tags=["modes"])


def mode_from_path(key: str) -> Mode:
    if key not in BY_KEY:
        raise HTTPException(status_code=404, detail=f"unknown mode {key!r}; modes: {', '.join(KEYS)}")
    return BY_KEY[key]


PathMode = Annotated[Mode, Depends(mode_from_path)]


@router.get("/api/modes", response_model=list[ModeInfo])
def modes(service: Backend):
    return [service.mode_info(m.index) for m in MODES]


@router.patch("/api/modes/{key}", response_model=ModeInfo, responses=ERRORS, dependencies=[Control])
def patch_mode(mode: PathMode, req: ModePatch, service: Backend):
    return service.patch_mode(mode.key, req.enabled, req.params)

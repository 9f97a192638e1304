"""The console's event list: mode changes, operator commands (who, when), selector answers, safety actions,
tuning, faults (runtime/events.py), newest last; ``after`` returns only what is newer than the seq a page saw."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query

from ...messages import ConsoleEvent
from ..deps import Backend
from ..errors import ERRORS

router = APIRouter(tags=["events"])


@router.get("/api/events", response_model=list[ConsoleEvent], responses={422: ERRORS[422]})
def events(
    service: Backend,
    after: Annotated[int, Query(ge=0, le=2**53, description="only events with a larger seq")] = 0,
    limit: Annotated[int, Query(ge=1, le=500, description="at most this many, the newest")] = 200,
):
    return service.events_since(after, limit)

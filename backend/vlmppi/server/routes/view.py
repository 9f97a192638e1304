"""The 3D view's camera preset (chase, top, free) for the viser bridge. Not a control call: it moves no drone,
only the cameras of the 3D view's viewers, so it needs no operator token."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Request

from ...messages import Ack, View3dRequest
from ..errors import ERRORS

router = APIRouter(tags=["page"])


@router.post("/api/view3d", response_model=Ack, responses={s: ERRORS[s] for s in (400, 404, 422)})
def view3d(req: View3dRequest, request: Request):
    bridge = request.app.state.view3d
    if bridge is None:
        raise HTTPException(status_code=404, detail="the 3D view is off (serve --viser-port PORT turns it on)")
    bridge.set_preset(req.preset)
    return Ack(message=f"3D view: {req.preset}")

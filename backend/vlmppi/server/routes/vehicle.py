"""The vehicle's own actions (a real one: serve --vehicle mavlink): arm, take off, emergency stop.

Take-off and the emergency stop move the drone hard, so their bodies must carry ``confirm: true``."""

from __future__ import annotations

from fastapi import APIRouter

from ...messages import Ack, EmergencyStopRequest, TakeoffRequest
from ..deps import Backend, Control
from ..errors import ERRORS

router = APIRouter(tags=["vehicle"])


@router.post("/api/vehicle/arm", response_model=Ack, responses=ERRORS, dependencies=[Control])
def vehicle_arm(service: Backend):
    return Ack(message=service.arm())


@router.post("/api/vehicle/takeoff", response_model=Ack, responses=ERRORS, dependencies=[Control])
def vehicle_takeoff(service: Backend, req: TakeoffRequest):
    return Ack(message=service.takeoff(req.z_m, req.confirm))


@router.post("/api/vehicle/emergency-stop", response_model=Ack, responses=ERRORS, dependencies=[Control])
def vehicle_emergency_stop(service: Backend, req: EmergencyStopRequest):
    return Ack(message=service.emergency_stop(req.confirm))

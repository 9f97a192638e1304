"""Every request, response and WebSocket message of the API, declared once (OpenAPI and shared/ use them)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

Vec3 = tuple[float, float, float]
FlightState = Literal["idle", "waiting", "flying", "holding", "landing", "landed", "goal", "collision", "timeout"]


class Health(BaseModel):
    status: Literal["ok"] = "ok"
    version: str
    scene: str
    selector: str
    flight_state: FlightState
    time_scale: float
    control_requires_token: bool
    replay: bool = Field(False, description="the console replays a recorded flight; control calls are refused")
    record: str | None = Field(None, description="the MCAP file the current flight is recorded to")


class ModeInfo(BaseModel):
    index: int
    key: str
    name: str
    colour: str
    description: str
    enabled: bool
    params: dict[str, float | bool | list[float]]


class SceneInfo(BaseModel):
    name: str
    start: Vec3
    goal: Vec3
    notes: str = ""


class DecisionOut(BaseModel):
    t_query: float
    t_applied: float | None
    instruction: str
    selector: str
    outcome: str = Field(
        description="pending, ok, or the failure's cause: timeout, http, connection, unparseable, "
        "out_of_range, infeasible, no_match, error"
    )
    index: int | None
    key: str | None
    reason: str
    latency_s: float | None
    prompt: str | None = Field(
        None, description="the prompt the selector was asked (GET /api/decisions; not in the telemetry stream)"
    )


class Candidate(BaseModel):
    index: int
    key: str
    colour: str
    feasible: bool
    enabled: bool
    points: list[Vec3] = Field(description="world waypoints of the mode's optimal trajectory")


class SelectorStatus(BaseModel):
    name: str
    reads_image: bool
    status: Literal["idle", "querying", "ok", "failing", "holding"]
    latency_estimate_s: float
    failures_in_row: int
    last_decision: DecisionOut | None


class ReplayState(BaseModel):
    """Where a replay is on its record's timeline (vlmppi replay)."""

    file: str
    duration_s: float
    t: float = Field(description="the record time shown, seconds")
    playing: bool
    speed: float = Field(description="replay speed x real time")
    complete: bool = Field(description="false for a record cut short (the process was killed)")


class ReplayControl(BaseModel):
    model_config = ConfigDict(extra="forbid")
    action: Literal["play", "pause", "seek"]
    t: float | None = Field(None, ge=0, description="seek: the record time to show, seconds")
    speed: float | None = Field(None, gt=0, le=64, description="replay speed x real time")


class Telemetry(BaseModel):
    """One snapshot of the mission: what /api/state returns and /ws/telemetry streams."""

    seq: int
    t: float = Field(description="mission (sim) time, seconds")
    scene: str
    flight_state: FlightState
    hold_reason: str = ""
    mode: str = Field(description="the key of the mode being flown")
    mode_index: int
    mode_source: Literal["selector", "lock", "initial", "fixed"]
    position: Vec3
    velocity: Vec3
    yaw: float
    speed_mps: float
    altitude_m: float
    clearance_m: float = Field(description="ESDF distance minus the drone's radius")
    instruction: str | None
    selector: SelectorStatus
    candidates: list[Candidate]
    start: Vec3
    goal: Vec3
    fpv_frame: int = Field(description="id of the latest FPV frame, 0 when none was rendered")
    planner_ms: float
    replay: ReplayState | None = Field(None, description="present when the console replays a record")


class StartRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    scene: str | None = Field(None, max_length=300, description="a bundled scene name; default: the current one")
    start: Vec3 | None = None
    goal: Vec3 | None = None


class CommandRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    text: str = Field(max_length=2000, description="a new instruction for the selector")


class ModeRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    mode: str | int | None = Field(description="a mode key or index to lock, or null for automatic selection")


class ModePatch(BaseModel):
    model_config = ConfigDict(extra="forbid")
    enabled: bool | None = None
    params: dict[str, float | bool | list[float]] | None = Field(
        None, description="guide parameters of the mode, validated against their ranges (e.g. delta_ref_m)"
    )


class Ack(BaseModel):
    ok: bool = True
    message: str = ""
    flight_state: FlightState | None = None


class ErrorOut(BaseModel):
    detail: str
    errors: list[dict] = []


MESSAGES = {
    "Telemetry": Telemetry,
    "Health": Health,
    "ModeInfo": ModeInfo,
    "SceneInfo": SceneInfo,
    "DecisionOut": DecisionOut,
    "StartRequest": StartRequest,
    "CommandRequest": CommandRequest,
    "ModeRequest": ModeRequest,
    "ModePatch": ModePatch,
    "Ack": Ack,
    "ErrorOut": ErrorOut,
    "ReplayState": ReplayState,
    "ReplayControl": ReplayControl,
}


def api_schema() -> dict:
    """JSON schema of every API message, for the frontend and other clients (shared/api.schema.json)."""
    from pydantic.json_schema import models_json_schema

    _, top = models_json_schema(
        [(m, "validation") for m in MESSAGES.values()], title="vlmppi API messages", ref_template="#/$defs/{model}"
    )
    return top


def api_schema_text() -> str:
    import json

    return json.dumps(api_schema(), indent=2, sort_keys=True) + "\n"

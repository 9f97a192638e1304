"""Every message of vlmppi, declared once: the mission loop builds them, the API and the WebSocket send
them, the flight record writes them (its JSON schemas are these models'), and shared/api.schema.json
(``vlmppi schema``) gives them to the page and to other clients.

Adding a field is a change here and where its value is measured: a telemetry field goes in
``FlightTelemetry`` (the console's ``Telemetry`` and the record's ``/telemetry`` inherit it) and is filled
in ``MissionLoop.telemetry``. Give it a default (``None`` or an optional sub-model, e.g.
``vehicle: VehicleTelemetry | None = None``) so records written before it still replay. Then regenerate
the schema: ``vlmppi schema --out shared/api.schema.json`` (a test fails when it is stale).
"""

from __future__ import annotations

import copy
import json
from typing import Annotated, Literal

from pydantic import AllowInfNan, BaseModel, BeforeValidator, ConfigDict, Field, Strict, StrictBool

Vec3 = tuple[float, float, float]
# what a request may carry for a number: a JSON number that is finite (NaN and Infinity, which Python's JSON
# parser accepts, are refused), never a string or a boolean
Finite = Annotated[float, Strict(), AllowInfNan(False)]


def _whole(v):
    """An integer as JSON Schema has it: 4 or 4.0, not 4.5, "4" or true."""
    if isinstance(v, float) and v.is_integer():
        return int(v)
    return v


StrictInteger = Annotated[int, BeforeValidator(_whole), Strict()]
Position = tuple[
    Annotated[Finite, Field(ge=-1000, le=1000)],
    Annotated[Finite, Field(ge=-1000, le=1000)],
    Annotated[Finite, Field(ge=-1000, le=1000)],
]
FlightState = Literal[
    "idle",
    "waiting",
    "flying",
    "holding",
    "landing",
    "landed",
    "goal",
    "collision",
    "timeout",
    "link_lost",
    "odometry_lost",
    "emergency_stop",
    "fault",
]
# who chose the mode flown: the selector, the operator's lock, the default before the first answer, fly --mode,
# or a fallback (the selector could not choose: the mode flown before is kept)
ModeSource = Literal["selector", "lock", "initial", "fixed", "fallback"]
SelectorHealth = Literal["idle", "querying", "ok", "failing", "holding"]
ParamValue = float | bool | list[float]


# --- what the mission loop knows each PID tick --------------------------------------------------------


class SelectorTelemetry(BaseModel):
    status: SelectorHealth
    latency_estimate_s: float = Field(description="the latency L the next query is planned for")
    failures_in_row: int


class VehicleStatusOut(BaseModel):
    """The vehicle as the operator sees it (vehicle/base.py VehicleStatus)."""

    kind: str = Field(description="sim | mavlink | betaflight | betaflight-sitl")
    armed: bool
    autopilot_mode: str = Field("", description="as the autopilot names it: OFFBOARD, AUTO.LOITER, GUIDED, ...")
    link_ok: bool = True
    heartbeat_age_s: float | None = None
    message_rate_hz: float | None = None
    odometry_age_s: float | None = None
    battery_v: float | None = None
    battery_pct: float | None = None
    firmware: str = ""
    flags: list[str] = []


class SafetyEventOut(BaseModel):
    t: float
    action: str = Field(description="hold | resume | land | refuse | end | emergency_stop | note")
    cause: str = Field(description="odometry | link | geofence | operator | camera | safety")
    reason: str
    outcome: str | None = None


class SafetyOut(BaseModel):
    """The safety layer (vehicle/safety.py): its state, the causes active now, the last actions."""

    state: Literal["ok", "holding", "ended"]
    causes: list[str]
    reason: str
    events: list[SafetyEventOut]
    geofence: dict[str, list[float | None]] | None = None


class CameraOut(BaseModel):
    """A streamed camera (--camera): ok | stale | dead | connecting, the newest frame's age."""

    source: str
    status: Literal["ok", "stale", "dead", "connecting"]
    age_s: float | None
    fps: float
    frames: int
    error: str = ""


class FlightTelemetry(BaseModel):
    """One instant of a flight as the mission loop knows it (PID rate): the record's /telemetry and the
    core of the console's Telemetry."""

    t: float = Field(description="mission (sim) time, seconds")
    flight_state: FlightState
    hold_reason: str = ""
    mode: str = Field(description="the key of the mode being flown")
    mode_index: int
    mode_source: ModeSource
    mode_reason: str = Field(
        "", description="why the mode shown is flown and who chose it (selector, operator lock, fallback, safety)"
    )
    position: Vec3
    velocity: Vec3
    yaw: float
    speed_mps: float
    altitude_m: float
    clearance_m: float = Field(description="ESDF distance minus the drone's radius")
    instruction: str | None = None
    planner_ms: float = Field(0.0, description="compute time of the last MPPI step")
    planner_backend: Literal["fused", "torch"] | None = Field(
        None, description="the planner's step: the fused CPU kernel or the torch reference (planning.backend)"
    )
    planner_fallback: str | None = Field(
        None, description="why the torch reference runs although planning.backend is fused (a plug-in mode, CUDA)"
    )
    selector: SelectorTelemetry | None = Field(None, description="absent when the flight has no selector (fly --mode)")
    stalled: list[str] = Field([], description="keys of the modes the progress watch holds stalled")
    recovering: str | None = Field(None, description="the flown mode while it descends its cost-to-go after a stall")
    route_fallbacks: dict[str, str] = Field({}, description="mode key -> why its route cannot keep its character")
    vehicle: VehicleStatusOut | None = Field(None, description="link, arming, autopilot mode, battery")
    safety: SafetyOut | None = Field(None, description="the safety layer, when one wraps the vehicle")
    camera: CameraOut | None = Field(None, description="present when the FPV comes from a stream")
    fault_reason: str | None = Field(None, description="flight state fault: the error that stopped the mission loop")
    real_time_factor: float | None = Field(
        None, description="sim time advanced over wall time in the last seconds; None while the loop is not stepping"
    )


# --- the selector's queries and answers -------------------------------------------------------------------


class Decision(BaseModel):
    """One selector query and what came of it: the decision log (/api/decisions, /selector/answer)."""

    t_query: float
    instruction: str
    selector: str
    outcome: str = Field(
        "pending",
        description="pending, ok, or the failure's cause: timeout, http, connection, unparseable, "
        "out_of_range, infeasible, no_match, error; cancelled: the flight ended before the answer",
    )
    index: int | None = None
    key: str | None = None
    reason: str = ""
    latency_s: float | None = None
    t_applied: float | None = Field(None, description="when the answer took effect (t_query + latency)")
    predicted_state: list[float] = Field(default_factory=list, description="[p, v, yaw] the candidates start from")
    available: list[int] = Field(default_factory=list, description="mode indices offered (feasible and enabled)")
    prompt: str = Field(
        "",
        description="the prompt the selector was asked (grounding/prompt.py); empty in the telemetry's "
        "last_decision, GET /api/decisions has it",
    )


class SelectorQuery(BaseModel):
    """A query as it was sent (/selector/query)."""

    t_query: float
    instruction: str
    selector: str
    prompt: str
    available: list[int]
    predicted_state: list[float]
    image_sent: bool
    image_bytes: int
    camera: str | None = Field(None, description="the streamed camera the image came from (--camera)")
    frame_age_s: float | None = Field(None, description="age of the streamed frame when it was sent")


# --- candidates and plans ---------------------------------------------------------------------------------


class Candidate(BaseModel):
    index: int
    key: str
    colour: str
    feasible: bool
    enabled: bool
    stalled: bool = Field(False, description="no progress for planning.stall_s: not offered to the selector")
    points: list[Vec3] = Field(description="world waypoints of the mode's optimal trajectory")


class Plan(BaseModel):
    """One MPPI step of every mode (/plan): the optimal trajectories and their checks."""

    t: float
    modes: list[int] = Field(description="mode index of each row")
    feasible: list[bool]
    stalled: list[bool] = Field([], description="held stalled by the progress watch, by row")
    enabled: list[bool] = Field(description="on the selector's menu, by mode index")
    min_gap: list[float] = Field(description="smallest hull clearance along each trajectory, metres")
    selected: int = Field(description="the mode index being flown")
    compute_ms: float
    points: list[list[Vec3]] = Field(description="each row's states' positions, H+1 of them")


# --- operator commands and events ------------------------------------------------------------------------


class OperatorCommand(BaseModel):
    """Every operator command and its result, refused ones too (/operator/command)."""

    t: float
    command: str = Field(description="start, hold, resume, land, reset, instruction, lock, auto, patch_mode")
    args: dict = Field(default_factory=dict)
    ok: bool
    message: str = ""


class PlannerEvent(BaseModel):
    """A progress-watch or route event: a mode stalled, recovered, or flies a fallback route (a flight result's
    ``events``; the console puts each into its event list as a ConsoleEvent of source ``planner``)."""

    t: float
    kind: Literal["stall", "recovered", "fallback"]
    mode: str
    message: str


class Event(BaseModel):
    """A line of the flight's story (/log): mode switches, holds, selector failures, commands, the outcome."""

    t: float
    level: Literal["info", "warning"] = "info"
    text: str


class ConsoleEvent(BaseModel):
    """One entry of the console's event list (GET /api/events, the page's #events): every source writes this one
    message into the service's one ring buffer (runtime/events.py)."""

    seq: int = Field(description="increases by one per event, over the console's life")
    t: float | None = Field(description="mission time, seconds; None when no mission was loaded")
    wall_time: float = Field(description="when it happened, seconds since the epoch")
    source: str = Field(description="operator | selector | mode | flight | safety | planner | loop | tuning")
    kind: str = Field(description="what happened, within its source: lock, hold, answer, no_match, fault, ...")
    level: Literal["info", "warning", "error"] = "info"
    text: str
    who: str | None = Field(None, description="an operator command's client")


class ModeTime(BaseModel):
    key: str
    time_s: float = Field(description="time flown in the mode")
    sources: list[str] = Field(description="who chose it: selector, lock, initial, fallback, fixed")


class MissionSummary(BaseModel):
    """A mission that ended: what the page's #summary shows."""

    outcome: str
    reason: str = Field("", description="the fault, the contact, the safety layer's reason")
    time_s: float
    path_length_m: float
    avg_speed_mps: float
    min_clearance_m: float | None
    modes: list[ModeTime]
    record: str | None = None


# --- scenes and modes --------------------------------------------------------------------------------------


class SceneInfo(BaseModel):
    name: str
    start: Vec3
    goal: Vec3
    notes: str = ""


class GeomInfo(BaseModel):
    type: int = Field(description="mujoco.mjtGeom")
    name: str = ""
    size: list[float]
    pos: list[float]
    mat: list[float] = Field(description="3x3 world <- geom, row-major")
    vertices: list[list[float]] | None = Field(None, description="a mesh's vertices in the geom frame")


class SceneRecord(SceneInfo):
    """The scene as a record keeps it (/scene/info): what replay rebuilds the world from."""

    path: str = ""
    bounds: list[list[float]]
    geoms: list[GeomInfo]
    camera: dict = Field(description="the camera settings (camera.* of the config)")
    t0_ns: int = Field(0, description="wall time of the flight's t = 0, ns since the epoch")
    extent: list[list[float]] | None = Field(None, description="a scan map's bounds (lo, hi), when flown on one")


class ModeInfo(BaseModel):
    index: int
    key: str
    name: str
    colour: str
    colour_name: str = ""
    description: str
    enabled: bool
    params: dict[str, ParamValue]
    params_schema: dict = Field(default_factory=dict, description="JSON schema of params: ranges and descriptions")


# --- the console -------------------------------------------------------------------------------------------


class SelectorStatus(SelectorTelemetry):
    name: str
    reads_image: bool
    last_decision: Decision | None


class ReplayState(BaseModel):
    """Where a replay is on its record's timeline (vlmppi replay)."""

    file: str
    duration_s: float
    t: float = Field(description="the record time shown, seconds")
    playing: bool
    speed: float = Field(description="replay speed x real time")
    complete: bool = Field(description="false for a record cut short (the process was killed)")


class Telemetry(FlightTelemetry):
    """One snapshot of the mission: what /api/state returns and /ws/telemetry streams."""

    seq: int
    scene: str
    selector: SelectorStatus
    candidates: list[Candidate]
    start: Vec3
    goal: Vec3
    fpv_frame: int = Field(description="id of the latest FPV frame, 0 when none was rendered")
    replay: ReplayState | None = Field(None, description="present when the console replays a record")
    time_scale: float = Field(1.0, description="the pace asked for, x real time (0: as fast as the CPU allows)")
    # the planner's stalls, recoveries and route fallbacks are in the one event list too (source "planner")
    events_seq: int = Field(0, description="seq of the newest console event (GET /api/events?after=...)")
    modes_rev: int = Field(0, description="changes when a mode's menu entry or parameters change (GET /api/modes)")
    summary: MissionSummary | None = Field(None, description="the mission that ended, until the next start or reset")


class Health(BaseModel):
    status: Literal["ok", "fault"] = Field("ok", description="fault (HTTP 503): the mission loop stopped on an error")
    fault_reason: str | None = None
    version: str
    scene: str
    selector: str
    flight_state: FlightState
    time_scale: float
    control_requires_token: bool
    replay: bool = Field(False, description="the console replays a recorded flight; control calls are refused")
    record: str | None = Field(None, description="the MCAP file the current flight is recorded to")
    vehicle: str = Field("sim", description="the vehicle kind: sim, mavlink, ...")


class ConsoleConfig(BaseModel):
    """What the page needs to know about the server it talks to."""

    viser_url: str | None
    control_requires_token: bool
    replay: bool
    clearance_warn_m: float = Field(0.15, description="clearance below this is amber on the page (eps_nom)")
    clearance_danger_m: float = Field(0.05, description="clearance below this is red")
    view_preset: Literal["chase", "top", "free"] | None = Field(
        None, description="the 3D view's camera preset; None when the 3D view is off"
    )


# Requests: unknown fields, NaN/Infinity, strings for numbers and numbers for booleans are all a 422. The limits
# that depend on the running console (mode keys and indices, the instruction's length, bundled scenes, each
# mode's parameters) are put into the OpenAPI document by server/openapi.py, so /openapi.json states them too.


class Request(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class StartRequest(Request):
    scene: str | None = Field(None, max_length=300, description="a bundled scene name; default: the current one")
    start: Position | None = Field(None, description="world x, y, z; inside the map and not in an obstacle")
    goal: Position | None = Field(None, description="world x, y, z; inside the map and not in an obstacle")


class CommandRequest(Request):
    text: str = Field(max_length=2000, description="a new instruction for the selector (not only whitespace)")


class ModeRequest(Request):
    mode: (
        Annotated[str, Strict(), Field(max_length=64)]
        | Annotated[int, Field(ge=0), BeforeValidator(_whole), Strict()]
        | None
    ) = Field(description="a mode key or index to lock, or null for automatic selection")


PatchValue = StrictInteger | Finite | StrictBool | list[Finite]


class ModePatch(Request):
    enabled: StrictBool | None = None
    params: dict[str, PatchValue] | None = Field(
        None, description="guide parameters of the mode, validated against their ranges (e.g. delta_ref_m)"
    )


class TakeoffRequest(Request):
    confirm: StrictBool = Field(False, description="must be true: the drone climbs")
    z_m: Finite | None = Field(None, gt=0, le=50, description="altitude to climb to; default the goal's")


class EmergencyStopRequest(Request):
    confirm: StrictBool = Field(False, description="must be true: the motors stop in the air and the drone falls")


class ReplayControl(Request):
    action: Literal["play", "pause", "seek"]
    t: Finite | None = Field(None, ge=0, description="seek: the record time to show, seconds")
    speed: Finite | None = Field(None, gt=0, le=64, description="replay speed x real time")


class View3dRequest(Request):
    preset: Literal["chase", "top", "free"] = Field(
        description="chase: behind the drone, following it; top: the whole room from above; free: the mouse"
    )


class Ack(BaseModel):
    ok: bool = True
    message: str = ""
    flight_state: FlightState | None = None


class ErrorOut(BaseModel):
    detail: str
    errors: list[dict] = []


MESSAGES: dict[str, type[BaseModel]] = {
    m.__name__: m
    for m in (
        Telemetry,
        FlightTelemetry,
        Decision,
        SelectorQuery,
        Plan,
        OperatorCommand,
        Event,
        ConsoleEvent,
        MissionSummary,
        Health,
        ConsoleConfig,
        ModeInfo,
        SceneInfo,
        SceneRecord,
        StartRequest,
        CommandRequest,
        ModeRequest,
        ModePatch,
        Ack,
        ErrorOut,
        ReplayState,
        ReplayControl,
        PlannerEvent,
        VehicleStatusOut,
        SafetyOut,
        CameraOut,
        TakeoffRequest,
        EmergencyStopRequest,
        View3dRequest,
    )
}


def api_schema() -> dict:
    """JSON schema of every message, for the frontend and other clients (shared/api.schema.json)."""
    from pydantic.json_schema import models_json_schema

    _, top = models_json_schema(
        [(m, "validation") for m in MESSAGES.values()], title="vlmppi messages", ref_template="#/$defs/{model}"
    )
    return top


def api_schema_text() -> str:
    return json.dumps(api_schema(), indent=2, sort_keys=True) + "\n"


def standalone_schema(model: type[BaseModel]) -> dict:
    """The model's JSON schema with every $ref replaced by its definition: one self-contained document
    for a record's channel (readers need not resolve references)."""
    schema = model.model_json_schema()
    defs = schema.pop("$defs", {})

    def inline(node):
        if isinstance(node, dict):
            ref = node.get("$ref")
            if ref is not None:
                rest = {k: v for k, v in node.items() if k != "$ref"}
                return {**inline(copy.deepcopy(defs[ref.rsplit("/", 1)[-1]])), **rest}
            return {k: inline(v) for k, v in node.items()}
        if isinstance(node, list):
            return [inline(v) for v in node]
        return node

    return inline(schema)

"""Every setting of vlmppi as one pydantic tree.

Values come from (highest first): keyword arguments, ``VLMPPI_*`` environment variables
(nested with ``__``, e.g. ``VLMPPI_PLANNING__NUM_SAMPLES=256``), a YAML file
(``config/default.yaml`` unless ``VLMPPI_CONFIG`` names another), then the defaults below.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, create_model, model_validator
from pydantic_settings import BaseSettings, PydanticBaseSettingsSource, SettingsConfigDict, YamlConfigSettingsSource

from . import REPO_ROOT
from .modes import BY_KEY, MODES, ModeParams, load_plugin

Vec4 = tuple[float, float, float, float]


class PhysicsConfig(BaseModel):
    timestep_s: float = Field(0.002, gt=0, description="MuJoCo step (500 Hz)")


class RatesConfig(BaseModel):
    pid_hz: float = Field(50.0, gt=0)
    mppi_hz: float = Field(20.0, gt=0)


class FlightControllerConfig(BaseModel):
    """The controller inside the sim: body-frame velocity -> attitude -> body rates -> thrusts."""

    k_vel: float = Field(4.0, gt=0, description="velocity error -> acceleration [1/s]")
    a_max_xy_mps2: float = Field(5.0, gt=0)
    a_max_z_mps2: float = Field(5.0, gt=0)
    tilt_max_rad: float = Field(0.6, gt=0, lt=1.5)
    k_att: float = Field(12.0, gt=0, description="attitude error -> body rate [1/s]")
    k_yaw: float = Field(3.0, gt=0)
    k_rate: float = Field(25.0, gt=0, description="body-rate error -> angular acceleration [1/s]")


class VehicleConfig(BaseModel):
    mass_kg: float = Field(1.0, gt=0)
    arm_m: float = Field(0.08, gt=0, description="rotor offset along body x and y")
    rotor_radius_m: float = Field(0.045, gt=0)
    max_thrust_per_rotor_n: float = Field(6.0, gt=0)
    yaw_torque_coeff_m: float = Field(0.016, gt=0, description="rotor drag torque / thrust")
    radius_m: float = Field(0.16, gt=0, description="bounding radius used by the planner's J_coll")
    flight_controller: FlightControllerConfig = FlightControllerConfig()


class WorldConfig(BaseModel):
    voxel_m: float = Field(0.1, gt=0, le=0.5)
    padding_m: float = Field(0.5, ge=0, description="grid margin around the scene's geoms")
    cache_dir: Path = Field(Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vlmppi" / "esdf")
    scenes_dir: Path = REPO_ROOT / "scenes"
    map_file: Path | None = Field(
        None,
        description="a scan to build the ESDF from instead of the scene's geoms: a point cloud (PLY, PCD) or a "
        "mesh (OBJ, STL, PLY); `--map FILE`",
    )
    scan_sample_m: float = Field(
        0.03, gt=0, le=0.2, description="a mesh's surfaces are sampled this densely before they are voxelised"
    )


class CollisionConfig(BaseModel):
    hit_cost: float = Field(
        1.0e4, gt=0, description="J_coll per step at or after the drone's radius first reaches an obstacle"
    )
    eps_nom_m: float = Field(0.15, ge=0, description="nominal safety gap beyond the radius")
    w_margin: float = Field(400.0, ge=0, description="weight of the nominal-margin violation (squared)")
    feasible_clearance_m: float = Field(0.0, description="min gap for a candidate to count feasible")
    speed_margin_s: float = Field(
        0.03,
        ge=0,
        le=0.5,
        description="the contact check's hull grows by this times the state's speed: a fast state needs room for "
        "the tracking error (a fast mode that grazed a window frame in its plan touched it in flight)",
    )


class NavConfig(BaseModel):
    """J_nav: progress to the goal, speed limit, heading; shared by all modes."""

    w_goal: float = Field(2.0, ge=0, description="per-step distance-to-goal weight")
    w_terminal: float = Field(10.0, ge=0, description="terminal distance-to-goal weight")
    w_speed: float = Field(100.0, ge=0, description="weight of (|v| - v_max)_+^2")
    w_yaw: float = Field(1.0, ge=0, description="heading towards the goal, 1 - cos(yaw error)")
    w_ctrl: float = Field(0.05, ge=0, description="scale of 1/2 u^T Sigma^-1 u")
    w_arrive: float = Field(2.0, ge=0, description="weight of (1 - phi) |v|^2: arrive slowly inside the slow radius")
    slow_radius_m: float = Field(
        1.5, gt=0, description="J_guide fades to zero inside this horizontal distance to the goal"
    )


class ModesConfigBase(BaseModel):
    """modes.<key>: each registered mode's parameters (its file declares them, with ranges); modes.plugins:
    plug-in files to load first, so that their sections validate too."""

    model_config = ConfigDict(extra="allow")

    plugins: list[Path] = Field(
        default_factory=list, description="mode plug-ins (Python files) to load; `--mode-plugin FILE` adds one"
    )

    @model_validator(mode="before")
    @classmethod
    def _load_plugins(cls, data):
        if isinstance(data, dict):
            for path in data.get("plugins") or []:
                load_plugin(path)
        return data

    @model_validator(mode="after")
    def _plugin_sections(self):
        for key, value in list((self.model_extra or {}).items()):
            mode = BY_KEY.get(key)
            if mode is None:
                raise ValueError(f"modes.{key}: no such mode (is its plug-in in modes.plugins or --mode-plugin?)")
            if not isinstance(value, type(mode).Params):
                self.__pydantic_extra__[key] = type(mode).Params.model_validate(value)
        return self

    def params(self, key: str) -> ModeParams:
        """The parameters of mode ``key``; a plug-in registered after these settings were made has its
        defaults until ``set_params`` (a live edit) stores some. Reading stores nothing: settings passed
        on (to eval's workers) hold no section for a mode that was not configured."""
        value = getattr(self, key, None)
        if value is None:
            mode = BY_KEY.get(key)
            if mode is None:
                raise KeyError(key)
            value = type(mode).Params()
        return value

    def set_params(self, key: str, value: ModeParams) -> None:
        if key in type(self).model_fields:
            setattr(self, key, value)
        else:
            self.__pydantic_extra__[key] = value


# one section per registered mode (the paper's six, known when this module loads; plug-ins as extras)
ModesConfig = create_model(
    "ModesConfig",
    __base__=ModesConfigBase,
    **{m.key: (type(m).Params, Field(default_factory=type(m).Params)) for m in MODES},
)


class RoutesConfig(BaseModel):
    """Each mode's global route and cost-to-go (planning/routes.py): a fast-marching search on the ESDF
    with the mode's preference as traversal cost. Every weight is extra cost per metre of route."""

    enabled: bool = Field(True, description="J_nav reads the mode's cost-to-go and the guides its route")
    cache_dir: Path = Field(Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vlmppi" / "routes")
    w_near: float = Field(1.0, ge=0, description="all modes: ((near_m - gap)_+ / near_m)^2, keep off surfaces")
    near_m: float = Field(0.3, gt=0, description="gap below which w_near starts to count")
    w_alt: float = Field(0.5, ge=0, description="all but high_fly: (z - z_line)^2 per m^2, go round before over")
    w_clear: float = Field(1.5, ge=0, description="safe_center: 1 - min(gap, d_max) / d_max")
    w_offset: float = Field(1.0, ge=0, description="hugs: min((e_lat - s delta_ref)^2, 1) per m^2")
    w_side: float = Field(4.0, ge=0, description="hugs: (-s e_lat)_+ per m on the wrong side of the axis")
    w_high: float = Field(2.0, ge=0, description="high_fly: (z_ref - z)_+^2 per m^2 below the cruise altitude")
    tie_weight: float = Field(
        0.03, ge=0, description="tie rule, all but the hugs: min(e_lat_+, 1 m) per m; near-equal routes keep right"
    )
    w_tube: float = Field(4.0, ge=0, description="cost-to-go field: (dist to the route - tube_m)_+^2 per m^2")
    tube_m: float = Field(0.3, ge=0, description="radius around the route where the cost-to-go adds nothing")
    fallback_side_m: float = Field(0.25, ge=0, description="a hug's route this far on the wrong side counts")
    fallback_length_m: float = Field(0.6, ge=0, description="... over this much route length: fallback")
    fallback_altitude_m: float = Field(0.3, ge=0, description="high_fly: route peaks this far below z_ref_m")


class PlanningConfig(BaseModel):
    backend: Literal["fused", "torch"] = Field(
        "fused",
        description="fused: the compiled CPU kernel (planning/fused, numba); torch: the reference (and the CUDA path)",
    )
    device: str = Field("cpu", description="torch device; 'auto' takes cuda when present (then torch runs)")
    num_samples: int = Field(128, ge=1, description="N per mode")
    horizon: int = Field(32, ge=2, description="H steps")
    dt_s: float = Field(0.1, gt=0, description="planner step")
    temperature: float = Field(6.0, gt=0, description="lambda of eq. 4")
    step_size: float = Field(0.8, gt=0, le=1, description="eta of eq. 3")
    guide_weight: float = Field(1.0, ge=0, description="lambda of the total cost J = J_nav + J_coll + lambda J_guide")
    sigma: Vec4 = Field((1.0, 1.0, 0.6, 0.5), description="exploration std [ax, ay, az, yaw_rate]")
    a_max_mps2: float = Field(3.0, gt=0)
    yaw_rate_max_rps: float = Field(1.5, gt=0)
    bias_gamma: float = Field(0.85, gt=0, lt=1, description="gamma of eq. 11")
    smoothing_window: int = Field(
        9,
        ge=0,
        le=64,
        description="steps of the local fit that smooths each nominal sequence after its update (the "
        "candidates' curls and loops, README; a row whose smoothing would cut into the nominal margin keeps "
        "the update's own sequence); 0 = off",
    )
    smoothing_order: int = Field(
        1, ge=0, le=4, description="degree of that local polynomial fit (1: a local line; 2 straightens less)"
    )
    threads: int = Field(
        1,
        ge=0,
        description="compute threads of the planner and the selector's encoder (torch, numba) per process; "
        "1 lets concurrent vlmppi processes share the cores; 0 = the libraries' own choice",
    )
    nav: NavConfig = NavConfig()
    collision: CollisionConfig = CollisionConfig()
    routes: RoutesConfig = RoutesConfig()
    stall_s: float = Field(4.0, gt=0, description="progress watch: a mode without progress this long is stalled")
    stall_progress_m: float = Field(
        0.25, ge=0, description="progress = decrease of the mode's cost-to-go; less than this in stall_s is none"
    )
    recover_speed_mps: float = Field(0.5, gt=0, description="a stalled flown mode descends its cost-to-go this fast")
    recover_s: float = Field(3.0, gt=0, description="... for this long, then MPPI takes over again")


class ControlConfig(BaseModel):
    kp_pos: float = Field(1.5, ge=0)
    ki_pos: float = Field(0.1, ge=0)
    kd_pos: float = Field(0.05, ge=0)
    kp_yaw: float = Field(2.0, ge=0)
    lookahead_s: float = Field(
        0.25,
        ge=0,
        description="velocity feed-forward taken this far ahead: about 1/k_vel of the flight controller, "
        "to cancel its lag",
    )
    v_cmd_max_mps: float = Field(3.0, gt=0)
    yaw_rate_max_rps: float = Field(1.5, gt=0)
    integral_limit_m_s: float = Field(0.5, ge=0)


class MissionConfig(BaseModel):
    goal_radius_m: float = Field(0.3, gt=0)
    goal_speed_mps: float = Field(0.3, gt=0)
    timeout_s: float = Field(60.0, gt=0)
    land_speed_mps: float = Field(0.35, gt=0, le=0.5, description="safe land: descent speed onto the floor")


class CameraConfig(BaseModel):
    """The FPV camera: pinhole intrinsics and the body -> camera extrinsics (paper III-C)."""

    width: int = Field(640, ge=16, le=4096)
    height: int = Field(480, ge=16, le=4096)
    fx: float = Field(380.0, gt=0, description="focal length, pixels")
    fy: float = Field(380.0, gt=0)
    cx: float = Field(320.0, description="principal point, pixels from the left")
    cy: float = Field(240.0, description="principal point, pixels from the top")
    t_bc_m: tuple[float, float, float] = Field((0.09, 0.0, 0.02), description="camera position in the body frame")
    pitch_deg: float = Field(10.0, ge=-90, le=90, description="camera tilted down by this much from the body x axis")
    near_m: float = Field(0.05, gt=0, description="delta_near: waypoints closer than this (z_c) are not drawn")
    shadows: bool = Field(False, description="render shadows (about 4x slower)")
    line_width_px: int = Field(4, ge=1, le=20, description="overlay polyline width")
    occlusion: bool = Field(
        True,
        description="hide candidates behind nearer surfaces on the selector's image (one depth render per query; "
        "the console's live stream draws them unhidden)",
    )
    max_age_s: float = Field(
        1.0, gt=0, description="a streamed frame older than this is stale: the selector is not asked on it"
    )


class OfflineSelectorConfig(BaseModel):
    latency_s: float = Field(2.5, ge=0, description="synthetic latency applied in sim time")
    min_similarity: float = Field(0.3, ge=-1, le=1, description="below this the instruction fits no mode")


class OpenAISelectorConfig(BaseModel):
    base_url: str = Field(
        "https://api.openai.com/v1", description="any OpenAI-compatible server: vLLM, Ollama, llama.cpp"
    )
    model: str = "gpt-4o-mini"
    api_key: str | None = Field(None, description="or OPENAI_API_KEY; a local server may take any value")
    structured_output: bool = Field(True, description="ask for a JSON schema; off for servers that reject it")
    jpeg_quality: int = Field(85, ge=10, le=100)


class GeminiSelectorConfig(BaseModel):
    model: str = "gemini-2.5-flash"
    api_key: str | None = Field(None, description="or GEMINI_API_KEY")
    base_url: str | None = Field(None, description="override the API endpoint (a proxy or a test server)")
    jpeg_quality: int = Field(85, ge=10, le=100)


class GroundingConfig(BaseModel):
    selector: Literal["offline", "openai", "gemini"] = "offline"
    timeout_s: float = Field(15.0, gt=0, description="a selector answer later than this is a failure")
    requery_s: float = Field(5.0, gt=0, description="ask again this often while the instruction stands")
    max_consecutive_failures: int = Field(3, ge=1, description="then the vehicle holds position")
    instruction_max_chars: int = Field(500, ge=1)
    latency_prior_s: float = Field(2.5, ge=0, description="latency estimate before any answer was measured")
    query_iterations: int = Field(
        8, ge=1, description="MPPI iterations planning the candidates from the predicted state"
    )
    offline: OfflineSelectorConfig = OfflineSelectorConfig()
    openai: OpenAISelectorConfig = OpenAISelectorConfig()
    gemini: GeminiSelectorConfig = GeminiSelectorConfig()


class RecordConfig(BaseModel):
    """Flight records: one MCAP file per flight (fly, serve, eval), Foxglove schemas, crash-safe."""

    enabled: bool = Field(True, description="record every flight; `--no-record` turns it off for one command")
    dir: Path = Field(
        Path("runs"), description="run folders runs/<time>-<scene>/ go here (relative: to the working directory)"
    )
    flush_s: float = Field(1.0, gt=0, le=1.0, description="close the open chunk and flush the file this often")
    jpeg_quality: int = Field(80, ge=10, le=100, description="query overlays encoded for the record")
    fpv_max_mb: float = Field(
        500.0,
        ge=0,
        le=100_000,
        description="a flight's FPV frames stop being recorded past this many MB (~0.25 MB/s while watched; "
        "telemetry, plans and queries go on); 0: none",
    )


class SafetyConfig(BaseModel):
    """The safety layer every vehicle is wrapped in (vehicle/safety.py)."""

    odometry_max_age_s: float = Field(0.3, gt=0, description="odometry older than this: hold")
    link_timeout_s: float = Field(1.0, gt=0, description="nothing heard from the vehicle this long: the link is lost")
    link_lost_land_s: float = Field(
        5.0, ge=0, description="after the link is lost: hold this long, then land and end the flight"
    )
    resume_after_s: float = Field(1.0, ge=0, description="a safety hold ends once its cause has been gone this long")
    ceiling_m: float | None = Field(
        None, description="highest altitude (world z) the drone may fly; None: the map's top less the margin"
    )
    geofence_margin_m: float = Field(0.3, ge=0, description="the fence keeps this far inside the map's bounds")
    geofence_lookahead_s: float = Field(
        0.5, gt=0, description="a velocity that would cross the fence within this time is refused (its outward part)"
    )


class MavlinkConfig(BaseModel):
    """The MAVLink vehicle (PX4 offboard, ArduPilot guided) as a companion computer talks to it."""

    setpoint_hz: float = Field(30.0, ge=20, le=100, description="velocity setpoints streamed this often")
    command_max_age_s: float = Field(
        0.5, gt=0, description="a loop command older than this is replaced by zero velocity (the loop stalled)"
    )
    connect_timeout_s: float = Field(20.0, gt=0, description="wait this long for a heartbeat and odometry")
    ack_timeout_s: float = Field(1.0, gt=0, description="per attempt; a command is sent up to three times")
    source_system: int = Field(1, ge=1, le=255, description="our MAVLink system id (the companion shares the drone's)")
    source_component: int = Field(191, ge=1, le=255, description="MAV_COMP_ID_ONBOARD_COMPUTER")
    takeoff_speed_mps: float = Field(0.6, gt=0, le=3, description="climb rate of `--takeoff`")
    takeoff_timeout_s: float = Field(30.0, gt=0)


class BetaflightConfig(BaseModel):
    """A Betaflight flight controller flown over MSP (--vehicle betaflight | betaflight-sitl): the
    companion-side outer loop (body velocity + yaw rate -> ANGLE-mode sticks), the link and the SITL."""

    connect: str = Field("tcp:127.0.0.1:5761", description="MSP link: tcp:HOST:PORT or a serial device (/dev/ttyACM0)")
    odometry: str = Field(
        "udp:0.0.0.0:14540", description="where MAVLink ODOMETRY arrives (a VIO / LiDAR-odometry bridge)"
    )
    rc_rate_hz: float = Field(50.0, ge=10, le=200, description="MSP_SET_RAW_RC stream and outer-loop rate")
    k_vel: float = Field(3.0, gt=0, description="velocity error -> acceleration [1/s]")
    k_vel_z: float = Field(4.0, gt=0, description="vertical velocity error -> acceleration [1/s]")
    k_hover_i: float = Field(0.25, ge=0, description="hover-throttle estimate: integral of the vertical velocity error")
    hover_throttle: float = Field(0.55, gt=0, lt=1, description="first guess of the hover throttle (0..1)")
    tilt_max_deg: float = Field(25.0, gt=0, le=45, description="largest roll/pitch the outer loop asks for")
    a_max_z_mps2: float = Field(3.0, gt=0)
    roll_pitch_rate_dps: int = Field(300, ge=100, le=1000, description="rates set on the FC (ACTUAL, linear)")
    yaw_rate_dps: int = Field(200, ge=50, le=1000)
    angle_limit_deg: int = Field(45, ge=10, le=80, description="ANGLE mode: full stick = this tilt")
    level_p: int = Field(70, ge=10, le=200, description="ANGLE mode's attitude gain (PID_LEVEL P) set on the FC")
    failsafe_delay_s: float = Field(0.5, ge=0.1, le=20, description="RC loss: sticks held this long (stage 1)")
    failsafe_procedure: Literal["AUTO-LAND", "DROP"] = Field("AUTO-LAND", description="then this (stage 2)")
    failsafe_landing_time_s: int = Field(20, ge=1, le=250, description="AUTO-LAND disarms after this at most")
    link_timeout_s: float = Field(0.5, gt=0, description="no MSP answer for this long: link lost")
    odometry_timeout_s: float = Field(0.3, gt=0, description="no odometry for this long: the outer loop levels out")
    takeoff_speed_mps: float = Field(0.5, gt=0, le=3)
    land_speed_mps: float = Field(0.4, gt=0, le=3)
    persist_setup: bool = Field(False, description="write the setup to the FC's EEPROM (default: RAM only)")
    sitl_binary: Path | None = Field(None, description="the SITL executable; default: the one `make setup` built")
    sitl_boot_timeout_s: float = Field(6.0, gt=0, description="a boot whose PID loop has not run by then is restarted")
    sitl_boot_attempts: int = Field(4, ge=1, le=20)
    sitl_fdm_rate_hz: float = Field(1000.0, ge=500, le=4000, description="physics and FDM packets to the SITL")
    sitl_motor_tau_s: float = Field(0.02, ge=0, description="rotor spin-up time constant in the SITL's physics")
    sitl_odometry_hz: float = Field(100.0, gt=0, le=500, description="ODOMETRY from the SITL's physics")
    sitl_realtime: bool = Field(
        False,
        description="the SITL's simulated time paced to real time (serve sets it); off: stepped by the flight "
        "loop, as fast as physics, firmware and planner allow (fly)",
    )
    sitl_home: tuple[float, float, float] = Field(
        (47.397742, 8.545594, 488.0), description="latitude, longitude, altitude of the SITL's virtual GPS origin"
    )


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="VLMPPI_", env_nested_delimiter="__", extra="forbid")

    physics: PhysicsConfig = PhysicsConfig()
    rates: RatesConfig = RatesConfig()
    vehicle: VehicleConfig = VehicleConfig()
    world: WorldConfig = WorldConfig()
    planning: PlanningConfig = PlanningConfig()
    modes: ModesConfig = Field(default_factory=ModesConfig)
    control: ControlConfig = ControlConfig()
    mission: MissionConfig = MissionConfig()
    camera: CameraConfig = CameraConfig()
    grounding: GroundingConfig = GroundingConfig()
    record: RecordConfig = RecordConfig()
    safety: SafetyConfig = SafetyConfig()
    mavlink: MavlinkConfig = MavlinkConfig()
    betaflight: BetaflightConfig = BetaflightConfig()

    @classmethod
    def settings_customise_sources(
        cls,
        settings_cls: type[BaseSettings],
        init_settings: PydanticBaseSettingsSource,
        env_settings: PydanticBaseSettingsSource,
        dotenv_settings: PydanticBaseSettingsSource,
        file_secret_settings: PydanticBaseSettingsSource,
    ):
        path = Path(os.environ.get("VLMPPI_CONFIG", REPO_ROOT / "config" / "default.yaml"))
        sources = [init_settings, env_settings]
        if path.is_file():
            sources.append(YamlConfigSettingsSource(settings_cls, yaml_file=path))
        return tuple(sources)


MACHINE_PATHS = frozenset({"world.cache_dir", "world.scenes_dir", "record.dir", "planning.routes.cache_dir"})


def settings_yaml(settings: BaseModel, skip: frozenset[str] = frozenset(), prefix: str = "") -> str:
    """The settings as commented YAML (descriptions become comments): how config/default.yaml is made.
    ``skip`` names dotted fields to leave out (paths that belong to one machine)."""
    lines = []
    pad = "  " * prefix.count(".")
    fields = [(name, field.description) for name, field in type(settings).model_fields.items()]
    fields += [(name, None) for name in settings.model_extra or {}]  # plug-in modes' sections
    for name, description in fields:
        if prefix + name in skip:
            continue
        value = getattr(settings, name)
        if description:
            lines.append(f"{pad}# {description}")
        if isinstance(value, BaseModel):
            lines.append(f"{pad}{name}:")
            lines.append(settings_yaml(value, skip, prefix + name + "."))
        else:
            if isinstance(value, Path):
                value = str(value)
            if isinstance(value, list):
                value = [str(v) if isinstance(v, Path) else v for v in value]
            if isinstance(value, tuple):
                value = list(value)
            dumped = yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()
            lines.append(f"{pad}{name}: {dumped}")
    return "\n".join(lines)

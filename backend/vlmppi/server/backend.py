"""What the console's API needs from the mission behind it: the live service (``runtime.service.MissionService``)
and the replay of a record (``runtime.replay.ReplayService``) both are one. The server reads snapshots and
forwards commands; it never reaches past this."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..messages import Decision, ModeInfo, ReplayState, Telemetry


@runtime_checkable
class ConsoleBackend(Protocol):
    settings: object  # vlmppi.config.Settings
    scene: object  # vlmppi.world.Scene
    selector: object  # .name, .reads_image
    camera: object  # vlmppi.grounding.camera.PinholeCamera
    time_scale: float
    vehicle_kind: str  # sim | mavlink | ...

    @property
    def is_replay(self) -> bool: ...

    @property
    def record_path(self) -> str | None:
        """The MCAP file the current flight is recorded to (None: not recording, or a replay)."""

    # reads (any thread)
    def snapshot(self) -> Telemetry:
        """The latest telemetry snapshot."""

    def snapshot_json(self) -> tuple[int, str]:
        """(seq, the latest snapshot as JSON), serialised once for every viewer."""

    def decisions(self) -> list[Decision]: ...

    def mode_info(self, index: int) -> ModeInfo: ...

    def trail(self) -> np.ndarray: ...

    def latest_frame(self) -> tuple[int, bytes | None]: ...

    def wait_frame(self, after: int, timeout: float = 1.0) -> tuple[int, bytes | None]: ...

    def watch(self, delta: int) -> None: ...

    # commands: each returns what the operator is told, or raises a domain error (runtime.service.CommandError,
    # grounding.scheduler.InstructionError, world.scene.SceneError, modes.ModeError, pydantic.ValidationError)
    def start_mission(self, scene: str | None = None, start=None, goal=None) -> str: ...

    def hold(self) -> str: ...

    def resume(self) -> str: ...

    def land(self) -> str: ...

    def reset(self) -> str: ...

    def command(self, text: str) -> str: ...

    def lock_mode(self, mode) -> str | None: ...

    def patch_mode(self, key: str, enabled: bool | None, params: dict | None) -> ModeInfo: ...

    # a real vehicle's own actions (the sim and a replay raise CommandError 409)
    def arm(self) -> str: ...

    def takeoff(self, z_m: float | None, confirm: bool) -> str: ...

    def emergency_stop(self, confirm: bool) -> str: ...

    # the replay's timeline (a live console raises CommandError 404)
    def replay_state(self) -> ReplayState: ...

    def replay_control(self, action: str, t: float | None = None, speed: float | None = None) -> ReplayState: ...

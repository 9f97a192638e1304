"""What the mission loop needs from a vehicle, sim or real."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass
class VehicleState:
    t: float  # seconds, the vehicle's clock
    p: np.ndarray  # (3,) world
    v: np.ndarray  # (3,) world
    yaw: float
    R: np.ndarray  # (3, 3) world <- body

    @property
    def x(self) -> np.ndarray:
        """The planner's state [p, v, yaw]."""
        return np.concatenate([self.p, self.v, [self.yaw]])


@dataclass
class VehicleStatus:
    """What the operator sees of a vehicle besides its state: link, arming, autopilot, battery.

    Fields a vehicle cannot know stay None (the sim has no link, no battery unless simulated)."""

    kind: str  # "sim" | "mavlink" | "betaflight" | "betaflight-sitl"
    armed: bool
    autopilot_mode: str = ""  # as the autopilot names it: "OFFBOARD", "GUIDED", "ANGLE", ...
    link_ok: bool = True
    heartbeat_age_s: float | None = None  # since the last heartbeat (None: no link to watch)
    message_rate_hz: float | None = None  # messages per second received over the link
    odometry_age_s: float | None = None  # since the last state estimate arrived
    battery_v: float | None = None
    battery_pct: float | None = None
    firmware: str = ""  # e.g. "Betaflight 4.6.0 (SITL)", "PX4 v1.15"
    flags: list[str] = field(default_factory=list)  # the flight controller's arming-disable / failsafe flags


class Vehicle(Protocol):
    def state(self) -> VehicleState: ...

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        """Body-frame (heading frame) velocity and yaw rate, held until the next command."""

    def advance(self, dt: float) -> None:
        """Let dt seconds of vehicle time pass (a sim steps physics; a real vehicle waits)."""

    def collided(self) -> bool: ...

    def status(self) -> VehicleStatus: ...

    def close(self) -> None: ...


class RealVehicle(Vehicle, Protocol):
    """A vehicle with motors an operator answers for: the actions the loop never takes by itself.

    Each raises ``VehicleError`` with the autopilot's reason when it is refused. The time a real vehicle's
    ``state().t`` gives is its odometry's (the autopilot's clock), and ``advance(dt)`` waits in wall time.
    Optional, where the autopilot has it: ``resume()`` leaves a hold the safety layer asked for and takes
    commands again (a mode the pilot chose is never overridden)."""

    def arm(self) -> None: ...

    def takeoff(self, z_m: float) -> None:
        """Climb to world altitude z_m where the vehicle is (armed first); returns once the climb has begun."""

    def hold(self) -> None:
        """The autopilot's own position hold (our setpoints stop mattering)."""

    def land(self) -> None:
        """The autopilot's land mode: descend where it is, touch down, disarm."""

    def emergency_stop(self) -> None:
        """Disarm now, in the air too: the motors stop and the drone falls."""


class VehicleError(RuntimeError):
    """A vehicle action refused or failed (no link, the autopilot said no): the message says why."""

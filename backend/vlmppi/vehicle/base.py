"""What the mission loop needs from a vehicle, sim or real."""

from __future__ import annotations

from dataclasses import dataclass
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


class Vehicle(Protocol):
    def state(self) -> VehicleState: ...

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        """Body-frame (heading frame) velocity and yaw rate, held until the next command."""

    def advance(self, dt: float) -> None:
        """Let dt seconds of vehicle time pass (a sim steps physics; a real vehicle waits)."""

    def collided(self) -> bool: ...

"""The companion-side outer loop: the PID's body velocity + yaw rate -> Betaflight ANGLE-mode sticks.

It is the first half of the sim's geometric controller (control/flight_controller.py: velocity error ->
acceleration -> thrust vector), ending where Betaflight takes over: the thrust vector's tilt becomes the
roll/pitch angles ANGLE mode holds (full stick = angle_limit), its length the throttle, the yaw rate the
yaw stick (full stick = the yaw rate set on the FC). The rates are set explicitly and linear (ACTUAL,
centre sensitivity = max rate, no expo), so these maps are exact. The hover throttle is not known in
advance (props, battery sag): an integrator on the vertical velocity error learns it in flight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81


@dataclass
class Sticks:
    roll_us: float  # > 1500 rolls right (right wing down)
    pitch_us: float  # > 1500 pitches nose down (forward)
    yaw_us: float  # > 1500 yaws right (clockwise seen from above)
    throttle_us: float

    def as_list(self) -> list[float]:
        return [self.roll_us, self.pitch_us, self.yaw_us, self.throttle_us]


def centred(throttle_us: float = 1000.0) -> Sticks:
    return Sticks(1500.0, 1500.0, 1500.0, throttle_us)


class AngleOuterLoop:
    def __init__(
        self,
        k_vel: float,
        k_vel_z: float,
        k_hover_i: float,
        hover_throttle: float,
        tilt_max_deg: float,
        a_max_z_mps2: float,
        angle_limit_deg: float,
        yaw_rate_max_dps: float,
    ):
        self.k_vel, self.k_vel_z, self.k_hover_i = k_vel, k_vel_z, k_hover_i
        self.hover = hover_throttle
        self.hover0 = hover_throttle
        # where the learnt hover may go: narrowed around the lift-off throttle once it is known (an
        # integrator free to wander drives a slow vertical oscillation through the loop's delays)
        self.hover_band = (0.08, 0.9)
        self.tilt_max = math.radians(min(tilt_max_deg, angle_limit_deg))
        self.a_max_z = a_max_z_mps2
        self.angle_limit = math.radians(angle_limit_deg)
        self.yaw_rate_max = math.radians(yaw_rate_max_dps)

    @classmethod
    def from_config(cls, cfg, angle_limit_deg: float, yaw_rate_max_dps: float) -> AngleOuterLoop:
        return cls(
            cfg.k_vel,
            cfg.k_vel_z,
            cfg.k_hover_i,
            cfg.hover_throttle,
            cfg.tilt_max_deg,
            cfg.a_max_z_mps2,
            angle_limit_deg,
            yaw_rate_max_dps,
        )

    def sticks(
        self,
        v_cmd_body: np.ndarray,
        yaw_rate_cmd: float,
        v_world: np.ndarray,
        yaw: float,
        dt: float,
        learn: bool = True,
    ) -> Sticks:
        """v_cmd_body: heading frame (x forward, y left, z up), m/s; yaw_rate_cmd: rad/s counter-clockwise."""
        cy, sy = math.cos(yaw), math.sin(yaw)
        # velocity error in the heading frame -> the acceleration we want
        v_h = np.array([cy * v_world[0] + sy * v_world[1], -sy * v_world[0] + cy * v_world[1], v_world[2]])
        e = np.asarray(v_cmd_body, dtype=float) - v_h
        a_fwd, a_left = self.k_vel * e[0], self.k_vel * e[1]
        a_z = float(np.clip(self.k_vel_z * e[2], -self.a_max_z, self.a_max_z))
        if learn and abs(e[2]) < 0.5:  # the small vertical velocity error that remains is the hover's error
            lo, hi = self.hover_band
            self.hover = float(np.clip(self.hover + self.k_hover_i * e[2] * dt, lo, hi))
        # thrust vector (per unit mass) [a_fwd, a_left, g + a_z]; its tilt is the attitude ANGLE mode holds
        up = max(G + a_z, 0.3 * G)
        pitch = math.atan2(a_fwd, up)  # nose down to accelerate forward
        roll = math.atan2(-a_left * math.cos(pitch), up)  # right wing down to accelerate right (a_left < 0)
        tilt = math.hypot(pitch, roll)
        if tilt > self.tilt_max:
            pitch, roll = pitch * self.tilt_max / tilt, roll * self.tilt_max / tilt
        # thrust ~ throttle^2 (a propeller), and tilting spends part of it sideways
        ratio = (up / G) / max(math.cos(pitch) * math.cos(roll), 0.5)
        throttle = float(np.clip(self.hover * math.sqrt(ratio), 0.05, 0.95))
        yaw_stick = float(np.clip(-yaw_rate_cmd / self.yaw_rate_max, -1.0, 1.0))  # stick right = clockwise
        return Sticks(
            roll_us=1500.0 + 500.0 * roll / self.angle_limit,
            pitch_us=1500.0 + 500.0 * pitch / self.angle_limit,
            yaw_us=1500.0 + 500.0 * yaw_stick,
            throttle_us=1000.0 + 1000.0 * throttle,
        )

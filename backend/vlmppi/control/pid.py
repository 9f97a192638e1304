"""Position-yaw PID tracker (50 Hz): follows a time-stamped reference trajectory and outputs
body-frame (heading frame) velocity and yaw-rate commands. It knows a trajectory and a state, not a
simulator, so the same tracker flies any Vehicle."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import ControlConfig


def wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


@dataclass
class Reference:
    """A trajectory of states [p, v, yaw] at times t0 + times[i]."""

    t0: float
    times: np.ndarray  # (M,)
    states: np.ndarray  # (M, 7)

    def sample(self, t: float) -> np.ndarray:
        tau = float(np.clip(t - self.t0, self.times[0], self.times[-1]))
        i = int(np.searchsorted(self.times, tau, side="right")) - 1
        i = min(max(i, 0), len(self.times) - 2)
        f = (tau - self.times[i]) / (self.times[i + 1] - self.times[i])
        a, b = self.states[i], self.states[i + 1]
        out = a + (b - a) * f
        out[6] = a[6] + wrap(b[6] - a[6]) * f
        return out


class PidTracker:
    def __init__(self, cfg: ControlConfig):
        self.cfg = cfg
        self.integral = np.zeros(3)
        self.prev_err: np.ndarray | None = None

    def reset(self) -> None:
        self.integral[:] = 0.0
        self.prev_err = None

    def update(self, t: float, p: np.ndarray, yaw: float, ref: Reference, dt: float) -> tuple[np.ndarray, float]:
        """Velocity command in the heading frame (x forward, y left, z up) and the yaw rate."""
        c = self.cfg
        # position error against the reference now; velocity and heading feed forward from a little
        # ahead, to cover the flight controller's lag (a lookahead on the position error would feed
        # back into the next plan, which starts from the measured state, and run away)
        now = ref.sample(t)
        r = ref.sample(t + c.lookahead_s)
        err = now[0:3] - p
        self.integral = np.clip(self.integral + err * dt, -c.integral_limit_m_s, c.integral_limit_m_s)
        derr = np.zeros(3) if self.prev_err is None else (err - self.prev_err) / dt
        self.prev_err = err
        v_w = r[3:6] + c.kp_pos * err + c.ki_pos * self.integral + c.kd_pos * derr
        n = np.linalg.norm(v_w)
        if n > c.v_cmd_max_mps:
            v_w *= c.v_cmd_max_mps / n
        cy, sy = math.cos(yaw), math.sin(yaw)
        v_b = np.array([cy * v_w[0] + sy * v_w[1], -sy * v_w[0] + cy * v_w[1], v_w[2]])
        yaw_rate = float(np.clip(c.kp_yaw * wrap(r[6] - yaw), -c.yaw_rate_max_rps, c.yaw_rate_max_rps))
        return v_b, yaw_rate

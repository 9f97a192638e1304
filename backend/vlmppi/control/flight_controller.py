"""The flight controller a real quadrotor runs on board, here inside the sim at the physics rate.

Body-frame velocity command (heading frame: x forward, y left, z up) and yaw rate ->
desired acceleration -> thrust vector and attitude (geometric, Lee et al. 2010) -> body rates ->
torques -> the four rotor thrusts through the inverse mixing matrix.
"""

from __future__ import annotations

import math

import numpy as np

from ..config import FlightControllerConfig

G = 9.81


def _vee(m: np.ndarray) -> np.ndarray:
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def yaw_of(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


class FlightController:
    def __init__(
        self,
        cfg: FlightControllerConfig,
        mass_kg: float,
        inertia: np.ndarray,
        mixing: np.ndarray,
        max_thrust_per_rotor_n: float,
    ):
        self.cfg = cfg
        self.m = mass_kg
        self.J = np.asarray(inertia, dtype=float)
        self.mix_inv = np.linalg.inv(mixing)
        self.f_max = max_thrust_per_rotor_n
        self.yaw_sp: float | None = None

    def reset(self) -> None:
        self.yaw_sp = None

    def thrusts(
        self,
        R: np.ndarray,
        omega_body: np.ndarray,
        v_world: np.ndarray,
        v_cmd_body: np.ndarray,
        yaw_rate_cmd: float,
        dt: float,
    ) -> np.ndarray:
        c = self.cfg
        yaw = yaw_of(R)
        if self.yaw_sp is None:
            self.yaw_sp = yaw
        # yaw setpoint integrates the commanded rate, kept close to the actual heading
        self.yaw_sp += yaw_rate_cmd * dt
        err = math.atan2(math.sin(self.yaw_sp - yaw), math.cos(self.yaw_sp - yaw))
        if abs(err) > 0.5:
            self.yaw_sp = yaw + math.copysign(0.5, err)
        cy, sy = math.cos(yaw), math.sin(yaw)
        vcx, vcy, vcz = v_cmd_body
        v_cmd = np.array([cy * vcx - sy * vcy, sy * vcx + cy * vcy, vcz])
        a = c.k_vel * (v_cmd - v_world)
        axy = math.hypot(a[0], a[1])
        if axy > c.a_max_xy_mps2:
            a[0:2] *= c.a_max_xy_mps2 / axy
        a[2] = min(max(a[2], -c.a_max_z_mps2), c.a_max_z_mps2)
        F = self.m * (a + np.array([0.0, 0.0, G]))
        F[2] = max(F[2], 0.1 * self.m * G)
        # tilt limit: shrink the horizontal part
        fxy = math.hypot(F[0], F[1])
        fxy_max = F[2] * math.tan(c.tilt_max_rad)
        if fxy > fxy_max:
            F[0:2] *= fxy_max / fxy
        b3 = F / np.linalg.norm(F)
        b1c = np.array([math.cos(self.yaw_sp), math.sin(self.yaw_sp), 0.0])
        b2 = np.cross(b3, b1c)
        b2 /= np.linalg.norm(b2)
        b1 = np.cross(b2, b3)
        Rd = np.column_stack([b1, b2, b3])
        thrust = float(F @ R[:, 2])
        e_R = 0.5 * _vee(Rd.T @ R - R.T @ Rd)
        k = np.array([c.k_att, c.k_att, c.k_yaw])
        omega_d = -k * e_R + R.T @ np.array([0.0, 0.0, yaw_rate_cmd])
        alpha = c.k_rate * (omega_d - omega_body)
        tau = self.J * alpha + np.cross(omega_body, self.J * omega_body)
        f = self.mix_inv @ np.array([thrust, tau[0], tau[1], tau[2]])
        return np.clip(f, 0.0, self.f_max)

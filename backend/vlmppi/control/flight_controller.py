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
        self._mix_inv = self.mix_inv.tolist()
        self._J = self.J.ravel().tolist()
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
        """The four rotor thrusts. Runs at the physics rate (500 Hz), so it is written in plain floats:
        numpy's per-call overhead on 3-vectors (cross, norm, column_stack) took most of a headless
        flight's wall time."""
        c = self.cfg
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = np.asarray(R, dtype=float).ravel().tolist()
        wx, wy, wz = np.asarray(omega_body, dtype=float).tolist()
        vx, vy, vz = np.asarray(v_world, dtype=float).tolist()
        vcx, vcy, vcz = np.asarray(v_cmd_body, dtype=float).tolist()
        yaw = math.atan2(r10, r00)
        if self.yaw_sp is None:
            self.yaw_sp = yaw
        # yaw setpoint integrates the commanded rate, kept close to the actual heading
        self.yaw_sp += yaw_rate_cmd * dt
        err = math.atan2(math.sin(self.yaw_sp - yaw), math.cos(self.yaw_sp - yaw))
        if abs(err) > 0.5:
            self.yaw_sp = yaw + math.copysign(0.5, err)
        cy, sy = math.cos(yaw), math.sin(yaw)
        ax = c.k_vel * (cy * vcx - sy * vcy - vx)
        ay = c.k_vel * (sy * vcx + cy * vcy - vy)
        az = c.k_vel * (vcz - vz)
        axy = math.hypot(ax, ay)
        if axy > c.a_max_xy_mps2:
            ax, ay = ax * c.a_max_xy_mps2 / axy, ay * c.a_max_xy_mps2 / axy
        az = min(max(az, -c.a_max_z_mps2), c.a_max_z_mps2)
        fx, fy, fz = self.m * ax, self.m * ay, max(self.m * (az + G), 0.1 * self.m * G)
        # tilt limit: shrink the horizontal part
        fxy = math.hypot(fx, fy)
        fxy_max = fz * math.tan(c.tilt_max_rad)
        if fxy > fxy_max:
            fx, fy = fx * fxy_max / fxy, fy * fxy_max / fxy
        n = math.sqrt(fx * fx + fy * fy + fz * fz)
        b3 = (fx / n, fy / n, fz / n)
        b1c = (math.cos(self.yaw_sp), math.sin(self.yaw_sp), 0.0)
        b2 = _cross(b3, b1c)
        n2 = math.sqrt(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2])
        b2 = (b2[0] / n2, b2[1] / n2, b2[2] / n2)
        b1 = _cross(b2, b3)
        thrust = fx * r02 + fy * r12 + fz * r22
        # e_R = 1/2 vee(Rd^T R - R^T Rd), Rd = [b1 b2 b3]: M_ij = b_i . (column j of R)
        cols = ((r00, r10, r20), (r01, r11, r21), (r02, r12, r22))
        M = [[_dot(b, col) for col in cols] for b in (b1, b2, b3)]
        e_R = (0.5 * (M[2][1] - M[1][2]), 0.5 * (M[0][2] - M[2][0]), 0.5 * (M[1][0] - M[0][1]))
        k = (c.k_att, c.k_att, c.k_yaw)
        z_body = (r20 * yaw_rate_cmd, r21 * yaw_rate_cmd, r22 * yaw_rate_cmd)  # R^T (0, 0, yaw rate)
        omega = (wx, wy, wz)
        alpha = [c.k_rate * (-k[i] * e_R[i] + z_body[i] - omega[i]) for i in range(3)]
        J = self._J
        Jw = (J[0] * wx, J[1] * wy, J[2] * wz)
        gyro = _cross(omega, Jw)
        tau = (J[0] * alpha[0] + gyro[0], J[1] * alpha[1] + gyro[1], J[2] * alpha[2] + gyro[2])
        wrench = (thrust, tau[0], tau[1], tau[2])
        f_max = self.f_max
        return np.array([min(max(_dot4(row, wrench), 0.0), f_max) for row in self._mix_inv])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _dot4(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]

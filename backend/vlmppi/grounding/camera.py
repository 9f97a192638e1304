"""Pinhole camera model and the projection of eq. 12-14: world -> body -> camera -> pixels."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import CameraConfig


def rotation_camera_from_body(pitch_deg: float) -> np.ndarray:
    """R_CB: body (x forward, y left, z up) -> optical frame (z forward, x right, y down), with the
    camera pitched down by pitch_deg about the body y axis."""
    base = np.array(
        [
            [0.0, -1.0, 0.0],  # x_c = -y_b (right)
            [0.0, 0.0, -1.0],  # y_c = -z_b (down)
            [1.0, 0.0, 0.0],
        ]
    )  # z_c = x_b (forward)
    a = math.radians(pitch_deg)
    # pitching the camera down = rotating it about body +y by +a (nose down)
    r_pitch = np.array([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0], [-math.sin(a), 0.0, math.cos(a)]])
    # a camera rotated by r_pitch in the body frame: p_C = base @ r_pitch^T @ p_B
    return base @ r_pitch.T


@dataclass(frozen=True)
class PinholeCamera:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    R_CB: np.ndarray  # (3, 3) body -> camera optical frame
    t_BC: np.ndarray  # (3,) camera position in the body frame
    near_m: float = 0.05

    @classmethod
    def from_config(cls, c: CameraConfig) -> PinholeCamera:
        return cls(
            width=c.width,
            height=c.height,
            fx=c.fx,
            fy=c.fy,
            cx=c.cx,
            cy=c.cy,
            R_CB=rotation_camera_from_body(c.pitch_deg),
            t_BC=np.array(c.t_bc_m, dtype=float),
            near_m=c.near_m,
        )


def to_camera(points_w: np.ndarray, R_WB: np.ndarray, t_WB: np.ndarray, cam: PinholeCamera) -> np.ndarray:
    """World points (M, 3) in the camera's optical frame: eq. 12 then eq. 13."""
    p_b = (np.asarray(points_w, dtype=float) - t_WB) @ R_WB  # row-wise R_WB^T (p - t)
    return (p_b - cam.t_BC) @ cam.R_CB.T


def project_to_pixels(
    points_w: np.ndarray, R_WB: np.ndarray, t_WB: np.ndarray, cam: PinholeCamera
) -> tuple[np.ndarray, np.ndarray]:
    """Pixels (M, 2) of world points (M, 3) and a mask of the valid ones.

    p_B = R_WB^T (p_W - t_WB)             (eq. 12)
    p_C = R_CB (p_B - t_BC)               (eq. 13)
    u = fx x_c / z_c + cx, v = fy y_c / z_c + cy   (eq. 14)
    valid: z_c > delta_near and (u, v) inside the image.
    """
    p_c = to_camera(points_w, R_WB, t_WB, cam)
    z = p_c[:, 2]
    in_front = z > cam.near_m
    zs = np.where(in_front, z, 1.0)
    uv = np.stack([cam.fx * p_c[:, 0] / zs + cam.cx, cam.fy * p_c[:, 1] / zs + cam.cy], axis=1)
    inside = (uv[:, 0] >= 0) & (uv[:, 0] <= cam.width - 1) & (uv[:, 1] >= 0) & (uv[:, 1] <= cam.height - 1)
    return uv, in_front & inside

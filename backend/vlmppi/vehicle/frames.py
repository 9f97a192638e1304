"""Wire frames <-> ours, in one place.

Autopilots (PX4, ArduPilot, Betaflight's SITL) speak NED in the world (x north, y east, z down) and FRD in
the body (x forward, y right, z down). Inside vlmppi the world is x forward, y left, z up and the body
x forward, y left, z up (FLU). The local NED frame's north is taken as our world x, so both conversions
are the same flip F = diag(1, -1, -1), an involution: applying it twice gives the vector back.
A rotation world <- body converts as F R F, and a heading (yaw about z) changes sign.
"""

from __future__ import annotations

import math

import numpy as np

FLIP = np.diag([1.0, -1.0, -1.0])


def ned_to_world(v_ned) -> np.ndarray:
    """A position, velocity or acceleration in local NED -> our world frame (and back: the same flip)."""
    v = np.asarray(v_ned, dtype=float)
    return v * np.array([1.0, -1.0, -1.0])


world_to_ned = ned_to_world


def frd_to_body(v_frd) -> np.ndarray:
    """A body-frame vector (velocity, angular rate, specific force) in FRD -> FLU (and back)."""
    v = np.asarray(v_frd, dtype=float)
    return v * np.array([1.0, -1.0, -1.0])


body_to_frd = frd_to_body


def yaw_ned_to_world(yaw_ned: float) -> float:
    """Heading clockwise from north (NED) -> counter-clockwise from our x (and back)."""
    return math.atan2(-math.sin(yaw_ned), math.cos(yaw_ned))


yaw_world_to_ned = yaw_ned_to_world


def rotation_ned_frd_to_world_flu(R_ned_frd) -> np.ndarray:
    """R (NED <- FRD) -> R (world <- FLU): F R F."""
    return FLIP @ np.asarray(R_ned_frd, dtype=float) @ FLIP


rotation_world_flu_to_ned_frd = rotation_ned_frd_to_world_flu


def quat_wxyz_to_matrix(q) -> np.ndarray:
    """A unit quaternion [w, x, y, z] (MAVLink's and Betaflight's order) as a rotation matrix."""
    w, x, y, z = (float(a) for a in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n < 1e-9:
        raise ValueError("zero quaternion")
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat_wxyz(R) -> np.ndarray:
    """A rotation matrix as a unit quaternion [w, x, y, z] with w >= 0 (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q if q[0] >= 0 else -q


def quat_ned_frd_to_world_flu(q_wxyz) -> np.ndarray:
    """An attitude quaternion NED <- FRD (wire) -> world <- FLU (ours), as [w, x, y, z]; and back."""
    return matrix_to_quat_wxyz(rotation_ned_frd_to_world_flu(quat_wxyz_to_matrix(q_wxyz)))


quat_world_flu_to_ned_frd = quat_ned_frd_to_world_flu


def world_to_enu(v_world) -> np.ndarray:
    """Our world (x north, y west, z up) -> ENU (east, north, up): GPS-style velocity (the SITL's virtual
    GPS takes its velocity this way)."""
    v = np.asarray(v_world, dtype=float)
    return np.array([-v[1], v[0], v[2]])


def enu_to_world(v_enu) -> np.ndarray:
    v = np.asarray(v_enu, dtype=float)
    return np.array([v[1], -v[0], v[2]])

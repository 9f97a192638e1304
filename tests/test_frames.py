"""Wire frames (NED/FRD) <-> ours (world x forward/y left/z up, body FLU): vehicle/frames.py."""

import math

import numpy as np

from vlmppi.control.flight_controller import yaw_of
from vlmppi.vehicle import frames


def _rot_z(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def test_positions_and_velocities():
    # 2 m north, 1 m east, 1.5 m up (z_ned = -1.5) is 2 m forward, 1 m to the RIGHT (y = -1), 1.5 m up
    assert np.allclose(frames.ned_to_world([2.0, 1.0, -1.5]), [2.0, -1.0, 1.5])
    assert np.allclose(frames.world_to_ned(frames.ned_to_world([0.3, -0.2, 0.7])), [0.3, -0.2, 0.7])
    # body: forward and to the right at 1 m/s each, climbing 0.5 m/s (FRD z = -0.5) -> FLU (1, -1, 0.5)
    assert np.allclose(frames.frd_to_body([1.0, 1.0, -0.5]), [1.0, -1.0, 0.5])


def test_headings():
    # heading east (90 deg clockwise from north) is -90 deg in our counter-clockwise world
    assert math.isclose(frames.yaw_ned_to_world(math.pi / 2), -math.pi / 2)
    for yaw in np.linspace(-3.1, 3.1, 13):
        assert math.isclose(frames.yaw_world_to_ned(frames.yaw_ned_to_world(yaw)), yaw, abs_tol=1e-12)


def test_attitude_matches_heading_and_round_trips():
    # an autopilot yawed 30 deg east of north, level: our R is a rotation of -30 deg about z
    q_ned = np.array([math.cos(math.radians(15)), 0.0, 0.0, math.sin(math.radians(15))])
    R = frames.quat_wxyz_to_matrix(frames.quat_ned_frd_to_world_flu(q_ned))
    assert np.allclose(R, _rot_z(math.radians(-30)), atol=1e-12)
    assert math.isclose(yaw_of(R), math.radians(-30), abs_tol=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q = q if q[0] >= 0 else -q
        back = frames.quat_world_flu_to_ned_frd(frames.quat_ned_frd_to_world_flu(q))
        assert np.allclose(back, q, atol=1e-9)
        assert np.allclose(frames.matrix_to_quat_wxyz(frames.quat_wxyz_to_matrix(q)), q, atol=1e-9)


def test_body_vector_rotates_consistently():
    # a body vector mapped to the world on the wire, then converted, equals converting first
    rng = np.random.default_rng(1)
    q = rng.normal(size=4)
    R_ned = frames.quat_wxyz_to_matrix(q)
    v_frd = rng.normal(size=3)
    R_world = frames.rotation_ned_frd_to_world_flu(R_ned)
    assert np.allclose(frames.ned_to_world(R_ned @ v_frd), R_world @ frames.frd_to_body(v_frd))

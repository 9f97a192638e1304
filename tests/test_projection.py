"""Projection (eq. 12-14) by hand and against MuJoCo's own rendering of the FPV camera."""

import math

import numpy as np
import pytest

from vlmppi.config import CameraConfig, Settings
from vlmppi.grounding.camera import PinholeCamera, project_to_pixels, rotation_camera_from_body


def level_camera(**kw):
    c = CameraConfig(pitch_deg=0.0, t_bc_m=(0.0, 0.0, 0.0), **kw)
    return PinholeCamera.from_config(c)


def test_point_on_the_optical_axis_lands_on_the_principal_point():
    cam = level_camera(cx=300.0, cy=250.0)
    uv, ok = project_to_pixels(np.array([[5.0, 0.0, 0.0]]), np.eye(3), np.zeros(3), cam)
    assert ok[0] and uv[0] == pytest.approx([300.0, 250.0])


def test_behind_near_and_outside_points_are_dropped():
    cam = level_camera()
    pts = np.array([[-2.0, 0, 0], [0.04, 0, 0], [0.06, 0, 0], [1.0, 5.0, 0], [1.0, 0, -5.0], [2.0, 0.5, 0.2]])
    _, ok = project_to_pixels(pts, np.eye(3), np.zeros(3), cam)
    assert ok.tolist() == [False, False, True, False, False, True]


def test_known_pose_gives_hand_computed_pixels():
    """Drone at (1, 2, 1) facing +y (yaw 90 deg), camera 0.1 m ahead and pitched 30 deg down."""
    cam = PinholeCamera.from_config(
        CameraConfig(fx=400, fy=400, cx=320, cy=240, t_bc_m=(0.1, 0.0, 0.0), pitch_deg=30.0)
    )
    yaw = math.pi / 2
    R_WB = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    t_WB = np.array([1.0, 2.0, 1.0])
    p_w = np.array([[0.5, 4.1, 0.3]])
    # by hand: body frame = (forward, left, up) = (y - 2, -(x - 1), z - 1) = (2.1, 0.5, -0.7)
    # minus the camera offset (0.1, 0, 0) -> (2.0, 0.5, -0.7); pitched down 30 deg:
    # z_c = 2.0 cos30 + 0.7 sin30 = 2.0821, y_c (down) = 0.7 cos30 - 2.0 sin30 = -0.3938, x_c = -0.5
    zc, yc, xc = 2.0 * math.cos(math.radians(30)) + 0.7 * 0.5, 0.7 * math.cos(math.radians(30)) - 1.0, -0.5
    uv, ok = project_to_pixels(p_w, R_WB, t_WB, cam)
    assert ok[0]
    assert uv[0] == pytest.approx([400 * xc / zc + 320, 400 * yc / zc + 240], abs=1e-9)


def test_rotation_is_proper():
    R = rotation_camera_from_body(17.0)
    assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)


@pytest.mark.parametrize("cam_kw", [{}, {"cx": 350.0, "cy": 220.0, "fx": 420.0, "fy": 400.0, "pitch_deg": 25.0}])
def test_projection_matches_mujocos_rendering(tmp_path, cam_kw):
    """A red ball rendered by MuJoCo's FPV camera appears where project_to_pixels puts its centre."""
    from vlmppi.sim.vehicle import MujocoVehicle
    from vlmppi.world import load_scene

    path = tmp_path / "ball.xml"
    path.write_text(
        '<mujoco><visual><headlight ambient="0.8 0.8 0.8"/></visual><worldbody>'
        '<geom type="plane" size="9 9 .1" rgba=".4 .4 .4 1"/>'
        '<geom name="ball" type="sphere" size="0.06" pos="3 0.6 1.1" rgba="1 0 0 1" contype="0" conaffinity="0"/>'
        "</worldbody></mujoco>"
    )
    settings = Settings(camera=CameraConfig(**cam_kw))
    scene = load_scene(str(path), settings.world.scenes_dir, start="0,0,1.5", goal="4,0,1.5")
    veh = MujocoVehicle(scene, settings, yaw=0.2)
    img = veh.render_fpv().astype(int)
    veh.close()
    red = (img[..., 0] > 120) & (img[..., 0] > 2 * img[..., 1]) & (img[..., 0] > 2 * img[..., 2])
    ys, xs = np.nonzero(red)
    assert len(xs) > 20
    st = veh.state()
    cam = PinholeCamera.from_config(settings.camera)
    uv, ok = project_to_pixels(np.array([[3.0, 0.6, 1.1]]), st.R, st.p, cam)
    assert ok[0]
    assert xs.mean() == pytest.approx(uv[0, 0], abs=1.5) and ys.mean() == pytest.approx(uv[0, 1], abs=1.5)

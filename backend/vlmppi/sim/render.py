"""Headless FPV rendering of the drone's camera (EGL or OSMesa; shadows off unless asked)."""

from __future__ import annotations

import mujoco
import numpy as np

from ..config import CameraConfig


def configure_camera(cam: mujoco.MjsCamera, c: CameraConfig, R_CB: np.ndarray) -> None:
    """Place and shape the MuJoCo camera so that it renders what our pinhole model projects.

    MuJoCo's camera looks down its -z axis with +y up; our optical frame looks down +z with +y down.
    """
    R_BC = R_CB.T  # columns: the optical axes in the body frame
    x_axis, y_down = R_BC[:, 0], R_BC[:, 1]
    cam.pos = list(map(float, c.t_bc_m))
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = [*map(float, x_axis), *map(float, -y_down)]
    # intrinsics in pixels: one pixel = 10 um on a sensor of the image's size
    pixel = 1e-5
    cam.resolution = [c.width, c.height]
    cam.sensor_size = [c.width * pixel, c.height * pixel]
    cam.focal_pixel = [c.fx, c.fy]
    # MuJoCo's principal offset is measured from the image centre with the opposite sign of ours
    cam.principal_pixel = [c.width / 2 - c.cx, c.height / 2 - c.cy]


class FpvRenderer:
    """Renders one named camera; create and use it on one thread (the GL context belongs to it)."""

    def __init__(self, model: mujoco.MjModel, camera: str, width: int, height: int, shadows: bool = False):
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.camera = camera
        self.shadows = shadows

    def render(self, data: mujoco.MjData) -> np.ndarray:
        self.renderer.update_scene(data, camera=self.camera)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(self.shadows)
        return self.renderer.render().copy()

    def render_depth(self, data: mujoco.MjData) -> np.ndarray:
        """Depth (H, W) in metres along the optical axis (MuJoCo linearises the depth buffer)."""
        self.renderer.update_scene(data, camera=self.camera)
        self.renderer.enable_depth_rendering()
        try:
            return self.renderer.render().copy()
        finally:
            self.renderer.disable_depth_rendering()

    def close(self) -> None:
        self.renderer.close()

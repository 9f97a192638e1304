"""Render a picture of a bundled scene from above and behind the start (the picture in scenes/NAME/).

    .venv/bin/python examples/render_scene_picture.py apartment scenes/apartment/picture.png

Shows: building a scene with the drone attached and rendering it headless with MuJoCo's free camera.
"""

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: it picks its GL backend then
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

import mujoco
import numpy as np
from PIL import Image

from vlmppi.config import Settings
from vlmppi.sim.vehicle import MujocoVehicle
from vlmppi.world import load_scene


def render(scene_name: str, out: str, width: int = 960, height: int = 540) -> None:
    s = Settings()
    scene = load_scene(scene_name, s.world.scenes_dir)
    veh = MujocoVehicle(scene, s)
    m = scene.mission
    model = veh.model
    model.vis.global_.offwidth, model.vis.global_.offheight = width, height
    r = mujoco.Renderer(model, height=height, width=width)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = 0.5 * (m.start + m.goal)
    cam.distance = 1.25 * float(np.linalg.norm(m.goal - m.start))
    cam.azimuth = float(np.degrees(np.arctan2(m.n_long[1], m.n_long[0]))) - 35.0
    cam.elevation = -50.0
    r.update_scene(veh.data, camera=cam)
    Image.fromarray(r.render()).save(out)
    r.close()
    veh.close()


if __name__ == "__main__":
    render(sys.argv[1] if len(sys.argv) > 1 else "apartment", sys.argv[2] if len(sys.argv) > 2 else "scene.png")

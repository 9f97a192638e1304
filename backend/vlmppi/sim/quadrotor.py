"""A ~1 kg X-quadrotor with four rotor thrust actuators, attached to any scene with MjSpec.

The rotors are site actuators whose gear carries both the thrust (along the body z axis) and the
rotor drag torque about it (alternating sign), so the four thrusts produce collective thrust, roll,
pitch and yaw moments exactly as the mixing matrix below says.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..config import Settings, VehicleConfig
from ..world.geometry import quat_wxyz, yaw_matrix
from ..world.scene import Scene, load_spec

DRONE_PREFIX = "drone/"
# rotor i at (sx * arm, sy * arm), spinning with yaw-torque sign sz
ROTORS = ((1, -1, 1), (1, 1, -1), (-1, 1, 1), (-1, -1, -1))  # front-right, front-left, back-left, back-right


def drone_spec(v: VehicleConfig) -> mujoco.MjSpec:
    core_mass = v.mass_kg * 0.8
    rotor_mass = v.mass_kg * 0.05
    a, rr = v.arm_m, v.rotor_radius_m
    rotors = []
    for i, (sx, sy, _spin) in enumerate(ROTORS):
        x, y = sx * a, sy * a
        rotors.append(
            f'<geom name="rotor{i}" type="cylinder" size="{rr} 0.008" pos="{x} {y} 0.02" mass="{rotor_mass}" '
            f'rgba="0.15 0.15 0.15 0.9"/>'
            f'<geom name="arm{i}" type="capsule" fromto="0 0 0 {x} {y} 0.01" size="0.008" mass="0" '
            f'contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>'
            f'<site name="rotor{i}" pos="{x} {y} 0.02"/>'
        )
    acts = "".join(
        f'<motor name="thrust{i}" site="rotor{i}" gear="0 0 1 0 0 {sz * v.yaw_torque_coeff_m}" '
        f'ctrllimited="true" ctrlrange="0 {v.max_thrust_per_rotor_n}"/>'
        for i, (_, _, sz) in enumerate(ROTORS)
    )
    xml = f"""
<mujoco model="quadrotor">
  <worldbody>
    <body name="body" pos="0 0 0">
      <freejoint name="root"/>
      <geom name="core" type="box" size="0.06 0.04 0.025" mass="{core_mass}" rgba="0.85 0.2 0.1 1"/>
      <geom name="camera_pod" type="sphere" size="0.018" pos="0.065 0 0" mass="0" rgba="0.05 0.05 0.05 1"/>
      {"".join(rotors)}
      <site name="imu" pos="0 0 0"/>
      <camera name="fpv" pos="0.09 0 0.02" xyaxes="0 -1 0 0 0 1"/>
    </body>
  </worldbody>
  <actuator>{acts}</actuator>
</mujoco>"""
    return mujoco.MjSpec.from_string(xml)


@dataclass
class SimModel:
    model: mujoco.MjModel
    body_id: int
    drone_geom_ids: np.ndarray
    qpos_adr: int
    qvel_adr: int
    actuator_ids: np.ndarray


def build_sim_model(scene: Scene, settings: Settings, start: np.ndarray, yaw: float) -> SimModel:
    """The scene's MJCF (read, never written) with the drone attached at ``start``, physics at 500 Hz."""
    spec = load_spec(scene.path)
    spec.option.timestep = settings.physics.timestep_s
    child = drone_spec(settings.vehicle)
    from ..grounding.camera import rotation_camera_from_body
    from .render import configure_camera

    configure_camera(child.camera("fpv"), settings.camera, rotation_camera_from_body(settings.camera.pitch_deg))
    quat = quat_wxyz(yaw_matrix(yaw))  # MuJoCo's order, like viser's
    frame = spec.worldbody.add_frame(pos=list(map(float, start)), quat=list(quat))
    spec.attach(child, prefix=DRONE_PREFIX, frame=frame)
    if not spec.lights:
        spec.worldbody.add_light(
            name="vlmppi_sun", pos=[0, 0, 10], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
        )
    model = spec.compile()
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, DRONE_PREFIX + "body")
    geoms = np.nonzero(model.geom_bodyid == bid)[0]
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, DRONE_PREFIX + "root")
    acts = np.array(
        [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{DRONE_PREFIX}thrust{i}") for i in range(4)]
    )
    return SimModel(
        model=model,
        body_id=bid,
        drone_geom_ids=geoms,
        qpos_adr=int(model.jnt_qposadr[jid]),
        qvel_adr=int(model.jnt_dofadr[jid]),
        actuator_ids=acts,
    )


def mixing_matrix(v: VehicleConfig) -> np.ndarray:
    """[T, tau_x, tau_y, tau_z] = M @ f for the four rotor thrusts f."""
    a, c = v.arm_m, v.yaw_torque_coeff_m
    M = np.zeros((4, 4))
    for i, (sx, sy, sz) in enumerate(ROTORS):
        M[:, i] = [1.0, sy * a, -sx * a, sz * c]
    return M

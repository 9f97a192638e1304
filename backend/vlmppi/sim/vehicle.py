"""The MuJoCo quadrotor as a Vehicle: physics at 500 Hz with the flight controller each step."""

from __future__ import annotations

import mujoco
import numpy as np

from ..config import Settings
from ..control.flight_controller import FlightController, yaw_of
from ..vehicle.base import VehicleState, VehicleStatus
from ..world.scene import Scene
from .quadrotor import DRONE_PREFIX, build_sim_model, mixing_matrix


class MujocoVehicle:
    def __init__(self, scene: Scene, settings: Settings, start: np.ndarray | None = None, yaw: float = 0.0):
        self.settings = settings
        start = scene.mission.start if start is None else start
        self.sim = build_sim_model(scene, settings, start, yaw)
        self.model = self.sim.model
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        v = settings.vehicle
        inertia = np.array(self.model.body_inertia[self.sim.body_id])
        mass = float(self.model.body_subtreemass[self.sim.body_id])
        self.fc = FlightController(v.flight_controller, mass, inertia, mixing_matrix(v), v.max_thrust_per_rotor_n)
        self.dt = float(self.model.opt.timestep)
        self._cmd_v = np.zeros(3)
        self._cmd_r = 0.0
        self._drone_geoms = set(int(g) for g in self.sim.drone_geom_ids)
        self._collided = False
        self.contact_geom: str | None = None
        self._touchdown_z: float | None = None  # landing: floor contacts below this height are a touchdown
        self.touched_down = False
        self._renderer = None
        hover = mass * 9.81 / 4
        self.data.ctrl[self.sim.actuator_ids] = hover

    def state(self) -> VehicleState:
        qa, va = self.sim.qpos_adr, self.sim.qvel_adr
        p = np.array(self.data.qpos[qa : qa + 3])
        v = np.array(self.data.qvel[va : va + 3])
        R = np.array(self.data.xmat[self.sim.body_id]).reshape(3, 3)
        return VehicleState(t=float(self.data.time), p=p, v=v, yaw=yaw_of(R), R=R)

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        self._cmd_v = np.asarray(v_body, dtype=float)
        self._cmd_r = float(yaw_rate)

    def _physics_step(self) -> None:
        d = self.data
        va = self.sim.qvel_adr
        R = d.xmat[self.sim.body_id].reshape(3, 3)
        f = self.fc.thrusts(R, d.qvel[va + 3 : va + 6], d.qvel[va : va + 3], self._cmd_v, self._cmd_r, self.dt)
        d.ctrl[self.sim.actuator_ids] = f
        mujoco.mj_step(self.model, d)
        if d.ncon and not self._collided:
            self._check_contacts()

    def _check_contacts(self) -> None:
        d = self.data
        for i in range(d.ncon):
            g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
            if (g1 in self._drone_geoms) != (g2 in self._drone_geoms):
                low = self._touchdown_z is not None and d.contact.pos[i][2] <= self._touchdown_z
                if low and abs(d.contact.frame[i][2]) > 0.85:  # a level surface under the drone: the floor
                    self.touched_down = True
                    continue
                other = g2 if g1 in self._drone_geoms else g1
                self._collided = True
                self.contact_geom = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, other) or f"#{other}"
                return

    def advance(self, dt: float) -> None:
        n = max(1, int(round(dt / self.dt)))
        for _ in range(n):
            self._physics_step()

    def collided(self) -> bool:
        return self._collided

    def allow_touchdown(self, z_max: float) -> None:
        """Landing: contacts with a level surface below z_max are the touchdown, not a collision."""
        self._touchdown_z = float(z_max)

    def status(self) -> VehicleStatus:
        return VehicleStatus(kind="sim", armed=True, autopilot_mode="sim")

    def render_fpv(self) -> np.ndarray:
        """The FPV camera image (H, W, 3) uint8 at the current state; the renderer is made on first use."""
        return self._fpv_renderer().render(self.data)

    def render_fpv_depth(self) -> np.ndarray:
        """The FPV camera's depth (H, W) float32, metres along its optical axis: what the overlay hides
        candidates behind."""
        return self._fpv_renderer().render_depth(self.data)

    def _fpv_renderer(self):
        if self._renderer is None:
            from .render import FpvRenderer

            c = self.settings.camera
            self._renderer = FpvRenderer(self.model, DRONE_PREFIX + "fpv", c.width, c.height, c.shadows)
        return self._renderer

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    @property
    def time(self) -> float:
        return float(self.data.time)

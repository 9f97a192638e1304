"""The mission loop: physics 500 Hz (inside the vehicle), PID 50 Hz, MPPI 20 Hz, on one Clock.

The loop advances in slices of the greatest common period of the rates; at each slice it runs what
is due. The planner always plans all six modes; the tracker follows the selected one.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..config import Settings
from ..control.pid import PidTracker, Reference
from ..modes import MODES
from ..planning.ensemble import MppiEnsemble, PlanResult
from ..vehicle.base import Vehicle, VehicleState
from ..world.esdf import Esdf
from ..world.scene import Scene
from .clock import SimClock


@dataclass
class TrackSample:
    t: float
    p: np.ndarray
    v: np.ndarray
    yaw: float
    mode: int


@dataclass
class FlightResult:
    outcome: str  # "goal" | "collision" | "timeout"
    track: list[TrackSample]
    planner_ms: list[float]
    contact: str | None = None

    @property
    def reached_goal(self) -> bool:
        return self.outcome == "goal"

    @property
    def collided(self) -> bool:
        return self.outcome == "collision"


@dataclass
class MissionLoop:
    settings: Settings
    scene: Scene
    esdf: Esdf
    vehicle: Vehicle
    planner: MppiEnsemble
    mode: int = 0
    clock: object = field(default_factory=SimClock)

    def __post_init__(self):
        s = self.settings
        self.tracker = PidTracker(s.control)
        dt_phys = s.physics.timestep_s
        self.pid_every = max(1, round(1.0 / (s.rates.pid_hz * dt_phys)))
        self.plan_every = max(1, round(1.0 / (s.rates.mppi_hz * dt_phys)))
        self.slice_steps = math.gcd(self.pid_every, self.plan_every)
        self.dt_phys = dt_phys
        self.step_count = 0
        self.plan: PlanResult | None = None
        self.plan_t = 0.0
        self.track: list[TrackSample] = []
        self.planner_ms: list[float] = []
        self.outcome: str | None = None

    @property
    def row(self) -> int:
        return self.planner.modes.index(self.mode)

    def reference(self) -> Reference:
        return Reference(t0=self.plan_t, times=self.plan.times, states=self.plan.states[self.row])

    def tick(self) -> None:
        """One slice: plan and track if due, then advance the vehicle."""
        st = self.vehicle.state()
        if self.step_count % self.plan_every == 0:
            self.plan = self.planner.step(st.x, now_s=st.t)
            self.plan_t = st.t
            self.planner_ms.append(self.plan.compute_ms)
        if self.step_count % self.pid_every == 0:
            v_b, r = self.tracker.update(st.t, st.p, st.yaw, self.reference(), self.pid_every * self.dt_phys)
            self.vehicle.command(v_b, r)
            self.track.append(TrackSample(t=st.t, p=st.p, v=st.v, yaw=st.yaw, mode=self.mode))
            self._check_end(st)
        self.vehicle.advance(self.slice_steps * self.dt_phys)
        self.step_count += self.slice_steps
        self.clock.pace(self.step_count * self.dt_phys)
        if self.vehicle.collided():
            self.outcome = "collision"

    def _check_end(self, st: VehicleState) -> None:
        m = self.settings.mission
        if (np.linalg.norm(st.p - self.scene.mission.goal) < m.goal_radius_m
                and np.linalg.norm(st.v) < m.goal_speed_mps):
            self.outcome = "goal"
        elif st.t >= m.timeout_s:
            self.outcome = "timeout"

    def run(self) -> FlightResult:
        while self.outcome is None:
            self.tick()
        st = self.vehicle.state()
        self.track.append(TrackSample(t=st.t, p=st.p, v=st.v, yaw=st.yaw, mode=self.mode))
        return FlightResult(outcome=self.outcome, track=self.track, planner_ms=self.planner_ms,
                            contact=getattr(self.vehicle, "contact_geom", None))

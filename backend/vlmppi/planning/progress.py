"""The progress watch: a mode that makes no progress for ``planning.stall_s`` is *stalled*.

Progress is the decrease of the mode's cost-to-go (planning/routes.py: metres of its route still to
fly). Every planner step gives, per mode, how much of it the mode's optimal trajectory gains over the
horizon; for the mode being flown the watch also follows the drone's own cost-to-go. A mode is stalled
when, for ``stall_s``:
- its optimal trajectory gains less than ``stall_progress_m`` over the horizon at every step, or
- (the flown mode) the drone's own cost-to-go fell by less than ``stall_progress_m``.
It is recovered when its trajectory gains twice that again and, for the flown mode, the drone moved on.
Near the goal (arriving) and while the drone is not flying (waiting, holding, landing) nothing is
watched. The watch only reports; the mission loop decides what to do (``recovery_path``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from ..modes import MODES


@dataclass
class ProgressEvent:
    t: float
    kind: str  # "stall" | "recovered"
    mode: str  # key
    message: str

    def as_dict(self) -> dict:
        return {"t": round(self.t, 3), "kind": self.kind, "mode": self.mode, "message": self.message}


class ProgressWatch:
    def __init__(self, modes: list[int], stall_s: float, progress_m: float, near_goal_m: float):
        self.modes = list(modes)
        self.stall_s, self.progress_m, self.near_goal_m = float(stall_s), float(progress_m), float(near_goal_m)
        K = len(self.modes)
        self.stalled = np.zeros(K, dtype=bool)
        self._slow_since: list[float | None] = [None] * K  # since when the plan's gain stayed below progress_m
        self._drone: deque[tuple[float, float]] = deque()  # (t, the flown mode's cost-to-go at the drone)
        self._flown: int | None = None
        self._stall_t = np.zeros(K)

    def reset(self) -> None:
        self.stalled[:] = False
        self._slow_since = [None] * len(self.modes)
        self._drone.clear()

    def update(self, t: float, cost_to_go, gain, flown_row: int, flying: bool) -> list[ProgressEvent]:
        """One planner step: each row's cost-to-go at the planned-from state and its horizon gain."""
        events: list[ProgressEvent] = []
        if cost_to_go is None or gain is None:
            return events
        if flown_row != self._flown:  # another mode is flown: its drone history starts now
            self._flown = flown_row
            self._drone.clear()
        if not flying:
            for k in range(len(self.modes)):
                self._slow_since[k] = None
            self._drone.clear()
            return events
        self._drone.append((t, float(cost_to_go[flown_row])))
        while self._drone and self._drone[0][0] < t - self.stall_s - 1e-9:
            self._drone.popleft()
        for k in range(len(self.modes)):
            near = float(cost_to_go[k]) < self.near_goal_m
            slow = float(gain[k]) < self.progress_m and not near
            if slow:
                if self._slow_since[k] is None:
                    self._slow_since[k] = t
            else:
                self._slow_since[k] = None
            stuck = self._slow_since[k] is not None and t - self._slow_since[k] >= self.stall_s - 1e-9
            if k == flown_row and not near and len(self._drone) > 1:
                t0, v0 = self._drone[0]
                if t - t0 >= self.stall_s - 0.06 and v0 - self._drone[-1][1] < self.progress_m:
                    stuck = True
            key = MODES[self.modes[k]].key
            if stuck and not self.stalled[k]:
                self.stalled[k] = True
                self._stall_t[k] = t
                where = "the drone" if k == flown_row else "its plan"
                events.append(
                    ProgressEvent(
                        t,
                        "stall",
                        key,
                        f"{key} stalled: {where} gained less than {self.progress_m:.2f} m of its route in "
                        f"{self.stall_s:.1f} s ({float(cost_to_go[k]):.1f} m to go)",
                    )
                )
            elif self.stalled[k] and not near and float(gain[k]) >= 2 * self.progress_m:
                moving = k != flown_row or (
                    len(self._drone) > 1 and self._drone[0][1] - self._drone[-1][1] >= self.progress_m
                )
                if moving or t - self._stall_t[k] > 3 * self.stall_s:
                    self.stalled[k] = False
                    self._slow_since[k] = None
                    events.append(
                        ProgressEvent(
                            t,
                            "recovered",
                            key,
                            f"{key} recovered after {t - self._stall_t[k]:.1f} s ({float(cost_to_go[k]):.1f} m to go)",
                        )
                    )
            elif self.stalled[k] and near:
                self.stalled[k] = False
                events.append(ProgressEvent(t, "recovered", key, f"{key} recovered: at the goal"))
        return events


def recovery_path(route_tables, row: int, p: np.ndarray, yaw: float, speed_mps: float, duration_s: float):
    """A reference that descends mode row ``row``'s cost-to-go from p at speed_mps for duration_s:
    collision-free by construction (the field rises into every obstacle), (times, states [p, v, yaw])."""
    from .routes import descend

    route = route_tables.routes[row]
    esdf = route_tables.esdf
    goal = route.points[-1]
    path = descend(route.V.astype(np.float64), esdf, np.asarray(p, dtype=np.float64), goal, stop_m=esdf.voxel)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(2, int(duration_s / 0.1) + 1)
    times = np.linspace(0.0, duration_s, n)
    along = np.minimum(times * speed_mps, s[-1])
    pts = np.stack([np.interp(along, s, path[:, i]) for i in range(3)], axis=1)
    vel = np.gradient(pts, times, axis=0)
    states = np.concatenate([pts, vel, np.full((n, 1), yaw)], axis=1)
    return times, states

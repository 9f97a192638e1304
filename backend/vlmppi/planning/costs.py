"""Cost terms of the ensemble shared by every mode, one small function each, batched over (..., N, H),
and ``RolloutBatch``: what every term, and every mode's guide cost, reads.

J^(k) = J_nav + J_coll + lambda * phi(x) * J_guide^(k)   (paper eq. 5), plus the control effort of eq. 2.
The guide costs of eq. 6-10 live with their modes (``vlmppi/modes/``). phi(x) = clip(d_goal_h / r_slow,
0, 1) is ours: the behaviours shape the route, and all fade within r_slow of the goal so every mode can
stop there (a hug mode would otherwise settle delta_ref beside the goal). A faded reward would act as a
wall around the goal, so each guide is first lifted by a constant (``Mode.guide_offset``) to be >= 0
where the drone keeps its speed limit; constants change nothing else, MPPI's weights are shift-invariant.

Vectors come components first: p and v are (3, ..., H); everything else is (..., H).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from .dynamics import sum_components


@dataclass
class RolloutBatch:
    """What every cost term reads: the rolled-out states and the quantities derived once from them."""

    p: torch.Tensor  # (3, ..., H)
    v: torch.Tensor  # (3, ..., H)
    yaw: torch.Tensor  # (..., H)
    d: torch.Tensor  # (..., H) ESDF signed distance at p (centre of the drone)
    gap: torch.Tensor  # (..., H) d - drone radius: the clearance of the drone's hull
    e_lat: torch.Tensor  # (..., H) signed lateral offset from the mission axis, + = left
    speed: torch.Tensor  # (..., H) |v|
    v_long: torch.Tensor  # (..., H) v . n_long
    dist_goal: torch.Tensor  # (..., H) |goal - p|
    fade: torch.Tensor  # (..., H) phi(x) in [0, 1]: 1 far from the goal, 0 at it
    t: torch.Tensor  # (H,) time into the horizon of each state, seconds (dt .. H dt)
    # needed by one or two modes only: given, or computed on a mode's rows when read there (needs m)
    e_axis_sq: torch.Tensor | None = None  # (..., H) squared distance from the start-goal line
    v_goal: torch.Tensor | None = None  # (..., H) v . g / |g|, g = goal - p
    to_goal: torch.Tensor | None = None  # (3, ..., H) g = goal - p, when the caller has it
    dist_goal_h: torch.Tensor | None = None  # (..., H) horizontal distance to the goal
    m: MissionTensors | None = None
    z_route: torch.Tensor | None = None  # (..., H) altitude of the mode's route (planning/routes.py), when routed

    def rows(self, rows: slice) -> RolloutRows:
        """Mode rows ``rows`` of the batch (first dimension after the components); fields are sliced when
        read (views, no copies)."""
        return RolloutRows(self, rows)


class RolloutRows:
    """Some mode rows of a RolloutBatch, sliced lazily: a guide reads only the fields it needs."""

    __slots__ = ("_batch", "_k", "__dict__")

    def __init__(self, batch: RolloutBatch, k: slice):
        self._batch, self._k = batch, k

    def __getattr__(self, name: str):
        x = getattr(self._batch, name)
        if x is None and name == "e_axis_sq":
            x = axis_deviation_sq(self.p, self.e_lat, self._batch.m)
        elif x is None and name == "v_goal":
            x = goal_speed(self.p, self.v, self.dist_goal, self._batch.m, self.to_goal)
        elif x is None and name == "dist_goal_h":
            g = self.to_goal
            if g is None:
                m = self._batch.m
                x = torch.hypot(m.goal[0] - self.p[0], m.goal[1] - self.p[1])
            else:
                x = torch.hypot(g[0], g[1])
        elif x is None:
            pass
        elif name in ("p", "v", "to_goal"):
            x = x[:, self._k]
        elif name not in ("t", "m"):
            x = x[self._k]
        object.__setattr__(self, name, x) if name not in self.__slots__ else None
        return x


@dataclass
class MissionTensors:
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    n_long: tuple[float, float, float]
    n_lat: tuple[float, float, float]  # z x n_long: points left


def lateral_offset(p: torch.Tensor, m: MissionTensors) -> torch.Tensor:
    """e_lat = (p - p_start) . n_lat: positive LEFT of the mission axis."""
    return (p[0] - m.start[0]) * m.n_lat[0] + (p[1] - m.start[1]) * m.n_lat[1]


def longitudinal_progress(p: torch.Tensor, m: MissionTensors) -> torch.Tensor:
    return (p[0] - m.start[0]) * m.n_long[0] + (p[1] - m.start[1]) * m.n_long[1]


def axis_deviation_sq(p: torch.Tensor, e_lat: torch.Tensor, m: MissionTensors) -> torch.Tensor:
    """||e_lat||^2 of eq. 6-7, the lateral error as a vector: horizontal offset and height above or
    below the start-goal line at the same progress along it."""
    dz = p[2] - m.start[2]
    rise = m.goal[2] - m.start[2]
    if rise:  # the line climbs or descends: the height of the line at the same progress
        length = ((m.goal[0] - m.start[0]) ** 2 + (m.goal[1] - m.start[1]) ** 2) ** 0.5
        s = torch.clamp(longitudinal_progress(p, m) * (1.0 / length), 0.0, 1.0)
        dz -= s * rise
    return torch.addcmul(dz * dz, e_lat, e_lat)


def goal_speed(
    p: torch.Tensor, v: torch.Tensor, dist_goal: torch.Tensor, m: MissionTensors, to_goal: torch.Tensor | None = None
) -> torch.Tensor:
    """v . g / |g| with g = goal - p (given as to_goal, or computed): the speed towards the goal."""
    if to_goal is None:
        vg = v[0] * (m.goal[0] - p[0]) + v[1] * (m.goal[1] - p[1]) + v[2] * (m.goal[2] - p[2])
    else:
        vg = sum_components(v * to_goal)
    return vg / dist_goal.clamp(min=1e-6)


# --- shared terms -------------------------------------------------------------------------------


def nav_cost(
    r: RolloutBatch,
    w_goal: float,
    w_terminal: float,
    w_speed: float,
    v_max,
    w_yaw: float,
    yaw_goal: float,
    w_arrive: float = 0.0,
) -> torch.Tensor:
    """J_nav: distance to the goal each step and at the end, a soft speed limit, heading to the goal,
    and (1 - phi) |v|^2 so that every mode arrives slowly where its guide has faded out.

    v_max broadcasts against (..., H) (one limit per mode); yaw_goal is the heading of the goal.
    """
    over = (r.speed - v_max).clamp_(min=0.0)
    cost = torch.mul(r.dist_goal, w_goal)
    cost.addcmul_(over, over, value=w_speed)
    cost.add_(torch.cos(r.yaw - yaw_goal).sub_(1.0), alpha=-w_yaw)  # + w_yaw (1 - cos)
    if w_arrive:
        cost.addcmul_(r.speed * r.speed, 1.0 - r.fade, value=w_arrive)
    cost[..., -1].add_(r.dist_goal[..., -1], alpha=w_terminal)
    return cost


def contact_radius(radius: float, speed: torch.Tensor, speed_margin_s: float) -> torch.Tensor:
    """The hull the contact check uses: the drone's radius grown by speed_margin_s x speed (the room a fast
    state needs for the tracking error)."""
    return speed * speed_margin_s + radius


def collisions(
    d: torch.Tensor, d0: torch.Tensor | float, step_len: torch.Tensor, radius: float | torch.Tensor
) -> torch.Tensor:
    """Bool (..., H): the state at step t, or the segment that led to it, is in collision.

    A state collides when its hull (``radius``, per state: ``contact_radius``) reaches into an obstacle.
    A segment from a to b can cross a thin wall with both ends free; it is certainly free when the two
    free balls of radius d(a), d(b) cover it (d(a) + d(b) >= |b - a|), so a segment they do not cover
    counts as a crossing. Once crashed, a rollout stays crashed: the flag is carried to the end of the
    horizon, so no cheap path lies through an obstacle."""
    d_prev = torch.nn.functional.pad(d[..., :-1], (1, 0), value=float(d0))
    hit = (d_prev + d < step_len).logical_or_(d < radius)
    return torch.cummax(hit.to(torch.uint8), dim=-1).values.bool()


def collision_cost(r: RolloutBatch, hit: torch.Tensor, hit_cost: float, eps_nom: float, w_margin) -> torch.Tensor:
    """J_coll: a hard penalty for every step at or after a collision (see ``collisions``), plus the
    nominal margin (eps_nom - gap)_+^2, weighted per mode (zero for a mode that brings its own)."""
    short = (eps_nom - r.gap).clamp_(min=0.0)
    return (hit * hit_cost).addcmul_(w_margin * short, short)


def control_cost(u: torch.Tensor, inv_sigma2: torch.Tensor, w_ctrl: float) -> torch.Tensor:
    """1/2 u^T Sigma^-1 u per step (eq. 2), scaled by w_ctrl; u is (4, ..., H), inv_sigma2 (4, 1, ...)."""
    weights = (inv_sigma2 * (0.5 * w_ctrl)).reshape(1, 4)
    return torch.mm(weights, (u * u).reshape(4, -1)).view(u.shape[1:])  # the weighted sum over components

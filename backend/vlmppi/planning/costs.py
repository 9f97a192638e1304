"""Cost terms of the ensemble, one small function each, all batched over (..., N, H).

J^(k) = J_nav + J_coll + lambda * phi(x) * J_guide^(k)   (paper eq. 5), plus the control effort of eq. 2.
Each guide cost is written exactly as the paper's eq. 6-10; where the paper leaves a symbol to us
(z_ref(t), alpha(t), eta(t)) the choice is documented here. phi(x) = clip(d_goal_h / r_slow, 0, 1) is
ours: the behaviours shape the route, and all fade within r_slow of the goal so every mode can stop
there (a hug mode would otherwise settle delta_ref beside the goal).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class RolloutBatch:
    """What every cost term reads: the rolled-out states and the quantities derived once from them."""
    p: torch.Tensor  # (..., H, 3)
    v: torch.Tensor  # (..., H, 3)
    yaw: torch.Tensor  # (..., H)
    u: torch.Tensor  # (..., H, 4)
    d: torch.Tensor  # (..., H) ESDF signed distance at p (centre of the drone)
    gap: torch.Tensor  # (..., H) d - drone radius: the clearance of the drone's hull
    e_lat: torch.Tensor  # (..., H) signed lateral offset from the mission axis, + = left
    e_axis_sq: torch.Tensor  # (..., H) squared distance from the start-goal line (lateral and vertical)
    speed: torch.Tensor  # (..., H) |v|
    v_long: torch.Tensor  # (..., H) v . n_long
    to_goal: torch.Tensor  # (..., H, 3) goal - p
    dist_goal: torch.Tensor  # (..., H) |goal - p|
    fade: torch.Tensor  # (..., H) in [0, 1]: 1 far from the goal, -> 0 at it (scales J_guide)
    t: torch.Tensor  # (H,) time into the horizon of each state, seconds (dt .. H dt)

    def row(self, k: int) -> "RolloutBatch":
        """The batch of mode row k (views, no copies)."""
        return RolloutBatch(**{f: (getattr(self, f) if f == "t" else getattr(self, f)[k])
                               for f in self.__dataclass_fields__})


@dataclass
class MissionTensors:
    start: torch.Tensor  # (3,)
    goal: torch.Tensor  # (3,)
    n_long: torch.Tensor  # (3,)
    n_lat: torch.Tensor  # (3,)


def lateral_offset(p: torch.Tensor, m: MissionTensors) -> torch.Tensor:
    """e_lat = (p - p_start) . n_lat: positive LEFT of the mission axis."""
    return (p - m.start) @ m.n_lat


def axis_deviation_sq(p: torch.Tensor, e_lat: torch.Tensor, m: MissionTensors) -> torch.Tensor:
    """||e_lat||^2 of eq. 6-7, the lateral error as a vector: horizontal offset and height above or
    below the start-goal line at the same progress along it."""
    rel = p - m.start
    length = torch.linalg.vector_norm((m.goal - m.start)[:2])
    s = torch.clamp((rel @ m.n_long) / length, 0.0, 1.0)
    dz = rel[..., 2] - s * (m.goal[2] - m.start[2])
    return e_lat ** 2 + dz ** 2


# --- shared terms -------------------------------------------------------------------------------

def nav_cost(r: RolloutBatch, w_goal: float, w_terminal: float, w_speed: float, v_max: torch.Tensor,
             w_yaw: float, yaw_goal: torch.Tensor) -> torch.Tensor:
    """J_nav: distance to the goal each step and at the end, a soft speed limit, heading to the goal.

    v_max broadcasts against (..., H) (one limit per mode); yaw_goal is the heading of the goal.
    """
    cost = w_goal * r.dist_goal + w_speed * torch.clamp(r.speed - v_max, min=0.0) ** 2
    cost = cost + w_yaw * (1.0 - torch.cos(r.yaw - yaw_goal))
    cost[..., -1] += w_terminal * r.dist_goal[..., -1]
    return cost


def collision_cost(r: RolloutBatch, hit_cost: float, eps_nom: float, w_margin: torch.Tensor) -> torch.Tensor:
    """J_coll: a hard penalty for every step the drone's radius overlaps an obstacle, plus the nominal
    margin (eps_nom - gap)_+^2, weighted per mode (zero for a mode that brings its own margin)."""
    hit = torch.where(r.gap < 0.0, hit_cost, 0.0)
    return hit + w_margin * torch.clamp(eps_nom - r.gap, min=0.0) ** 2


def control_cost(u: torch.Tensor, inv_sigma2: torch.Tensor, w_ctrl: float) -> torch.Tensor:
    """1/2 u^T Sigma^-1 u per step (eq. 2), scaled by w_ctrl."""
    return (0.5 * w_ctrl) * (u * u * inv_sigma2).sum(-1)


# --- guide costs, eq. 6-10 -------------------------------------------------------------------------

def guide_cost_shortest(r: RolloutBatch, w_lat: float, alpha_fwd: float) -> torch.Tensor:
    """Eq. 6: w_lat ||e_lat||^2 - alpha_fwd (v . n_long)."""
    return w_lat * r.e_axis_sq - alpha_fwd * r.v_long


def guide_cost_safe_center(r: RolloutBatch, w_cen: float, w_clr: float, d_max_m: float) -> torch.Tensor:
    """Eq. 7: w_cen ||e_lat||^2 - w_clr min(d(x), d_max)."""
    return w_cen * r.e_axis_sq - w_clr * torch.clamp(r.d, max=d_max_m)


def guide_cost_hug(r: RolloutBatch, side: float, w_trk: float, w_barr: float, delta_ref_m: float) -> torch.Tensor:
    """Eq. 8: w_trk (e_lat - s_k delta_ref)^2 + w_barr max(0, -s_k e_lat)^2; s_k = +1 left, -1 right."""
    return w_trk * (r.e_lat - side * delta_ref_m) ** 2 + w_barr * torch.clamp(-side * r.e_lat, min=0.0) ** 2


def high_fly_reference(z_now: torch.Tensor, z_cruise: float, z_goal: float, dist_goal_h: torch.Tensor,
                       t: torch.Tensor, z_ramp_s: float, descend_radius_m: float) -> torch.Tensor:
    """z_ref(t): from the current altitude towards the cruise altitude over z_ramp_s of the horizon;
    the cruise altitude itself blends back to the goal's within descend_radius of the goal."""
    if descend_radius_m > 0:
        s = torch.clamp(dist_goal_h / descend_radius_m, 0.0, 1.0)
    else:
        s = torch.ones_like(dist_goal_h)
    z_target = z_goal + (z_cruise - z_goal) * s
    ramp = torch.clamp(t / z_ramp_s, max=1.0)
    return z_now + (z_target - z_now) * ramp


def guide_cost_high_fly(r: RolloutBatch, z_ref: torch.Tensor, w_z: float, alpha0: float, alpha_decay: float,
                        eta_max: float, horizon_s: float) -> torch.Tensor:
    """Eq. 9: w_z (z - z_ref(t))^2 - alpha(t) v_long + eta(t) ||v||.

    alpha(t) = alpha0 * alpha_decay^(t/dt) decays over the horizon; eta(t) = eta_max * t / T grows.
    """
    steps = r.t / r.t[0]
    alpha = alpha0 * alpha_decay ** steps
    eta = eta_max * r.t / horizon_s
    return w_z * (r.p[..., 2] - z_ref) ** 2 - alpha * r.v_long + eta * r.speed


def guide_cost_aggressive(r: RolloutBatch, beta: float, w_soft: float, eps_loose_m: float) -> torch.Tensor:
    """Eq. 10: -beta (v . g)/||g|| + w_soft (eps_loose - d)_+^2, g the direction to the goal and d the
    hull's clearance."""
    g_unit = r.to_goal / torch.clamp(r.dist_goal[..., None], min=1e-6)
    v_g = (r.v * g_unit).sum(-1)
    return -beta * v_g + w_soft * torch.clamp(eps_loose_m - r.gap, min=0.0) ** 2

"""The planner's vehicle model: x = [p(3), v(3), yaw], u = [a(3), yaw_rate] (paper eq. 1).

A double integrator with yaw, stepped exactly (constant acceleration over each step), written as
cumulative sums over the horizon so a whole batch rolls out in a handful of tensor ops.

Layout: components first. Controls are (4, ..., H) and states come back as (3, ..., H) positions and
velocities and (..., H) yaw, so every later cost term works on contiguous (..., H) arrays.
"""

from __future__ import annotations

import torch


def rollout(x0: torch.Tensor, u: torch.Tensor, dt: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """States after each control step from x0 (7,) under controls u (4, ..., H).

    Returns p (3, ..., H), v (3, ..., H), yaw (..., H) at t = dt, 2 dt, ..., H dt.
    """
    extra = (1,) * (u.dim() - 1)
    p0 = x0[0:3].view(3, *extra)
    v0 = x0[3:6].view(3, *extra)
    a = u[0:3]
    v = v0 + torch.cumsum(a, dim=-1) * dt
    v_prev = torch.cat([v0.expand(*v.shape[:-1], 1), v[..., :-1]], dim=-1)
    p = p0 + torch.cumsum(v_prev * dt + (0.5 * dt * dt) * a, dim=-1)
    yaw = x0[6] + torch.cumsum(u[3], dim=-1) * dt
    return p, v, yaw


def wrap_angle(a: torch.Tensor) -> torch.Tensor:
    return torch.atan2(torch.sin(a), torch.cos(a))

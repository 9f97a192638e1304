"""The planner's vehicle model: x = [p(3), v(3), yaw], u = [a(3), yaw_rate] (paper eq. 1).

A double integrator with yaw, stepped exactly (constant acceleration over each step), written as
cumulative sums so a whole [K, N, H] batch rolls out in a handful of tensor ops.
"""

from __future__ import annotations

import torch


def rollout(x0: torch.Tensor, u: torch.Tensor, dt: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """States after each control step.

    x0: (..., 7) broadcastable to u's batch; u: (..., H, 4).
    Returns p (..., H, 3), v (..., H, 3), yaw (..., H) at t = dt, 2 dt, ..., H dt.
    """
    p0 = x0[..., None, 0:3]
    v0 = x0[..., None, 3:6]
    yaw0 = x0[..., None, 6]
    a = u[..., 0:3]
    v = v0 + torch.cumsum(a, dim=-2) * dt
    v_prev = torch.cat([v0.expand(*v.shape[:-2], 1, 3), v[..., :-1, :]], dim=-2)
    p = p0 + torch.cumsum(v_prev * dt + (0.5 * dt * dt) * a, dim=-2)
    yaw = yaw0 + torch.cumsum(u[..., 3], dim=-1) * dt
    return p, v, yaw


def wrap_angle(a: torch.Tensor) -> torch.Tensor:
    return torch.atan2(torch.sin(a), torch.cos(a))

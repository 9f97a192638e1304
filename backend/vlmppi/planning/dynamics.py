"""The planner's vehicle model: x = [p(3), v(3), yaw], u = [a(3), yaw_rate] (paper eq. 1).

A double integrator with yaw, stepped exactly (constant acceleration over each step), written as
cumulative sums over the horizon so a whole batch rolls out in a handful of tensor ops.

Layout: components first. Controls are (4, ..., H) and states come back as (3, ..., H) positions and
velocities and (..., H) yaw, so every later cost term works on contiguous (..., H) arrays.
"""

from __future__ import annotations

import torch


def rollout(x0: torch.Tensor, u: torch.Tensor, dt: float, with_steps: bool = False):
    """States after each control step from x0 (7,) under controls u (4, ..., H).

    Returns p (3, ..., H), v (3, ..., H), yaw (..., H) at t = dt, 2 dt, ..., H dt, and with_steps also
    the length of each step |p_t - p_(t-1)| (..., H) (p_0 = x0), which the contact test needs.
    """
    extra = (1,) * (u.dim() - 1)
    p0 = x0[0:3].view(3, *extra)
    v0 = x0[3:6].view(3, *extra)
    # S_t = u_1 + ... + u_t: velocity and yaw are x0 + dt S_t. Over step t the drone moves
    # dt v_(t-1) + dt^2/2 a_t = dt v0 + dt^2 (S_t - a_t / 2), and p_t is the sum of those moves.
    S = torch.cumsum(u, dim=-1)
    v = torch.add(v0, S[0:3], alpha=dt)
    yaw = torch.add(x0[6], S[3], alpha=dt)
    dp = torch.add(v0 * dt, torch.add(S[0:3], u[0:3], alpha=-0.5), alpha=dt * dt)
    p = torch.cumsum(dp, dim=-1).add_(p0)
    if with_steps:
        return p, v, yaw, sum_components(dp * dp).sqrt_()
    return p, v, yaw


def sum_components(x: torch.Tensor) -> torch.Tensor:
    """x.sum(0) for x (C, ...) in the components-first layout, as one matrix product: torch's reduction
    over the leading dimension takes ~3x as long on CPU (25 us vs 9 us for 3 x 6x128x32)."""
    ones = torch.ones(1, x.shape[0], dtype=x.dtype, device=x.device)
    return torch.mm(ones, x.reshape(x.shape[0], -1)).view(x.shape[1:])

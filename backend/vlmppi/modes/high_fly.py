"""Mode 4, High Fly (eq. 9): climbs to a cruise altitude and passes over low obstacles.

The paper leaves z_ref(t), alpha(t) and eta(t) to us: z_ref(t) ramps from the current altitude to the
cruise altitude over z_ramp_s of the horizon, and the cruise altitude blends back to the goal's within
descend_radius_m of the goal; alpha(t) = alpha0 alpha_decay^(t/dt) decays, eta(t) = eta_max t / T grows.
"""

from __future__ import annotations

from pydantic import Field

from ..lazy import torch
from .base import GuideContext, GuideTerms, Mode, ModeParams, RowTerm, Vec4, add_weighted_square


class HighFlyParams(ModeParams):
    bias: Vec4 = Field(
        (0.0, 0.0, 1.0, 0.0), description="mu_bias of eq. 11 [a_long, a_lat, a_z, yaw_rate] in the mission frame"
    )
    w_z: float = Field(8.0, ge=0, le=100, description="weight of (z - z_ref(t))^2")
    z_ref_m: float = Field(2.35, gt=0, le=10, description="cruise altitude")
    z_ramp_s: float = Field(
        1.5, gt=0, le=60, description="z_ref(t) reaches the cruise altitude this far into the horizon"
    )
    descend_radius_m: float = Field(
        1.8, ge=0, le=100, description="horizontal distance to the goal where z_ref returns to the goal's altitude"
    )
    alpha0: float = Field(3.0, ge=0, le=100, description="forward reward at t=0")
    alpha_decay: float = Field(0.95, gt=0, le=1, description="alpha(t) = alpha0 * alpha_decay^t")
    eta_max: float = Field(1.5, ge=0, le=100, description="eta(t) = eta_max * t / H")


def altitude_reference(
    z_now: float,
    z_cruise,
    z_goal: float,
    dist_goal_h: torch.Tensor,
    t: torch.Tensor,
    z_ramp_s,
    descend_radius_m,
) -> torch.Tensor:
    """z_ref(t): from the current altitude towards the cruise altitude over z_ramp_s of the horizon;
    the cruise altitude itself blends back to the goal's within descend_radius of the goal.
    z_cruise, z_ramp_s and descend_radius_m are floats, or (R, 1, 1) tensors for a run of rows."""
    s = torch.clamp(dist_goal_h * _inverse(descend_radius_m), 0.0, 1.0)
    z_target = z_goal + (z_cruise - z_goal) * s
    ramp = torch.clamp(t * _inverse(z_ramp_s), max=1.0)
    return z_now + (z_target - z_now) * ramp


def _inverse(x):
    """1 / x of a float or a tensor; a zero radius means no blend (x -> 1e-9)."""
    return 1.0 / max(x, 1e-9) if isinstance(x, float) else 1.0 / x.clamp(min=1e-9)


def high_fly_weights(
    t: torch.Tensor, alpha0: float, alpha_decay: float, eta_max: float, horizon_s: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """alpha(t) and eta(t) of eq. 9 over the horizon's times t (H,)."""
    return alpha0 * alpha_decay ** (t / t[0]), eta_max * t / horizon_s


def guide_cost_high_fly(
    r, z_ref: torch.Tensor, w_z: float, alpha0: float, alpha_decay: float, eta_max: float, horizon_s: float
) -> torch.Tensor:
    """Eq. 9: w_z (z - z_ref(t))^2 - alpha(t) v_long + eta(t) ||v||."""
    alpha, eta = high_fly_weights(r.t, alpha0, alpha_decay, eta_max, horizon_s)
    dz = r.p[2] - z_ref
    return w_z * dz * dz - alpha * r.v_long + eta * r.speed


def add_altitude_tracking(J: torch.Tensor, r, w, ctx: GuideContext) -> None:
    """w_z (z - z_ref(t))^2, z_ref(t) from the weights' cruise altitude, ramp and descend radius."""
    z_ref = altitude_reference(
        ctx.z_now, w["z_cruise"], ctx.goal[2], r.dist_goal_h, ctx.t, w["z_ramp_s"], w["descend_radius_m"]
    )
    add_weighted_square(J, r.p[2] - z_ref, w["w_z"])


def add_route_altitude_tracking(J: torch.Tensor, r, w, ctx: GuideContext) -> None:
    """As ``add_altitude_tracking``, the cruise altitude being the mode's own route's where the planner
    routes each mode (planning/routes.py: high_fly's route climbs only where the room lets it)."""
    z_cruise = w["z_cruise"] if r.z_route is None else r.z_route
    z_ref = altitude_reference(
        ctx.z_now, z_cruise, ctx.goal[2], r.dist_goal_h, ctx.t, w["z_ramp_s"], w["descend_radius_m"]
    )
    add_weighted_square(J, r.p[2] - z_ref, w["w_z"])


class HighFly(Mode):
    key = "high_fly"
    name = "High Fly"
    colour = "#00e5ff"
    colour_name = "cyan"
    description = "climbs and flies high, passing over low obstacles"
    phrases = (
        "climb to a high altitude and fly over the obstacles",
        "fly high up near the ceiling, above the furniture",
        "gain height and pass overhead",
    )
    selector_hints = (("height", 1.0),)
    Params = HighFlyParams

    def guide_cost(self, r, p: HighFlyParams, ctx: GuideContext) -> torch.Tensor:
        z_cruise = p.z_ref_m if r.z_route is None else r.z_route  # the route's altitude, when routed
        z_ref = altitude_reference(ctx.z_now, z_cruise, ctx.goal[2], r.dist_goal_h, r.t, p.z_ramp_s, p.descend_radius_m)
        return guide_cost_high_fly(r, z_ref, p.w_z, p.alpha0, p.alpha_decay, p.eta_max, ctx.horizon_s)

    def guide_offset(self, p: HighFlyParams, ctx: GuideContext) -> torch.Tensor:
        return p.alpha0 * p.alpha_decay ** (ctx.t / ctx.t[0]) * p.v_max_mps

    def guide_terms(self, p: HighFlyParams, ctx: GuideContext) -> GuideTerms:
        alpha, eta = high_fly_weights(ctx.t, p.alpha0, p.alpha_decay, p.eta_max, ctx.horizon_s)
        tracking = {"w_z": p.w_z, "z_cruise": p.z_ref_m, "z_ramp_s": p.z_ramp_s, "descend_radius_m": p.descend_radius_m}
        return GuideTerms(
            linear={"v_long": -alpha, "speed": eta}, rows=[RowTerm(add_route_altitude_tracking, tracking)]
        )

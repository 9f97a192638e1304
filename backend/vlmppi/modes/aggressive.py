"""Mode 5, Aggressive (eq. 10): the fastest flight, with a loose soft safety margin."""

from __future__ import annotations

from pydantic import Field

from ..lazy import torch
from .base import (
    GuideContext,
    GuideTerms,
    Mode,
    ModeParams,
    RowTerm,
    Vec4,
    add_axis_deviation,
    add_weighted,
    add_weighted_square,
)


class AggressiveParams(ModeParams):
    v_max_mps: float = Field(2.0, gt=0, le=5, description="soft speed limit of J_nav")
    bias: Vec4 = Field(
        (1.0, 0.0, 0.0, 0.0), description="mu_bias of eq. 11 [a_long, a_lat, a_z, yaw_rate] in the mission frame"
    )
    nominal_margin: bool = Field(False, description="J_coll also penalises gaps below eps_nom")
    beta: float = Field(6.0, ge=0, le=100, description="reward of the speed towards the goal")
    w_soft: float = Field(300.0, ge=0, le=5000, description="weight of the loose margin (eps_loose - gap)_+^2")
    eps_loose_m: float = Field(0.06, ge=0, le=1, description="the loose safety margin of the hull")
    w_route: float = Field(
        6.0,
        ge=0,
        le=100,
        description="weight of ||e_lat||^2 to its route (not in eq. 10): the same side of every obstacle across "
        "seeds, where a faster gap or an overflight tempted some seeds",
    )


def guide_cost_aggressive(r, beta: float, w_soft: float, eps_loose_m: float, w_route: float = 0.0) -> torch.Tensor:
    """Eq. 10: -beta (v . g)/||g|| + w_soft (eps_loose - d)_+^2, g the direction to the goal (along the
    route when routed) and d the hull's clearance; plus w_route ||e_lat||^2 to the route."""
    short = torch.clamp(eps_loose_m - r.gap, min=0.0)
    return -beta * r.v_goal + w_soft * short * short + w_route * r.e_axis_sq


def add_goal_speed_reward(J: torch.Tensor, r, w, ctx: GuideContext) -> None:
    """- beta (v . g)/||g||"""
    add_weighted(J, r.v_goal, w["neg_beta"])


def add_loose_margin(J: torch.Tensor, r, w, ctx: GuideContext) -> None:
    """w_soft (eps_loose - gap)_+^2"""
    add_weighted_square(J, (w["eps_loose_m"] - r.gap).clamp_(min=0.0), w["w_soft"])


class Aggressive(Mode):
    key = "aggressive"
    name = "Aggressive"
    colour = "#ff3b1f"
    colour_name = "red"
    description = "the fastest flight, with tighter safety margins"
    phrases = (
        "as fast as possible, full speed",
        "maximum speed, hurry, tight margins are fine",
        "rush there quickly, time matters most",
    )
    selector_hints = (("speed", 1.0), ("clearance", -0.4))
    Params = AggressiveParams

    def guide_cost(self, r, p: AggressiveParams, ctx: GuideContext) -> torch.Tensor:
        return guide_cost_aggressive(r, p.beta, p.w_soft, p.eps_loose_m, p.w_route)

    def guide_offset(self, p: AggressiveParams, ctx: GuideContext) -> float:
        return p.beta * p.v_max_mps

    def guide_terms(self, p: AggressiveParams, ctx: GuideContext) -> GuideTerms:
        return GuideTerms(
            rows=[
                RowTerm(add_goal_speed_reward, {"neg_beta": -p.beta}),
                RowTerm(add_loose_margin, {"eps_loose_m": p.eps_loose_m, "w_soft": p.w_soft}),
                RowTerm(add_axis_deviation, {"w_axis": p.w_route}),
            ]
        )

"""Mode 1, Safe Center (eq. 7): centred in free space, as far from obstacles as it can."""

from __future__ import annotations

from pydantic import Field

from ..lazy import torch
from .base import GuideContext, GuideTerms, Mode, ModeParams, RowTerm, add_axis_deviation, add_weighted, clamp_max


class SafeCenterParams(ModeParams):
    v_max_mps: float = Field(1.0, gt=0, le=5, description="soft speed limit of J_nav")
    w_cen: float = Field(0.5, ge=0, le=100, description="weight of ||e_lat||^2")
    w_clr: float = Field(8.0, ge=0, le=200, description="reward of the ESDF clearance min(d, d_max)")
    d_max_m: float = Field(1.0, gt=0, le=5, description="clearance beyond which more earns nothing")


def guide_cost_safe_center(r, w_cen: float, w_clr: float, d_max_m: float) -> torch.Tensor:
    """Eq. 7: w_cen ||e_lat||^2 - w_clr min(d(x), d_max)."""
    return w_cen * r.e_axis_sq - w_clr * torch.clamp(r.d, max=d_max_m)


def add_clearance_reward(J: torch.Tensor, r, w, ctx: GuideContext) -> None:
    """- w_clr min(d, d_max)"""
    add_weighted(J, clamp_max(r.d, w["d_max_m"]), w["neg_w_clr"])


class SafeCenter(Mode):
    key = "safe_center"
    name = "Safe Center"
    colour = "#22cc44"
    colour_name = "green"
    description = "stays centred in free space, as far from obstacles as it can"
    phrases = (
        "stay safe with the most clearance from obstacles",
        "fly through the middle of the open space, far from walls and furniture",
        "a careful, cautious flight with a wide safety margin",
        "avoid coming close to anything in the room",
    )
    selector_hints = (("clearance", 1.0), ("speed", -0.4))
    Params = SafeCenterParams

    def guide_cost(self, r, p: SafeCenterParams, ctx: GuideContext) -> torch.Tensor:
        return guide_cost_safe_center(r, p.w_cen, p.w_clr, p.d_max_m)

    def guide_offset(self, p: SafeCenterParams, ctx: GuideContext) -> float:
        return p.w_clr * p.d_max_m

    def guide_terms(self, p: SafeCenterParams, ctx: GuideContext) -> GuideTerms:
        return GuideTerms(
            rows=[
                RowTerm(add_axis_deviation, {"w_axis": p.w_cen}),
                RowTerm(add_clearance_reward, {"d_max_m": p.d_max_m, "neg_w_clr": -p.w_clr}),
            ]
        )

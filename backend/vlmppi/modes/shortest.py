"""Mode 0, Shortest (eq. 6): the most direct route, along the mission axis."""

from __future__ import annotations

from pydantic import Field

from ..lazy import torch
from .base import GuideContext, GuideTerms, Mode, ModeParams, RowTerm, add_axis_deviation


class ShortestParams(ModeParams):
    w_lat: float = Field(2.0, ge=0, le=100, description="weight of ||e_lat||^2, the distance from the start-goal line")
    alpha_fwd: float = Field(3.0, ge=0, le=100, description="reward of forward speed v . n_long")


def guide_cost_shortest(r, w_lat: float, alpha_fwd: float) -> torch.Tensor:
    """Eq. 6: w_lat ||e_lat||^2 - alpha_fwd (v . n_long)."""
    return w_lat * r.e_axis_sq - alpha_fwd * r.v_long


class Shortest(Mode):
    key = "shortest"
    name = "Shortest"
    colour = "#1f77ff"
    colour_name = "blue"
    description = "the most direct route to the goal along the mission axis"
    phrases = (
        "the shortest and most direct path to the goal",
        "fly straight ahead along the line to the destination",
        "an efficient route with no detours",
        "the least distance travelled to reach the target",
        "head for the end point the plain, simple way",
    )
    selector_hints = (("directness", 1.0),)
    Params = ShortestParams

    def guide_cost(self, r, p: ShortestParams, ctx: GuideContext) -> torch.Tensor:
        return guide_cost_shortest(r, p.w_lat, p.alpha_fwd)

    def guide_offset(self, p: ShortestParams, ctx: GuideContext) -> float:
        return p.alpha_fwd * p.v_max_mps

    def guide_terms(self, p: ShortestParams, ctx: GuideContext) -> GuideTerms:
        return GuideTerms(linear={"v_long": -p.alpha_fwd}, rows=[RowTerm(add_axis_deviation, {"w_axis": p.w_lat})])

"""What the two hug modes (eq. 8) share: the guide cost with its side s_k, and its batched term."""

from __future__ import annotations

from pydantic import Field

from ..lazy import torch
from .base import GuideContext, GuideTerms, Mode, ModeParams, RowTerm, add_weighted_square


class HugParams(ModeParams):
    w_trk: float = Field(6.0, ge=0, le=100, description="weight of (e_lat - s delta_ref)^2")
    w_barr: float = Field(40.0, ge=0, le=500, description="one-sided barrier against the other side of the axis")
    delta_ref_m: float = Field(0.9, ge=0, le=5, description="lateral offset to keep from the mission axis")


def guide_cost_hug(r, side: float, w_trk: float, w_barr: float, delta_ref_m: float) -> torch.Tensor:
    """Eq. 8: w_trk (e_lat - s_k delta_ref)^2 + w_barr max(0, -s_k e_lat)^2; s_k = +1 left, -1 right."""
    err = r.e_lat - side * delta_ref_m
    wrong = torch.clamp(-side * r.e_lat, min=0.0)
    return w_trk * err * err + w_barr * wrong * wrong


def add_hug(J: torch.Tensor, r, w, ctx: GuideContext) -> None:
    e_lat = r.e_lat
    err = e_lat - w["ref"]
    wrong = (e_lat * w["wrong_way"]).clamp_(min=0.0)
    add_weighted_square(J, err, w["w_trk"])
    add_weighted_square(J, wrong, w["w_barr"])


class HugMode(Mode):
    side: float  # s_k: +1 left, -1 right
    Params = HugParams

    def guide_cost(self, r, p: HugParams, ctx: GuideContext) -> torch.Tensor:
        return guide_cost_hug(r, self.side, p.w_trk, p.w_barr, p.delta_ref_m)

    def guide_terms(self, p: HugParams, ctx: GuideContext) -> GuideTerms:
        weights = {"ref": self.side * p.delta_ref_m, "wrong_way": -self.side, "w_trk": p.w_trk, "w_barr": p.w_barr}
        return GuideTerms(rows=[RowTerm(add_hug, weights)])

"""Mode 2, Left Hug (eq. 8 with s_k = +1): keeps delta_ref to the left of the mission axis."""

from __future__ import annotations

from pydantic import Field

from .base import Vec4
from .hug import HugMode, HugParams


class LeftHugParams(HugParams):
    bias: Vec4 = Field(
        (0.0, 1.5, 0.0, 0.0), description="mu_bias of eq. 11 [a_long, a_lat, a_z, yaw_rate] in the mission frame"
    )


class LeftHug(HugMode):
    key = "left_hug"
    name = "Left Hug"
    colour = "#ffd400"
    colour_name = "yellow"
    description = "keeps to the left side, following the left wall"
    phrases = (
        "keep to the left side and follow the left wall",
        "fly along the left-hand wall of the room",
        "pass the obstacles on their left",
    )
    selector_hints = (("side", 1.0), ("wall", 0.6))
    Params = LeftHugParams
    side = 1.0

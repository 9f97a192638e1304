"""Mode 3, Right Hug (eq. 8 with s_k = -1): keeps delta_ref to the right of the mission axis."""

from __future__ import annotations

from pydantic import Field

from .base import Vec4
from .hug import HugMode, HugParams


class RightHugParams(HugParams):
    bias: Vec4 = Field(
        (0.0, -1.5, 0.0, 0.0), description="mu_bias of eq. 11 [a_long, a_lat, a_z, yaw_rate] in the mission frame"
    )


class RightHug(HugMode):
    key = "right_hug"
    name = "Right Hug"
    colour = "#ff00ff"
    colour_name = "magenta"
    description = "keeps to the right side, following the right wall"
    phrases = (
        "keep to the right side and follow the right wall",
        "fly along the right-hand wall of the room",
        "pass the obstacles on their right",
    )
    selector_hints = (("side", -1.0), ("wall", 0.6))
    Params = RightHugParams
    side = -1.0

"""A mode of your own as a plug-in: ``low_fly`` keeps 0.6 m above the floor.

    .venv/bin/vlmppi fly --mode-plugin examples/custom_mode.py --mode low_fly --json
    .venv/bin/vlmppi serve --mode-plugin examples/custom_mode.py      # seven modes on the page

Shows: a mode is one class (its catalog entry, parameters with ranges, bias and guide cost); ``@register``
appends it to the registry, and from there it is in the planner, the prompt, the overlay, the API, the
page, the records and the evaluation, with its parameters under ``modes.low_fly`` in the config
(``VLMPPI_MODES__LOW_FLY__HEIGHT_M=0.5``). ``guide_cost`` alone is enough; the paper's modes also write
``guide_terms`` to join the batched pass term by term (see vlmppi/modes/high_fly.py), as this one does by
reusing high_fly's altitude tracking.
"""

import torch
from pydantic import Field

from vlmppi.modes import GuideTerms, Mode, ModeParams, RowTerm, register
from vlmppi.modes.high_fly import add_altitude_tracking, altitude_reference


class LowFlyParams(ModeParams):
    bias: tuple[float, float, float, float] = Field(
        (0.0, 0.0, -0.5, 0.0), description="mu_bias [a_long, a_lat, a_z, yaw_rate]: a push down"
    )
    height_m: float = Field(0.6, gt=0.2, le=3, description="height to keep above the floor")
    w_z: float = Field(8.0, ge=0, le=100, description="weight of (z - z_ref(t))^2")
    z_ramp_s: float = Field(1.0, gt=0, description="z_ref(t) reaches the low altitude this far into the horizon")
    descend_radius_m: float = Field(1.5, ge=0, description="within this of the goal z_ref returns to its altitude")
    alpha_fwd: float = Field(3.0, ge=0, le=100, description="reward of forward speed v . n_long")


@register
class LowFly(Mode):
    key = "low_fly"
    name = "Low Fly"
    colour = "#ff9900"
    colour_name = "orange"
    description = "flies low, close to the floor, under what it can pass beneath"
    phrases = ("fly low near the floor", "stay low", "keep close to the ground", "go down and fly low")
    instructions = ("fly low", "stay close to the floor", "keep low to the ground")
    Params = LowFlyParams

    def guide_cost(self, r, p: LowFlyParams, ctx) -> torch.Tensor:
        """w_z (z - z_ref(t))^2 - alpha_fwd v_long, z_ref(t) ramping to floor + height_m."""
        z_ref = altitude_reference(
            ctx.z_now, ctx.z_floor + p.height_m, ctx.goal[2], r.dist_goal_h, r.t, p.z_ramp_s, p.descend_radius_m
        )
        dz = r.p[2] - z_ref
        return p.w_z * dz * dz - p.alpha_fwd * r.v_long

    def route_altitude(self, p: LowFlyParams, z_floor: float) -> float:
        return z_floor + p.height_m  # the global route (and its cost-to-go) keeps low too

    def guide_offset(self, p: LowFlyParams, ctx) -> float:
        return p.alpha_fwd * p.v_max_mps  # >= 0 up to the speed limit, like shortest

    def guide_terms(self, p: LowFlyParams, ctx) -> GuideTerms:
        tracking = {
            "w_z": p.w_z,
            "z_cruise": ctx.z_floor + p.height_m,
            "z_ramp_s": p.z_ramp_s,
            "descend_radius_m": p.descend_radius_m,
        }
        return GuideTerms(linear={"v_long": -p.alpha_fwd}, rows=[RowTerm(add_altitude_tracking, tracking)])

"""A plug-in mode with a bug that a parameter sets off: the fault the console's supervisor is tested with.

``vlmppi serve --mode-plugin tests/faulty_mode.py``, then ``PATCH /api/modes/faulty {"params": {"fail": true}}``
during a mission: the planner's next step raises inside this mode's guide cost, in the loop thread, as a
user's buggy plug-in would. It flies like shortest otherwise.
"""

import torch
from pydantic import Field

from vlmppi.modes import Mode, ModeParams, register


class FaultyParams(ModeParams):
    fail: bool = Field(False, description="true: the guide cost raises (a bug in a plug-in, for the fault tests)")
    alpha_fwd: float = Field(3.0, ge=0, le=100, description="reward of forward speed v . n_long")


class PluginBug(RuntimeError):
    pass


@register
class Faulty(Mode):
    key = "faulty"
    name = "Faulty"
    colour = "#ff00aa"
    colour_name = "magenta"
    description = "flies straight on, and fails on request"
    phrases = ("fail on purpose",)
    Params = FaultyParams

    def guide_cost(self, r, p: FaultyParams, ctx) -> torch.Tensor:
        if p.fail:
            raise PluginBug("faulty plug-in: its guide cost raised on request")
        return -p.alpha_fwd * r.v_long

    def guide_offset(self, p: FaultyParams, ctx) -> float:
        return p.alpha_fwd * p.v_max_mps

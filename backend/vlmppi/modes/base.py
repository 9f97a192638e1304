"""What a mode is: its catalog entry (key, name, colour, prompt line, the offline selector's phrases), its
parameters (a pydantic model with ranges and descriptions), its sampling bias and its guide cost.

A guide cost is written twice on purpose. ``guide_cost`` is the paper's formula (eq. 6-10) on a batch
of this mode's rows, term by term. ``guide_terms`` says how the mode joins the ensemble's one batched
pass over all modes (``planning/guides.py``): terms linear in a quantity every row has (``v_long``,
``speed``) as per-step weights, and the rest as ``RowTerm``s that add into the mode's own rows; the
same ``RowTerm.add`` on adjacent rows of several modes runs once with the weights stacked. A mode that
only writes ``guide_cost`` works as it is (the default runs it on its rows); a test pins the two forms
equal for every registered mode.

A guide reads the rollouts through the planner's ``RolloutBatch`` fields: p and v (3, R, N, H); yaw, d
(ESDF distance), gap (d - drone radius), e_lat (+ = left), speed, v_long, dist_goal, dist_goal_h, fade
(R, N, H); t (H,); e_axis_sq and v_goal (computed when read).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Annotated, ClassVar, Union

from pydantic import BaseModel, ConfigDict, Field

from ..lazy import torch

if TYPE_CHECKING:
    import torch

# a bias component: an acceleration (m/s^2) or, the fourth, a yaw rate (rad/s); beyond +-10 the planner's clip
# (planning.a_max_mps2, yaw_rate_max_rps) makes it meaningless, and a NaN would poison every rollout
BiasComponent = Annotated[float, Field(ge=-10, le=10)]
Vec4 = tuple[BiasComponent, BiasComponent, BiasComponent, BiasComponent]
Weight = Union[float, "torch.Tensor"]


class ModeParams(BaseModel):
    """The parameters every mode has; a mode's own subclass adds its guide's (with ranges and descriptions)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)  # NaN or inf in a weight poisons every rollout

    v_max_mps: float = Field(1.2, gt=0, le=5, description="soft speed limit of J_nav")
    bias: Vec4 = Field(
        (0.0, 0.0, 0.0, 0.0), description="mu_bias of eq. 11 [a_long, a_lat, a_z, yaw_rate] in the mission frame"
    )
    nominal_margin: bool = Field(True, description="J_coll also penalises gaps below eps_nom")


@dataclass
class GuideContext:
    """What a guide knows besides the rollouts. Fixed while the planner lives, except ``z_now``."""

    t: torch.Tensor  # (H,) time into the horizon of each state, dt .. H dt
    horizon_s: float  # T = H dt
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    z_floor: float = 0.0  # height of the ground below the mission start
    z_now: float = 0.0  # the drone's altitude at this planning step


TermAdd = Callable[["torch.Tensor", object, "dict[str, Weight]", "GuideContext"], None]


@dataclass(frozen=True)
class RowTerm:
    """A guide term computed on a mode's rows: ``add(J_rows, r_rows, weights, ctx)`` adds it into ``J_rows``.

    Weights are given per mode (a float, or a (H,) tensor that varies over the horizon). A run of R
    adjacent rows sharing the same ``add`` gets each weight stacked as an (R, 1, 1) or (R, 1, H)
    tensor; a single row gets its own values. The helpers below take either."""

    add: TermAdd
    weights: dict[str, Weight] = field(default_factory=dict)


@dataclass
class GuideTerms:
    """How a mode joins the batched pass: ``linear`` maps a RolloutBatch quantity present in every row
    (``v_long``, ``speed``) to its weight (float or (H,)); ``rows`` adds the rest on the mode's rows."""

    linear: dict[str, Weight] = field(default_factory=dict)
    rows: list[RowTerm] = field(default_factory=list)


class Mode:
    """One behaviour mode. Subclass it, set the class attributes, write ``guide_cost`` (and, for speed,
    ``guide_terms``); register it (``vlmppi.modes.register``) or load its file as a plug-in."""

    key: ClassVar[str]  # snake_case, unique: the API, the config section modes.<key>, the records
    name: ClassVar[str]  # for people: "Left Hug"
    colour: ClassVar[str]  # "#rrggbb": the overlay, the 3D view and the page use the same one
    colour_name: ClassVar[str]  # the word the prompt uses for the colour
    description: ClassVar[str]  # one line, used in the prompt
    # what the offline selector knows of a mode (grounding/selectors/offline.py reads nothing else of it):
    # ``phrases``, reference phrasings its sentence embedding compares an instruction with (never an
    # evaluation line: tests/test_instruction_set.py; none given: the description is used), and
    # ``selector_hints``, the aspects of an instruction the mode serves, each with a sign and weight:
    # side (+ left, - right), height (+ high), speed (+ fast), clearance (+ far from obstacles),
    # directness (+ straight), wall (+ close along a wall). None: read from the description and phrases
    # (a plug-in whose line says "flies low, close to the floor" serves height -1).
    phrases: ClassVar[tuple[str, ...]] = ()
    selector_hints: ClassVar[tuple[tuple[str, float], ...] | None] = None
    instructions: ClassVar[tuple[str, ...]] = ()  # natural instructions for `vlmppi eval --suite language`
    Params: ClassVar[type[ModeParams]] = ModeParams

    index: int = -1  # position in the registry (the paper's six are 0-5), set when registered

    def guide_cost(self, r, p: ModeParams, ctx: GuideContext) -> torch.Tensor:
        """J_guide on a batch of this mode's rows, as the paper writes it (before ``guide_offset``)."""
        raise NotImplementedError(f"mode {self.key} has no guide_cost")

    def guide_offset(self, p: ModeParams, ctx: GuideContext) -> Weight:
        """A constant (float or (H,)) that lifts the guide cost to >= 0 at speeds up to v_max: the guide
        fades out near the goal, and a faded reward would wall the goal off. MPPI's weights ignore it."""
        return 0.0

    def route_altitude(self, p: ModeParams, z_floor: float) -> float | None:
        """The altitude this mode's global route prefers (planning/routes.py), given the floor's height under
        the start; None keeps the start-goal line's height. A mode that flies at its own height (low_fly)
        says so here, or its cost-to-go would pull it back to the line's."""
        return None

    def guide_terms(self, p: ModeParams, ctx: GuideContext) -> GuideTerms:
        """The default: the whole ``guide_cost`` on this mode's rows."""

        def add(J, r, w, ctx, mode=self, params=p):
            J.add_(mode.guide_cost(r, params, ctx))

        return GuideTerms(rows=[RowTerm(add)])

    def __repr__(self) -> str:
        return f"<mode {self.index} {self.key}>"


# --- helpers for RowTerm.add: a weight is a float (one row) or a stacked tensor (a run of rows) ---------


def add_weighted(J: torch.Tensor, x: torch.Tensor, w: Weight) -> None:
    """J += w x"""
    if isinstance(w, float):
        J.add_(x, alpha=w)
    else:
        J.addcmul_(x, w)


def add_weighted_square(J: torch.Tensor, x: torch.Tensor, w: Weight) -> None:
    """J += w x^2"""
    if isinstance(w, float):
        J.addcmul_(x, x, value=w)
    else:
        J.addcmul_(x * w, x)


def clamp_max(x: torch.Tensor, hi: Weight) -> torch.Tensor:
    """min(x, hi); clamp with a tensor bound is several times slower on CPU than minimum."""
    return torch.clamp(x, max=hi) if isinstance(hi, float) else torch.minimum(x, hi)


def add_axis_deviation(J: torch.Tensor, r, w: dict[str, Weight], ctx: GuideContext) -> None:
    """w_axis ||e_lat||^2 (eq. 6 and 7 share it; one op for both modes' rows)."""
    add_weighted(J, r.e_axis_sq, w["w_axis"])

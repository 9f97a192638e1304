"""What one planner step returns, shared by both planner backends (torch reference and fused kernel).

Kept free of torch and numba so the runtime can name these types without importing either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..world.scene import Mission


@dataclass
class PlanResult:
    modes: list[int]  # mode index of each row
    states: np.ndarray  # (K, H+1, 7) optimal trajectory of each mode, row 0 = the state planned from
    times: np.ndarray  # (H+1,) seconds from the planning time
    feasible: np.ndarray  # (K,) bool: the trajectory keeps the drone's hull out of every obstacle
    min_gap: np.ndarray  # (K,) metres, smallest hull clearance along it
    cost: np.ndarray  # (K,) cost of each mode's mean sequence before this update
    compute_ms: float
    cost_to_go: np.ndarray | None = None  # (K,) each mode's cost-to-go (route metres) at the planned-from state
    progress: np.ndarray | None = None  # (K,) how much of it the optimal trajectory gains over the horizon
    stalled: np.ndarray | None = None  # (K,) bool, set by the mission's progress watch (planning/progress.py)


def heading_to_goal(mission: Mission) -> float:
    n = mission.n_long
    return math.atan2(n[1], n[0])

"""The behaviour-conditioned MPPI ensemble (paper III-B): dynamics, cost terms, the batched planner."""

from .ensemble import MppiEnsemble, PlanResult

__all__ = ["MppiEnsemble", "PlanResult"]

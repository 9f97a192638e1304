"""The behaviour-conditioned MPPI ensemble (paper III-B): dynamics, cost terms, the batched planner.

Two backends behind ``backend.make_ensemble``: the torch reference (``ensemble.MppiEnsemble``) and the
fused CPU kernel (``fused``). Names are imported on first use so that importing this package (or the
fused backend) does not import torch.
"""

__all__ = ["MppiEnsemble", "PlanResult", "make_ensemble"]


def __getattr__(name):
    if name == "MppiEnsemble":
        from .ensemble import MppiEnsemble

        return MppiEnsemble
    if name == "PlanResult":
        from .result import PlanResult

        return PlanResult
    if name == "make_ensemble":
        from .backend import make_ensemble

        return make_ensemble
    raise AttributeError(name)

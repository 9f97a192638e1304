"""Which planner runs: the fused CPU kernel (planning/fused, the default) or the torch reference
(planning/ensemble.py, also the CUDA path). ``make_ensemble`` takes MppiEnsemble's arguments.

``planning.backend: fused`` falls back to the torch reference when numba is missing, when the device
is not the CPU, or when a mode has no fused guide (a plug-in mode whose guide is a torch function):
the whole step then runs in torch, every mode of it. It says so once per reason in the log, and the
planner it returns carries the reason (``fallback_reason``: the flight's telemetry and ``bench`` show it).
"""

from __future__ import annotations

import logging

log = logging.getLogger(__name__)
_warned: set[str] = set()


def _fallback(why: str) -> str:
    if why not in _warned:
        _warned.add(why)
        log.warning("planner: fused backend unavailable (%s); using the torch reference", why)
    return why


def make_ensemble(cfg, modes_cfg, esdf, mission, drone_radius_m: float, **kw):
    """A planner for these settings: FusedEnsemble or MppiEnsemble, the same interface."""
    why = None
    if cfg.backend == "fused":
        from . import fused

        if not fused.available():
            why = _fallback("numba is not installed")
        elif cfg.device not in ("cpu", "auto") or (cfg.device == "auto" and _cuda()):
            why = _fallback(f"device {cfg.device!r}")
        else:
            from .fused.planner import FusedEnsemble, FusedUnsupported

            try:
                return FusedEnsemble(cfg, modes_cfg, esdf, mission, drone_radius_m, **kw)
            except FusedUnsupported as e:
                why = _fallback(str(e))
    from .ensemble import MppiEnsemble

    ens = MppiEnsemble(cfg, modes_cfg, esdf, mission, drone_radius_m, **kw)
    ens.fallback_reason = why
    return ens


def _cuda() -> bool:
    import torch

    return torch.cuda.is_available()

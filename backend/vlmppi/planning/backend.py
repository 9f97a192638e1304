"""Which planner runs: the fused CPU kernel (planning/fused, the default) or the torch reference
(planning/ensemble.py, also the CUDA path). ``make_ensemble`` takes MppiEnsemble's arguments.

``planning.backend: fused`` falls back to the torch reference, with one log line saying why, when
numba is missing, when the device is not the CPU, or when a mode has no fused guide (a plug-in mode
whose guide is a torch function): the whole step then runs in torch, every mode of it.
"""

from __future__ import annotations

import logging

log = logging.getLogger(__name__)
_warned: set[str] = set()


def _fallback(why: str) -> None:
    if why not in _warned:
        _warned.add(why)
        log.warning("planner: fused backend unavailable (%s); using the torch reference", why)


def make_ensemble(cfg, modes_cfg, esdf, mission, drone_radius_m: float, **kw):
    """A planner for these settings: FusedEnsemble or MppiEnsemble, the same interface."""
    if cfg.backend == "fused":
        from . import fused

        if not fused.available():
            _fallback("numba is not installed")
        elif cfg.device not in ("cpu", "auto") or (cfg.device == "auto" and _cuda()):
            _fallback(f"device {cfg.device!r}")
        else:
            from .fused.planner import FusedEnsemble, FusedUnsupported

            try:
                return FusedEnsemble(cfg, modes_cfg, esdf, mission, drone_radius_m, **kw)
            except FusedUnsupported as e:
                _fallback(str(e))
    from .ensemble import MppiEnsemble

    return MppiEnsemble(cfg, modes_cfg, esdf, mission, drone_radius_m, **kw)


def _cuda() -> bool:
    import torch

    return torch.cuda.is_available()

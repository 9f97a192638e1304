"""The modes: one file each (catalog entry, parameters, bias, guide cost), a registry, plug-ins.

Index order is the paper's and fixed: 0 shortest, 1 safe_center, 2 left_hug, 3 right_hug, 4 high_fly,
5 aggressive; plug-ins (``--mode-plugin path.py``, ``modes.plugins`` in the config) come after.
"""

from .aggressive import Aggressive
from .base import GuideContext, GuideTerms, Mode, ModeParams, RowTerm
from .high_fly import HighFly
from .left_hug import LeftHug
from .registry import BY_KEY, KEYS, MODES, ModeError, load_plugin, register, registered, resolve_mode
from .right_hug import RightHug
from .safe_center import SafeCenter
from .shortest import Shortest

PAPER_MODES = (Shortest, SafeCenter, LeftHug, RightHug, HighFly, Aggressive)
for _cls in PAPER_MODES:
    MODES.add(_cls())

__all__ = [
    "BY_KEY",
    "KEYS",
    "MODES",
    "PAPER_MODES",
    "GuideContext",
    "GuideTerms",
    "Mode",
    "ModeError",
    "ModeParams",
    "RowTerm",
    "load_plugin",
    "register",
    "registered",
    "resolve_mode",
]

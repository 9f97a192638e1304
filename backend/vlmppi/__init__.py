"""vlmppi: language-conditioned drone navigation with an ensemble of behaviour-conditioned MPPI planners
(the paper's six modes, and plug-ins)."""

import os
from pathlib import Path

# MuJoCo picks its GL backend when first imported: headless EGL unless the user chose (e.g. osmesa)
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"

#: The repository root (backend/vlmppi/__init__.py -> ../../). Bundled scenes and config live there.
REPO_ROOT = Path(__file__).resolve().parents[2]

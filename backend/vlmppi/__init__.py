"""vlmppi: language-conditioned drone navigation with a six-mode MPPI ensemble."""

from pathlib import Path

__version__ = "0.1.0"

#: The repository root (backend/vlmppi/__init__.py -> ../../). Bundled scenes and config live there.
REPO_ROOT = Path(__file__).resolve().parents[2]

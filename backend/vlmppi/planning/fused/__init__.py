"""The fused planner step on CPU: rollout, every cost term, weights and update in compiled kernels.

numba compiles the kernels (llvmlite's LLVM comes in the wheel: no compiler on the user's machine)
on first use and caches the machine code on disk. Its cache is keyed by each function's own file,
not by the files it calls into, so a kernel could run stale code of terms.py after an upgrade: the
cache lives in a folder named by a hash of this package's sources instead
(``$XDG_CACHE_HOME/vlmppi/numba/<hash>``, or under NUMBA_CACHE_DIR when that is set).

``available()`` says whether the backend can run here (numba importable).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_SOURCES = ("noise.py", "tables.py", "terms.py", "kernel.py")


def _cache_dir() -> Path:
    here = Path(__file__).parent
    h = hashlib.sha256()
    for name in _SOURCES:
        h.update((here / name).read_bytes())
    root = os.environ.get("NUMBA_CACHE_DIR") or Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / (
        "vlmppi/numba"
    )
    return Path(root) / h.hexdigest()[:16]


def _configure_numba() -> None:
    import numba

    path = _cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
        numba.config.CACHE_DIR = str(path)
    except OSError:  # a read-only home: numba falls back to its own locations
        pass


def available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


if available():
    _configure_numba()

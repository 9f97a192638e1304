"""The fused planner step on CPU: rollout, every cost term, weights and update in compiled kernels.

numba compiles the kernels (llvmlite's LLVM comes in the wheel: no compiler on the user's machine)
on first use and caches the machine code on disk. Its cache is keyed by each function's own file,
not by the files it calls into, so a kernel could run stale code of terms.py after an upgrade: the
cache lives in a folder named by a hash of this package's sources instead
(``$XDG_CACHE_HOME/vlmppi/numba/<hash>``, or under NUMBA_CACHE_DIR when that is set).

On a CPU with AVX-512 the kernels are compiled for 512-bit vectors: LLVM's tuning for Intel's
server cores asks for 256-bit ones (``prefer-256-bit``, against the clock penalty of AVX-512 on
Skylake-X), which here made the step slower (``vector_features``). A NUMBA_CPU_FEATURES of the
user's own wins.

``available()`` says whether the backend can run here (numba importable).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_SOURCES = ("noise.py", "tables.py", "terms.py", "kernel.py", "../smoothing.py")  # kernel.finish compiles keep_smoothed


def _cache_dir() -> Path:
    here = Path(__file__).parent
    h = hashlib.sha256()
    for name in _SOURCES:
        h.update((here / name).read_bytes())
    root = os.environ.get("NUMBA_CACHE_DIR") or Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / (
        "vlmppi/numba"
    )
    return Path(root) / h.hexdigest()[:16]


def host_features() -> str | None:
    """This host's CPU features as LLVM reports them (what numba compiles for by default), or None
    when LLVM cannot tell (some virtual machines)."""
    try:
        import llvmlite.binding as llvm

        return llvm.get_host_cpu_features().flatten()
    except Exception:
        return None


def vector_features() -> str | None:
    """numba's CPU features for this host with 512-bit vectors allowed, or None (no AVX-512, or the
    host's features unknown: numba's default stays): the host's own features plus ``-prefer-256-bit``.
    Measured on 2 cores of an AVX-512 Xeon (`python benchmarks/vector_width.py`, 3 rounds): the step
    1.14x (6x128x32) and 1.18x (6x1024x64) as fast as with 256-bit vectors, the noise 1.35x."""
    features = host_features()
    if features is None or "+avx512f" not in features.split(","):
        return None
    return features + ",-prefer-256-bit"


def _configure_numba() -> None:
    import numba

    if os.environ.get("NUMBA_CPU_FEATURES") is None and os.environ.get("NUMBA_CPU_NAME") is None:
        features = vector_features()
        if features is not None:  # read when numba builds its target machine, at the first compilation
            os.environ["NUMBA_CPU_FEATURES"] = features  # and in the processes this one starts
            numba.config.CPU_FEATURES = features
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

"""Keep the planner's large per-step tensors off mmap.

glibc serves big allocations (a 6x1024x64 batch is megabytes) with fresh mmap'd pages and gives them
back on free, so every planner step page-faults its working set in again. Raising the mmap and trim
thresholds keeps them in the heap: measured here, the 6x1024x64 step went from 34-46 ms to 31-35 ms
(benchmarks: `vlmppi bench`). The process keeps its peak heap instead of returning it at once.
Set VLMPPI_NO_MALLOPT=1 to leave the allocator alone.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
_done = False


def tune_allocator() -> bool:
    global _done
    if _done or os.environ.get("VLMPPI_NO_MALLOPT"):
        return _done
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        ok = bool(libc.mallopt(M_MMAP_THRESHOLD, 64 << 20)) and bool(libc.mallopt(M_TRIM_THRESHOLD, 512 << 20))
    except (OSError, AttributeError):  # not glibc
        ok = False
    _done = ok
    return ok

"""``torch`` imported on first use, for modules that every command imports but only a torch planner runs.

``import torch`` takes seconds (the CUDA build's Python modules); the mode catalog, the settings and
the fused planner need none of it. ``from ..lazy import torch`` gives a stand-in that imports torch
the first time one of its attributes is read and keeps each attribute it handed out, so a hot loop
pays an instance-attribute lookup, not an import. ``"torch" in sys.modules`` stays False until then.
"""

from __future__ import annotations

import importlib


class LazyModule:
    def __init__(self, name: str):
        self.__dict__["_name"] = name

    def __getattr__(self, attr: str):
        value = getattr(importlib.import_module(self.__dict__["_name"]), attr)
        self.__dict__[attr] = value  # the next read finds it here, without __getattr__
        return value

    def __repr__(self) -> str:
        return f"<lazy module {self.__dict__['_name']!r}>"


torch = LazyModule("torch")

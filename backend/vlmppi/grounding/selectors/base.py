"""The selector interface, the answer type and the tolerant answer parser shared by the VLM clients."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ...modes import MODES


class SelectorError(Exception):
    """A selection that produced no usable index. ``cause`` is one word: timeout, http, connection,
    unparseable, out_of_range, infeasible, no_match, config."""

    def __init__(self, cause: str, message: str):
        super().__init__(message)
        self.cause = cause


@dataclass
class Candidates:
    """What a selector may look at besides the image: each mode's trajectory and feasibility."""

    states: np.ndarray  # (K, H+1, 7) world [p, v, yaw]
    feasible: np.ndarray  # (K,) bool
    min_gap: np.ndarray  # (K,) metres
    mission_start: np.ndarray
    n_lat: np.ndarray  # left unit vector of the mission axis
    n_long: np.ndarray
    objects: tuple = ()  # the scene's named things (geometry.SceneObject): "over the table" needs them
    notes: dict[int, str] = field(default_factory=dict)  # mode index -> what the menu says of it (a fallback)

    @property
    def available(self) -> list[int]:
        return [int(i) for i in np.nonzero(self.feasible)[0]]


@dataclass
class Choice:
    index: int
    reason: str
    latency_s: float = 0.0
    raw: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        return MODES[self.index].key


class Selector(Protocol):
    name: str
    reads_image: bool

    def select(self, image_jpeg: bytes | None, instruction: str, candidates: Candidates, prompt: str) -> Choice: ...


_FENCE = re.compile(r"```(?:json)?\s*(\{.*?\})\s*```", re.S)
_OBJ = re.compile(r"\{.*\}", re.S)
_DIGIT = re.compile(r"(?<![\d.\-])([0-9])(?!\d|\.\d)")


def parse_choice(text: str | None, available: list[int] | None = None) -> tuple[int, str]:
    """An index and a reason from a model's answer: JSON, fenced JSON, JSON inside prose, or a lone digit."""
    if text is None or not str(text).strip():
        raise SelectorError("unparseable", "empty answer")
    text = str(text).strip()
    candidates = [text]
    m = _FENCE.search(text)
    if m:
        candidates.insert(0, m.group(1))
    m = _OBJ.search(text)
    if m:
        candidates.append(m.group(0))
    for c in candidates:
        try:
            obj = json.loads(c)
        except (json.JSONDecodeError, ValueError):
            continue
        if isinstance(obj, dict) and "index" in obj:
            idx = obj["index"]
            if isinstance(idx, str) and idx.strip().lstrip("-").isdigit():
                idx = int(idx)
            if isinstance(idx, bool) or not isinstance(idx, int):
                raise SelectorError("unparseable", f"index is not an integer: {idx!r}")
            return _check(idx, available), str(obj.get("reason", "")).strip()[:300]
        if isinstance(obj, int) and not isinstance(obj, bool):
            return _check(obj, available), ""
    digits = _DIGIT.findall(text)
    if len(set(digits)) == 1:
        return _check(int(digits[0]), available), text[:300] if len(text) > 1 else ""
    raise SelectorError("unparseable", f"no index in the answer: {text[:120]!r}")


def _check(idx: int, available: list[int] | None) -> int:
    if not 0 <= idx < len(MODES):
        raise SelectorError("out_of_range", f"index {idx} is not a mode (0-{len(MODES) - 1})")
    if available is not None and idx not in available:
        raise SelectorError("infeasible", f"index {idx} ({MODES[idx].key}) is not feasible now")
    return idx

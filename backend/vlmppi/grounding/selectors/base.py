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

    def __init__(self, cause: str, message: str, status: int | None = None):
        super().__init__(message)
        self.cause = cause
        self.status = status  # the HTTP status, for cause "http"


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


_THINK = re.compile(r"<think>.*?(?:</think>|$)", re.S | re.I)  # a reasoning model's thoughts (Qwen3, R1)
_DIGIT = re.compile(r"(?<![\d.\-])([0-9])(?!\d|\.\d)")


def _json_objects(text: str) -> list:
    """Every JSON value that starts at a "{" or "[" in the text, in order (prose, fences and all around them)."""
    dec, out, i = json.JSONDecoder(), [], 0
    while True:
        starts = [j for j in (text.find("{", i), text.find("[", i)) if j >= 0]
        if not starts:
            return out
        j = min(starts)
        try:
            obj, end = dec.raw_decode(text, j)
        except (json.JSONDecodeError, ValueError):
            i = j + 1
            continue
        out.append(obj)
        i = end


def parse_choice(text: str | None, available: list[int] | None = None) -> tuple[int, str]:
    """An index and a reason from a model's answer: JSON, fenced JSON, JSON inside prose (the last object
    with an "index" when there are several: an example echoed first), a reasoning model's <think> block
    skipped, or a lone digit."""
    if text is None or not str(text).strip():
        raise SelectorError("unparseable", "empty answer")
    text = _THINK.sub(" ", str(text)).strip() or str(text).strip()
    try:
        whole = json.loads(text)
    except (json.JSONDecodeError, ValueError):
        whole = None
    if isinstance(whole, int) and not isinstance(whole, bool):
        return _check(whole, available), ""
    found = [o for o in _json_objects(text) if isinstance(o, dict) and "index" in o]
    if found:
        obj = found[-1]
        idx = obj["index"]
        if isinstance(idx, str) and idx.strip().lstrip("-").isdigit():
            idx = int(idx)
        if isinstance(idx, float) and idx.is_integer():
            idx = int(idx)
        if isinstance(idx, bool) or not isinstance(idx, int):
            raise SelectorError("unparseable", f"index is not an integer: {idx!r}")
        return _check(idx, available), str(obj.get("reason", "")).strip()[:300]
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

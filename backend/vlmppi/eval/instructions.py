"""The instruction set (benchmarks/instructions/): operator instructions labelled with the mode they mean
or "none", in several styles, split into a learn part (the offline selector may be tuned on it) and a
held-out part (never). ``score`` measures a selector's reading of them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from .. import REPO_ROOT
from ..modes import MODES

INSTRUCTIONS_DIR = REPO_ROOT / "benchmarks" / "instructions"
PARTS = ("learn", "heldout")


@dataclass(frozen=True)
class Instruction:
    text: str
    mode: str | None  # a mode key, or None: fits no mode
    style: str
    part: str


def load_instructions(part: str, folder: Path = INSTRUCTIONS_DIR) -> list[Instruction]:
    if part not in PARTS:
        raise ValueError(f"unknown part {part!r}; choose {' or '.join(PARTS)}")
    data = yaml.safe_load((Path(folder) / f"{part}.yaml").read_text())
    keys = {m.key for m in MODES}
    out = []
    for mode, styles in data.items():
        if mode != "none" and mode not in keys:
            raise ValueError(f"{part}.yaml: unknown mode {mode!r}")
        for style, lines in styles.items():
            out += [Instruction(str(t), None if mode == "none" else mode, style, part) for t in lines]
    return out


def score(selector, items: list[Instruction]) -> dict:
    """Accuracy of ``selector.intended_mode`` (text only): per mode, per style, overall; misses listed."""
    from ..grounding.selectors.base import SelectorError

    rows = []
    for it in items:
        try:
            got = MODES[selector.intended_mode(it.text)[0]].key
        except SelectorError:
            got = None
        rows.append((it, got))

    def acc(sel):
        n = len(sel)
        c = sum(it.mode == got for it, got in sel)
        return {"n": n, "correct": c, "accuracy": round(c / n, 4) if n else None}

    modes = [m.key for m in MODES] + [None]
    styles = sorted({it.style for it, _ in rows})
    return {
        **acc(rows),
        "per_mode": {str(k or "none"): acc([x for x in rows if x[0].mode == k]) for k in modes},
        "per_style": {s: acc([x for x in rows if x[0].style == s]) for s in styles},
        "misses": [
            {"instruction": it.text, "expected": it.mode or "none", "got": got or "none", "style": it.style}
            for it, got in rows
            if it.mode != got
        ],
    }

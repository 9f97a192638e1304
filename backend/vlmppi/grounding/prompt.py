"""The textual prompt (paper III-C): the instruction, each mode with its colour and one line, the question."""

from __future__ import annotations

from ..modes import MODES


def answer_schema() -> dict:
    """The structured answer: an index among the registered modes and a reason."""
    return {
        "type": "object",
        "properties": {
            "index": {"type": "integer", "minimum": 0, "maximum": len(MODES) - 1},
            "reason": {"type": "string"},
        },
        "required": ["index", "reason"],
        "additionalProperties": False,
    }


def selection_prompt(instruction: str, available: list[int], notes: dict[int, str] | None = None) -> str:
    lines = [
        "You are choosing the flight path of a small indoor drone.",
        "The image is the drone's forward camera view. Candidate trajectories are drawn on it as coloured lines,"
        " one colour per navigation mode; a mode whose path is not drawn is not available now.",
        "",
        f'Operator instruction: "{instruction}"',
        "",
        "Navigation modes:",
    ]
    for m in MODES:
        note = "" if m.index in available else " (not available now)"
        if notes and m.index in notes:
            note += f" ({notes[m.index]})"
        lines.append(f"{m.index}: {m.name} ({m.colour_name} line) - {m.description}{note}")
    lines += [
        "",
        "Which mode index best follows the operator's instruction? Choose only among the available modes"
        f" ({', '.join(str(i) for i in available)}).",
        f'Answer with JSON only: {{"index": <integer 0-{len(MODES) - 1}>, "reason": "<one short sentence>"}}',
    ]
    return "\n".join(lines)

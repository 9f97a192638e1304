"""The textual prompt (paper III-C), in one place: what the image shows, the instruction history, each
mode's index <-> colour <-> description, and the question. Every selector gets this text; the console
shows it in the decision's details and the flight record keeps it with each query."""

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


HISTORY_SHOWN = 5  # earlier instructions quoted in the prompt, most recent last


def selection_prompt(
    instruction: str,
    available: list[int],
    *,
    history: list[tuple[float, str]] | None = None,
    flown: int | None = None,
    notes: dict[int, str] | None = None,
) -> str:
    """The prompt for one query. ``history`` = earlier instructions [(t_s, text)] oldest first (the
    current one excluded); ``flown`` = the index of the mode being flown now; ``notes`` = what the menu
    says of a mode besides its line (a fallback route)."""
    lines = [
        "You are choosing the flight path of a small indoor drone.",
        "The image is the drone's forward camera view. Each navigation mode's candidate path is drawn on it as a"
        " line in the mode's colour, with a numbered circle (the mode's index) where the path ends. The strip"
        " along the bottom of the image is a legend: index, colour and name of every mode. The thicker line is"
        " the path being flown now. A dashed line, and a hollow circle in the legend, mark a mode that is not"
        " available now. A path may be hidden behind walls or furniture (its circle still shows where it ends) or"
        " run out of the picture; a grey name in the legend means that path is out of view.",
        "",
    ]
    earlier = (history or [])[-HISTORY_SHOWN:]
    if earlier:
        lines.append("Earlier operator instructions (oldest first; the current one replaces them):")
        lines += [f'- t = {t:.1f} s: "{text}"' for t, text in earlier]
        lines.append("")
    lines += [
        f'Current operator instruction: "{instruction}"',
        "",
        "Navigation modes (index: name, colour - what it does):",
    ]
    for m in MODES:
        note = "" if m.index in available else " [not available now]"
        if notes and m.index in notes:
            note += f" ({notes[m.index]})"
        lines.append(f"{m.index}: {m.name}, {m.colour_name} line - {m.description}{note}")
    lines.append("")
    if flown is not None:
        lines.append(f"Flown now: {flown} ({MODES[flown].name}).")
        fallback = "keep the mode flown now"
    else:
        fallback = f"choose {MODES[0].index} ({MODES[0].name})"
    lines += [
        "Which mode index best follows the current instruction? Choose only among the available modes"
        f" ({', '.join(str(i) for i in available)}). If the instruction is not about the flight path, {fallback}.",
        f'Answer with JSON only: {{"index": <integer 0-{len(MODES) - 1}>, "reason": "<one short sentence>"}}',
    ]
    return "\n".join(lines)

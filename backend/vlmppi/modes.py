"""The mode catalog: index order, keys, colours and prompt descriptions are fixed (DESIGN.md)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Mode:
    index: int
    key: str
    name: str
    colour: str  # "#rrggbb": overlay, 3D view and UI use the same one
    colour_name: str  # the word the prompt uses for the colour
    description: str  # one line, used in the prompt
    # what the offline selector needs of a mode (grounding/selectors/offline.py reads nothing else):
    # reference phrasings its sentence embedding compares an instruction with (never an evaluation line:
    # tests/test_instruction_set.py), and hints = the aspects of an instruction this mode serves, with a
    # sign and weight, in the selector's vocabulary: side (+ left, - right), height (+ high), speed
    # (+ fast), clearance (+ far from obstacles), directness (+ straight), wall (+ close along a wall).
    selector_phrases: tuple[str, ...] = ()
    selector_hints: tuple[tuple[str, float], ...] = field(default=())


MODES: tuple[Mode, ...] = (
    Mode(
        0,
        "shortest",
        "Shortest",
        "#1f77ff",
        "blue",
        "the most direct route to the goal along the mission axis",
        selector_phrases=(
            "the shortest and most direct path to the goal",
            "fly straight ahead along the line to the destination",
            "an efficient route with no detours",
            "the least distance travelled to reach the target",
            "head for the end point the plain, simple way",
        ),
        selector_hints=(("directness", 1.0),),
    ),
    Mode(
        1,
        "safe_center",
        "Safe Center",
        "#22cc44",
        "green",
        "stays centred in free space, as far from obstacles as it can",
        selector_phrases=(
            "stay safe with the most clearance from obstacles",
            "fly through the middle of the open space, far from walls and furniture",
            "a careful, cautious flight with a wide safety margin",
            "avoid coming close to anything in the room",
        ),
        selector_hints=(("clearance", 1.0), ("speed", -0.4)),
    ),
    Mode(
        2,
        "left_hug",
        "Left Hug",
        "#ffd400",
        "yellow",
        "keeps to the left side, following the left wall",
        selector_phrases=(
            "keep to the left side and follow the left wall",
            "fly along the left-hand wall of the room",
            "pass the obstacles on their left",
        ),
        selector_hints=(("side", 1.0), ("wall", 0.6)),
    ),
    Mode(
        3,
        "right_hug",
        "Right Hug",
        "#ff00ff",
        "magenta",
        "keeps to the right side, following the right wall",
        selector_phrases=(
            "keep to the right side and follow the right wall",
            "fly along the right-hand wall of the room",
            "pass the obstacles on their right",
        ),
        selector_hints=(("side", -1.0), ("wall", 0.6)),
    ),
    Mode(
        4,
        "high_fly",
        "High Fly",
        "#00e5ff",
        "cyan",
        "climbs and flies high, passing over low obstacles",
        selector_phrases=(
            "climb to a high altitude and fly over the obstacles",
            "fly high up near the ceiling, above the furniture",
            "gain height and pass overhead",
        ),
        selector_hints=(("height", 1.0),),
    ),
    Mode(
        5,
        "aggressive",
        "Aggressive",
        "#ff3b1f",
        "red",
        "the fastest flight, with tighter safety margins",
        selector_phrases=(
            "as fast as possible, full speed",
            "maximum speed, hurry, tight margins are fine",
            "rush there quickly, time matters most",
        ),
        selector_hints=(("speed", 1.0), ("clearance", -0.4)),
    ),
)

KEYS: tuple[str, ...] = tuple(m.key for m in MODES)
BY_KEY: dict[str, Mode] = {m.key: m for m in MODES}


def resolve_mode(value: str | int) -> Mode:
    """A mode from its key or its index (as int or digit string); ValueError names the choices."""
    if isinstance(value, int) or (isinstance(value, str) and value.strip().lstrip("-").isdigit()):
        i = int(value)
        if 0 <= i < len(MODES):
            return MODES[i]
        raise ValueError(f"mode index {i} out of range 0..{len(MODES) - 1}")
    key = str(value).strip().lower().replace("-", "_").replace(" ", "_")
    if key in BY_KEY:
        return BY_KEY[key]
    raise ValueError(f"unknown mode {value!r}; choose one of {', '.join(KEYS)} or an index 0-5")

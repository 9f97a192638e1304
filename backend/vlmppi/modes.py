"""The mode catalog: index order, keys, colours and prompt descriptions are fixed (DESIGN.md)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mode:
    index: int
    key: str
    name: str
    colour: str  # "#rrggbb": overlay, 3D view and UI use the same one
    colour_name: str  # the word the prompt uses for the colour
    description: str  # one line, used in the prompt


MODES: tuple[Mode, ...] = (
    Mode(0, "shortest", "Shortest", "#1f77ff", "blue", "the most direct route to the goal along the mission axis"),
    Mode(
        1,
        "safe_center",
        "Safe Center",
        "#22cc44",
        "green",
        "stays centred in free space, as far from obstacles as it can",
    ),
    Mode(2, "left_hug", "Left Hug", "#ffd400", "yellow", "keeps to the left side, following the left wall"),
    Mode(3, "right_hug", "Right Hug", "#ff00ff", "magenta", "keeps to the right side, following the right wall"),
    Mode(4, "high_fly", "High Fly", "#00e5ff", "cyan", "climbs and flies high, passing over low obstacles"),
    Mode(5, "aggressive", "Aggressive", "#ff3b1f", "red", "the fastest flight, with tighter safety margins"),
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

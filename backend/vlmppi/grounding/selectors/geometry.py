"""What the candidates actually do, measured from their trajectories: the offline selector's eyes.

Aspect features are computed for any room from the candidates alone (mean lateral offset, mean
altitude, mean speed, smallest hull clearance, straightness, nearness to a wall). Object relations
("over the table", "past the sofa on its right", "away from the shelves") need the scene's objects:
``scene_objects`` takes them from the MJCF's named geoms (their names split into words, plurals and a
few synonyms folded, each geom's axis-aligned box). What this can do: place a route against any named
geom the trajectories come near within the planning horizon (about 3 m ahead). What it cannot: read an
unnamed geom ("geom7") or a name in another language, tell two tables apart ("the second chair"),
or judge a thing beyond the horizon; then the words alone decide, and the reason says so.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

# how close to the best candidate at a route aspect the intended mode's own candidate must come to be kept
ADEQUATE = {"side": 0.15, "height": 0.2, "wall": 0.15}


def falls_short(aspect: str, mine: float, best: float) -> bool:
    """Whether the intended mode's candidate fails the aspect it was chosen for, so another takes over.

    Height and wall are plain in a 3 s candidate: they fail when another goes clearly further that way.
    A side fails only when the candidate is not clearly on it (under 0.15 m that way, on average over the
    horizon) while another is further: which mode swings furthest to a side in a 3 s snapshot moves with
    the room (safe-center's wide berth round an obstacle on the axis can go further left for a moment than
    left-hug, which keeps its wall offset), but a hug whose route crosses to the other side (its side walled
    off) fails. A manner (speed, clearance, directness) is what the mode's cost gives the whole flight, and a
    3 s snapshot of it is noisy (a hug's path past an open stretch has more clearance than safe-center's
    for a moment): it fails only when it is plainly not doing it: less than the nominal 0.15 m gap while
    another keeps more, under 60 % of the fastest speed, or heading less than half forward."""
    if aspect == "side":
        return mine < ADEQUATE["side"] and best > mine + ADEQUATE["side"]
    if aspect in ADEQUATE:
        return mine < best - ADEQUATE[aspect]
    if aspect == "clearance":
        return mine < 0.15 and best > mine + 0.1
    if aspect == "speed":
        return mine < 0.6 * best
    return mine < 0.5 and best > mine + 0.3  # directness: progress along the axis per metre flown


SYNONYMS = {
    "couch": "sofa", "settee": "sofa", "television": "tv", "telly": "tv", "screen": "monitor",
    "bookcase": "bookshelf", "shelving": "shelf", "column": "pillar",
    "carton": "box", "crate": "box", "trash": "bin", "wastebasket": "bin", "dustbin": "bin",
    "cupboard": "cabinet", "dresser": "cabinet", "stool": "chair",
    "copier": "printer", "board": "whiteboard", "flowers": "plant", "pot": "plant", "light": "lamp",
}  # fmt: skip
PARTS = frozenset(
    [
        "a",
        "b",
        "c",
        "d",
        "e",
        "f",
        "top",
        "low",
        "high",
        "seat",
        "back",
        "arm",
        "legs",
        "leg",
        "stand",
        "shade",
        "pole",
        "pot",
        "panel",
    ]
)


def singular(word: str) -> str:
    w = SYNONYMS.get(word, word)
    for end, repl in (("ves", "f"), ("ies", "y"), ("xes", "x"), ("ses", "s"), ("s", "")):
        if w.endswith(end) and len(w) > len(end) + 1 and not w.endswith("ss"):
            w = w[: -len(end)] + repl
            break
    return SYNONYMS.get(w, w)


@dataclass(frozen=True)
class SceneObject:
    name: str  # the geom's name in the MJCF
    words: frozenset[str]  # what it may be called
    lo: np.ndarray  # (3,) world AABB
    hi: np.ndarray


def scene_objects(scene) -> tuple[SceneObject, ...]:
    """Every named, finite static geom of the loaded scene (bundled, generated or any MJCF) as a
    SceneObject; a map from a scan has no geoms and so no objects (the words alone decide)."""
    from ...world.geometry import drawable

    out = []
    for g in getattr(scene, "geoms", ()):
        if not g.name:
            continue
        words = [w for w in re.split(r"[^a-z]+", re.sub(r"([a-z])([A-Z])", r"\1 \2", g.name).lower()) if len(w) > 1]
        d = drawable(g)
        if not words or d.kind == "plane":
            continue
        ext = d.half_extent_world
        out.append(SceneObject(g.name, frozenset(singular(w) for w in words), g.pos - ext, g.pos + ext))
    return tuple(out)


def object_words(objects) -> frozenset[str]:
    return frozenset(w for o in objects for w in o.words)


def match_objects(thing: str, objects) -> list[SceneObject]:
    """The objects a phrase names: its last word (its head), or both words ("tv stand") when some object
    carries both."""
    words = [singular(w) for w in thing.split()]
    if not words:
        return []
    both = [o for o in objects if all(w in o.words for w in words)]
    if both or len(words) == 1 and words[0] in PARTS:
        return both
    # the head noun, unless it names a part ("tv stand" is not any stand): then the word before it
    word = words[0] if words[-1] in PARTS else words[-1]
    return [o for o in objects if word in o.words]


def aspect_features(c) -> dict[str, np.ndarray]:
    """Per candidate, how much it does each aspect (larger = more so)."""
    p = c.states[:, :, 0:3]
    v = c.states[:, :, 3:6]
    lat = (p - c.mission_start) @ c.n_lat
    travelled = np.linalg.norm(np.diff(p, axis=1), axis=2).sum(1)
    progress = (p[:, -1] - p[:, 0]) @ c.n_long
    return {
        "side": lat.mean(1),
        "height": p[:, :, 2].mean(1),
        "speed": np.linalg.norm(v, axis=2).mean(1),
        "clearance": np.asarray(c.min_gap, dtype=float),
        "directness": progress / np.maximum(travelled, 1e-3),
        "wall": np.abs(lat).mean(1),
    }


def _near_footprint(p: np.ndarray, o: SceneObject, margin: float) -> np.ndarray:
    return (
        (p[..., 0] >= o.lo[0] - margin)
        & (p[..., 0] <= o.hi[0] + margin)
        & (p[..., 1] >= o.lo[1] - margin)
        & (p[..., 1] <= o.hi[1] + margin)
    )


def relation_feature(kind: str, sign: float, objects: list[SceneObject], c) -> np.ndarray:
    """Per candidate, how well it keeps the relation to the objects (> 0 kept, <= 0 not kept, NaN = it
    never comes by them within the horizon):
    over      metres above the top of the object where it flies over its footprint
    side_of   metres beside the object on the asked side (sign + = left of it), where it passes it
    away_from the smallest distance to the object's box, metres."""
    p = c.states[:, :, 0:3]
    out = np.full(len(p), np.nan)
    for k in range(len(p)):
        vals = []
        for o in objects:
            if kind == "over":
                inside = _near_footprint(p[k], o, 0.1)
                if inside.any():
                    vals.append(float((p[k, inside, 2] - o.hi[2]).min()))
            elif kind == "side_of":
                corners = np.array([[x, y, 0.0] for x in (o.lo[0], o.hi[0]) for y in (o.lo[1], o.hi[1])])
                s_obj = (corners - c.mission_start) @ c.n_long
                lat_obj = (corners - c.mission_start) @ c.n_lat
                s = (p[k] - c.mission_start) @ c.n_long
                alongside = (s >= s_obj.min()) & (s <= s_obj.max())
                if alongside.any():
                    lat = (p[k, alongside] - c.mission_start) @ c.n_lat
                    vals.append(float((lat - lat_obj.max()).min() if sign > 0 else (lat_obj.min() - lat).min()))
            elif kind == "away_from":
                d = np.maximum(np.maximum(o.lo - p[k], p[k] - o.hi), 0.0)
                vals.append(float(np.linalg.norm(d, axis=1).min()))
        if vals:
            out[k] = min(vals)
    return out

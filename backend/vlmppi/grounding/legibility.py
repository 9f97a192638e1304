"""How legible the candidates on an overlay are: the figures README reports before and after.

Two per candidate, over what the selector is shown:
- ``self_intersecting``: its drawn polyline (pixels, all visible pieces together) crosses itself; a loop
  or a squiggle in the image, which a reader cannot follow.
- ``turning_deg``, ``length_m``: the absolute turning of the 3D trajectory summed over its steps and its
  length; their ratio over many candidates is the mean turning per metre, the turning taken between
  5 cm chords along the trajectory (a hovering plan's millimetre jitter is not a turn).
"""

from __future__ import annotations

import numpy as np


def segments_cross(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
    """Bool (n,): segment a0-a1 properly crosses segment b0-b1 (each (n, 2)); touching ends do not count."""

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    d1, d2 = orient(b0, b1, a0), orient(b0, b1, a1)
    d3, d4 = orient(a0, a1, b0), orient(a0, a1, b1)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def self_intersects(polylines: list[np.ndarray]) -> bool:
    """Any two segments of the pieces (each (M, 2) pixels) cross, neighbours along one piece excepted."""
    segs, piece, order = [], [], []
    for i, poly in enumerate(polylines):
        poly = np.asarray(poly, dtype=float)
        if len(poly) < 2:
            continue
        segs.append(np.stack([poly[:-1], poly[1:]], axis=1))
        piece += [i] * (len(poly) - 1)
        order += list(range(len(poly) - 1))
    if not segs:
        return False
    s = np.concatenate(segs)
    piece, order = np.array(piece), np.array(order)
    i, j = np.triu_indices(len(s), k=1)
    keep = (piece[i] != piece[j]) | (np.abs(order[i] - order[j]) > 1)
    i, j = i[keep], j[keep]
    if len(i) == 0:
        return False
    return bool(segments_cross(s[i, 0], s[i, 1], s[j, 0], s[j, 1]).any())


def resample_by_arc_length(points: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ``spacing`` along a polyline (M, D), its first and last point included."""
    points = np.asarray(points, dtype=float)
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] < spacing:
        return points[[0, -1]]
    q = np.append(np.arange(0.0, s[-1], spacing), s[-1])
    return np.stack([np.interp(q, s, points[:, i]) for i in range(points.shape[1])], axis=1)


def turning(points_w: np.ndarray, spacing_m: float = 0.05) -> tuple[float, float]:
    """(total absolute turning in degrees, length in metres) of a 3D polyline (M, 3), the turning taken
    between chords of ``spacing_m`` along it (millimetre jitter of a hovering plan is not a turn)."""
    q = resample_by_arc_length(points_w, spacing_m)
    seg = np.diff(q, axis=0)
    length = np.linalg.norm(seg, axis=1)
    ok = length > 1e-9
    d = seg[ok] / length[ok, None]
    if len(d) < 2:
        return 0.0, float(length.sum())
    cos = np.clip((d[1:] * d[:-1]).sum(1), -1.0, 1.0)
    return float(np.degrees(np.arccos(cos)).sum()), float(length.sum())


def frame_legibility(drawn: dict[int, list[np.ndarray]], points_w: dict[int, np.ndarray]) -> list[dict]:
    """One record per candidate drawn on the frame (mode index -> its visible pixel polylines)."""
    out = []
    for k, polys in sorted(drawn.items()):
        if not any(len(p) >= 2 for p in polys):
            continue
        turn, length = turning(points_w[k])
        out.append({"mode": k, "self_intersecting": self_intersects(polys), "turning_deg": turn, "length_m": length})
    return out


def summarize(records: list[dict]) -> dict:
    """The README figures over many frames' records."""
    n = len(records)
    if n == 0:
        return {"candidates": 0, "self_intersecting_share": None, "turning_deg_per_m": None}
    crossing = sum(r["self_intersecting"] for r in records)
    turn = sum(r["turning_deg"] for r in records)
    length = sum(r["length_m"] for r in records)
    per = [r["turning_deg"] / r["length_m"] for r in records if r["length_m"] > 0.05]
    return {
        "candidates": n,
        "self_intersecting": crossing,
        "self_intersecting_share": round(crossing / n, 4),
        "turning_deg_per_m": round(turn / max(length, 1e-9), 2),
        "turning_deg_per_m_median": round(float(np.median(per)), 2) if per else None,
    }

"""The FPV overlay: each feasible candidate as a polyline in its mode's colour; no text on the image."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image, ImageDraw

from ..modes import MODES
from .camera import PinholeCamera, project_to_pixels


def hex_rgb(colour: str) -> tuple[int, int, int]:
    c = colour.lstrip("#")
    return int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16)


def visible_runs(uv: np.ndarray, valid: np.ndarray) -> list[np.ndarray]:
    """Consecutive valid waypoints as separate polylines (a gap where a point is dropped)."""
    runs, start = [], None
    for i, ok in enumerate(list(valid) + [False]):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            if i - start >= 2:
                runs.append(uv[start:i])
            start = None
    return runs


def drawn_polylines(
    candidates: dict[int, np.ndarray], feasible: dict[int, bool], R_WB: np.ndarray, t_WB: np.ndarray, cam: PinholeCamera
) -> dict[int, list[np.ndarray]]:
    """The pixel polylines ``fpv_overlay`` draws for each candidate."""
    out = {}
    for k in sorted(candidates):
        if feasible.get(k, False):
            uv, valid = project_to_pixels(candidates[k], R_WB, t_WB, cam)
            out[k] = visible_runs(uv, valid)
    return out


def fpv_overlay(
    image: np.ndarray,
    candidates: dict[int, np.ndarray],
    feasible: dict[int, bool],
    R_WB: np.ndarray,
    t_WB: np.ndarray,
    cam: PinholeCamera,
    line_width: int = 4,
    highlight: int | None = None,
) -> np.ndarray:
    """Draw the candidates (mode index -> (M, 3) world waypoints) on a copy of the RGB image (H, W, 3).

    Infeasible candidates are not drawn. A thin dark outline keeps each line readable on any
    background; ``highlight`` (the flown mode) is drawn last and wider.
    """
    img = Image.fromarray(np.ascontiguousarray(image[..., :3]).astype(np.uint8))
    draw = ImageDraw.Draw(img)
    order = [k for k in sorted(candidates) if k != highlight] + ([highlight] if highlight in candidates else [])
    for k in order:
        if not feasible.get(k, False):
            continue
        uv, valid = project_to_pixels(candidates[k], R_WB, t_WB, cam)
        w = line_width + (2 if k == highlight else 0)
        for run in visible_runs(uv, valid):
            pts = [tuple(map(float, q)) for q in run]
            draw.line(pts, fill=(20, 20, 20), width=w + 2, joint="curve")
            draw.line(pts, fill=hex_rgb(MODES[k].colour), width=w, joint="curve")
    return np.asarray(img)


def encode_jpeg(image: np.ndarray, quality: int = 85) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image.astype(np.uint8)).save(buf, format="JPEG", quality=quality)
    return buf.getvalue()


def save_png(image: np.ndarray, path) -> None:
    Image.fromarray(image.astype(np.uint8)).save(path, format="PNG")

"""The FPV overlay a selector chooses from (paper III-C, made legible).

Each candidate is a polyline in its mode's colour with a dark outline, clipped where it leaves the
view (the near plane, the image border) and hidden where the depth buffer shows a nearer surface, so a
path behind a wall is not painted over it. At each path's far end sits a numbered marker in its colour
(its mode index, as PIVOT-style visual prompts label their options), also where a wall hides that end,
pulled inside the picture when the end lies outside it, nudged apart when two ends meet. The flown
mode's line is thicker; a candidate that is not on offer (infeasible, stalled or switched off) is
dashed. A legend strip along the bottom names index, colour and mode; a hollow marker there means "not
on offer now", a grey name "out of view". The prompt (grounding/prompt.py) describes exactly this.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ..modes import MODES
from .camera import PinholeCamera, to_camera

OUTLINE = (20, 20, 20)
MAX_SUBSEGMENT_PX = 6.0  # dense enough that occlusion and border cuts land within a few pixels
DEPTH_TOLERANCE_M = 0.08  # a point counts as hidden this far behind the surface the depth buffer saw


def hex_rgb(colour: str) -> tuple[int, int, int]:
    c = colour.lstrip("#")
    return int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16)


def text_colour(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    """Black on a light fill, white on a dark one."""
    return (0, 0, 0) if 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2] > 140 else (255, 255, 255)


@lru_cache(maxsize=8)
def font(size: int) -> ImageFont.ImageFont:
    for name in ("DejaVuSans-Bold.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf"):
        try:
            return ImageFont.truetype(name, size)
        except OSError:
            pass
    return ImageFont.load_default(size)  # Pillow's own scalable font: no system font needed


def _clip_to_rect(a: np.ndarray, b: np.ndarray, w: float, h: float):
    """Liang-Barsky for many segments a-b (n, 2) against [0, w] x [0, h]: (t0, t1, keep)."""
    d = b - a
    t0, t1 = np.zeros(len(a)), np.ones(len(a))
    keep = np.ones(len(a), dtype=bool)
    for p, q in ((-d[:, 0], a[:, 0]), (d[:, 0], w - a[:, 0]), (-d[:, 1], a[:, 1]), (d[:, 1], h - a[:, 1])):
        parallel = np.abs(p) < 1e-12
        keep &= ~(parallel & (q < 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
        t0 = np.where(~parallel & (p < 0), np.maximum(t0, r), t0)
        t1 = np.where(~parallel & (p > 0), np.minimum(t1, r), t1)
    return t0, t1, keep & (t0 < t1)


def visible_polylines(
    points_w: np.ndarray, R_WB: np.ndarray, t_WB: np.ndarray, cam: PinholeCamera, depth: np.ndarray | None = None
) -> list[np.ndarray]:
    """The parts of a 3D polyline (M, 3) the camera sees, as pixel polylines in trajectory order.

    Segments are cut at the near plane (z_c = delta_near) in 3D, projected, subdivided to a few pixels,
    clipped at the image border exactly, and a piece whose middle lies behind the depth buffer's surface
    is dropped. Eq. 12-14's rule (a waypoint is valid if z_c > delta_near and inside the image) is kept;
    the line now runs on to the border instead of stopping at the last waypoint inside.
    """
    pc = to_camera(points_w, R_WB, t_WB, cam)
    a, b = pc[:-1], pc[1:]
    near = cam.near_m + 1e-6
    za, zb = a[:, 2], b[:, 2]
    front = (za > near) | (zb > near)
    a, b, za, zb = a[front], b[front], za[front], zb[front]
    if len(a) == 0:
        return []
    # cut at the near plane: the end behind it moves to where the segment crosses z = near
    dz = zb - za
    s = np.clip((near - za) / np.where(np.abs(dz) < 1e-12, 1e-12, dz), 0.0, 1.0)[:, None]
    crossing = a + (b - a) * s
    a, b = np.where((za < near)[:, None], crossing, a), np.where((zb < near)[:, None], crossing, b)

    def pix(p):
        return np.stack([cam.fx * p[:, 0] / p[:, 2] + cam.cx, cam.fy * p[:, 1] / p[:, 2] + cam.cy], axis=1)

    ua, ub = pix(a), pix(b)
    n_sub = np.clip(np.ceil(np.linalg.norm(ub - ua, axis=1) / MAX_SUBSEGMENT_PX), 1, 256).astype(int)
    seg_of = np.repeat(np.arange(len(a)), n_sub)
    k = np.arange(len(seg_of)) - np.repeat(np.cumsum(n_sub) - n_sub, n_sub)
    s0, s1 = k / n_sub[seg_of], (k + 1) / n_sub[seg_of]
    # subdivide in 3D so that depth along the piece is exact, then project
    pa = a[seg_of] + (b - a)[seg_of] * s0[:, None]
    pb = a[seg_of] + (b - a)[seg_of] * s1[:, None]
    qa, qb = pix(pa), pix(pb)
    t0, t1, keep = _clip_to_rect(qa, qb, cam.width - 1.0, cam.height - 1.0)
    if depth is not None:
        tm = 0.5 * (t0 + t1)
        mid_uv = qa + (qb - qa) * tm[:, None]
        # depth is linear in 1/z along a projected segment
        inv_z = (1 - tm) / pa[:, 2] + tm / pb[:, 2]
        col = np.clip(np.round(mid_uv[:, 0]).astype(int), 0, depth.shape[1] - 1)
        row = np.clip(np.round(mid_uv[:, 1]).astype(int), 0, depth.shape[0] - 1)
        surface = depth[row, col]
        keep &= 1.0 / inv_z <= surface + DEPTH_TOLERANCE_M
    start, end = qa + (qb - qa) * t0[:, None], qa + (qb - qa) * t1[:, None]
    out: list[list[np.ndarray]] = []
    prev = None  # (index of the piece, whether it ran to its own end)
    for i in np.nonzero(keep)[0]:
        joined = prev is not None and prev[0] == i - 1 and prev[1] and t0[i] <= 1e-9
        if not joined:
            out.append([start[i]])
        out[-1].append(end[i])
        prev = (i, t1[i] >= 1 - 1e-9)
    return [np.array(p) for p in out if len(p) >= 2]


def drawn_polylines(
    candidates: dict[int, np.ndarray],
    feasible: dict[int, bool],
    R_WB: np.ndarray,
    t_WB: np.ndarray,
    cam: PinholeCamera,
    depth: np.ndarray | None = None,
) -> dict[int, list[np.ndarray]]:
    """The pixel polylines ``fpv_overlay`` draws for each candidate (every candidate, dashed or not)."""
    return {k: visible_polylines(candidates[k], R_WB, t_WB, cam, depth) for k in sorted(candidates)}


@dataclass
class _Marker:
    index: int
    xy: tuple[float, float]
    anchor: tuple[float, float]


def _place_markers(ends: dict[int, np.ndarray], r: float, w: int, h_free: int) -> list[_Marker]:
    """One marker per line end, moved to the nearest free spot when it would cover another."""
    placed: list[_Marker] = []
    rings = [(0.0, 0.0)] + [
        (ring * 2.3 * r * np.cos(a), ring * 2.3 * r * np.sin(a))
        for ring in (1, 2, 3)
        for a in np.linspace(-np.pi / 2, 1.5 * np.pi, 8 * ring, endpoint=False)
    ]
    for k, end in sorted(ends.items()):
        ax = float(np.clip(end[0], r + 1, w - r - 2))
        ay = float(np.clip(end[1], r + 1, h_free - r - 2))
        best = (ax, ay)
        for dx, dy in rings:
            x = float(np.clip(ax + dx, r + 1, w - r - 2))
            y = float(np.clip(ay + dy, r + 1, h_free - r - 2))
            if all((x - m.xy[0]) ** 2 + (y - m.xy[1]) ** 2 >= (2 * r + 2) ** 2 for m in placed):
                best = (x, y)
                break
        placed.append(_Marker(k, best, (float(end[0]), float(end[1]))))
    return placed


def _dashed(draw: ImageDraw.ImageDraw, pts: np.ndarray, fill, width: int, on: float, off: float) -> None:
    seg = np.diff(pts, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    s = np.concatenate([[0.0], np.cumsum(lengths)])
    start = 0.0
    while start < s[-1]:
        stop = min(start + on, s[-1])
        q = np.linspace(start, stop, max(2, int((stop - start) / 3) + 2))
        dash = np.stack([np.interp(q, s, pts[:, 0]), np.interp(q, s, pts[:, 1])], axis=1)
        draw.line([tuple(p) for p in dash], fill=fill, width=width)
        start = stop + off


def _marker(draw, xy, r, index, rgb, hollow=False, ring=False) -> None:
    x, y = xy
    if ring:  # the flown mode
        draw.ellipse([x - r - 3, y - r - 3, x + r + 3, y + r + 3], outline=(255, 255, 255), width=2)
    if hollow:
        draw.ellipse([x - r, y - r, x + r, y + r], fill=OUTLINE, outline=rgb, width=max(2, int(r / 4)))
        draw.text((x, y), str(index), fill=rgb, font=font(int(1.3 * r)), anchor="mm")
    else:
        draw.ellipse([x - r, y - r, x + r, y + r], fill=rgb, outline=OUTLINE, width=2)
        draw.text((x, y), str(index), fill=text_colour(rgb), font=font(int(1.3 * r)), anchor="mm")


def legend_height(height: int) -> int:
    return max(16, round(height * 0.055))


def fpv_overlay(
    image: np.ndarray,
    candidates: dict[int, np.ndarray],
    feasible: dict[int, bool],
    R_WB: np.ndarray,
    t_WB: np.ndarray,
    cam: PinholeCamera,
    line_width: int = 4,
    highlight: int | None = None,
    depth: np.ndarray | None = None,
    legend: bool = True,
) -> np.ndarray:
    """Draw the candidates (mode index -> (M, 3) world waypoints) on a copy of the RGB image (H, W, 3).

    ``feasible[k]`` False (infeasible, stalled or switched off: not on offer) draws candidate k dashed;
    ``highlight`` is the flown mode, drawn last and thicker; ``depth`` (H, W) metres along the optical
    axis, as MuJoCo renders it, hides what is behind a nearer surface.
    """
    img = Image.fromarray(np.ascontiguousarray(image[..., :3]).astype(np.uint8))
    draw = ImageDraw.Draw(img)
    h, w = img.height, img.width
    scale = w / 640.0
    r = max(7.0, 10.0 * scale)
    lines = drawn_polylines(candidates, feasible, R_WB, t_WB, cam, depth)
    offered = {k: bool(feasible.get(k, False)) for k in candidates}
    order = sorted(lines, key=lambda k: (k == highlight, offered[k], -k))  # dashed first, the flown last
    for k in order:
        rgb = hex_rgb(MODES[k].colour)
        width = line_width + (3 if k == highlight else 0)
        for pts in lines[k]:
            if offered[k]:
                flat = [tuple(map(float, q)) for q in pts]
                draw.line(flat, fill=OUTLINE, width=width + 2, joint="curve")
                draw.line(flat, fill=rgb, width=width, joint="curve")
            else:
                _dashed(draw, pts, OUTLINE, width + 2, 11 * scale, 6 * scale)
                _dashed(draw, pts, rgb, width, 11 * scale, 6 * scale)
    h_free = h - (legend_height(h) if legend else 0)
    ends = {k: e for k in candidates if (e := far_end(candidates[k], R_WB, t_WB, cam)) is not None}
    for m in _place_markers(ends, r, w, h_free):
        rgb = hex_rgb(MODES[m.index].colour)
        end_in_view = 0 <= m.anchor[0] < w and 0 <= m.anchor[1] < h_free
        if end_in_view and np.hypot(m.xy[0] - m.anchor[0], m.xy[1] - m.anchor[1]) > r:  # moved aside: a leader
            draw.line([m.anchor, m.xy], fill=OUTLINE, width=3)
            draw.line([m.anchor, m.xy], fill=rgb, width=1)
        _marker(draw, m.xy, r, m.index, rgb, hollow=not offered[m.index], ring=m.index == highlight)
    if legend:
        _legend(img, [k for k in range(len(MODES))], offered, highlight, in_view=set(ends))
    return np.asarray(img)


def far_end(points_w: np.ndarray, R_WB: np.ndarray, t_WB: np.ndarray, cam: PinholeCamera) -> np.ndarray | None:
    """Where the marker goes: the pixel of the trajectory's last waypoint in front of the camera (drawn even
    when a wall hides it, so the reader sees where the path ends; outside the image it is pulled to the
    border, without a leader); None when no waypoint is in front of the camera."""
    pc = to_camera(points_w, R_WB, t_WB, cam)
    front = np.nonzero(pc[:, 2] > cam.near_m)[0]
    if len(front) == 0:
        return None
    x, y, z = pc[front[-1]]
    return np.array([cam.fx * x / z + cam.cx, cam.fy * y / z + cam.cy])  # _place_markers pulls it inside


def _legend(
    img: Image.Image, keys: list[int], offered: dict[int, bool], highlight: int | None, in_view: set[int]
) -> None:
    """The strip along the bottom: for each mode its numbered marker in its colour and its name, laid out
    left to right with the font shrunk until all six fit the width. A hollow marker: not on offer; a grey
    name: its path is out of view (behind the camera)."""
    h, w = img.height, img.width
    lh = legend_height(h)
    strip = Image.new("RGBA", (w, lh), (0, 0, 0, 170))
    img.paste(strip, (0, h - lh), strip)
    draw = ImageDraw.Draw(img)
    r = lh * 0.36
    size = max(8, int(lh * 0.5))
    while True:
        f = font(size)
        widths = [2 * r + 4 + draw.textlength(MODES[k].name, font=f) for k in keys]
        spare = w - sum(widths) - 8
        if spare >= 6 * len(keys) or size <= 8:
            break
        size -= 1
    gap = max(spare, 0) / len(keys)
    x = 4 + gap / 2
    cy = h - lh / 2
    for k, width in zip(keys, widths):
        rgb = hex_rgb(MODES[k].colour)
        on = offered.get(k, False)
        _marker(draw, (x + r, cy), r, k, rgb, hollow=not on, ring=False)
        colour = (255, 255, 255) if on and k in in_view else (150, 150, 150)
        tx = x + 2 * r + 4
        draw.text((tx, cy), MODES[k].name, fill=colour, font=f, anchor="lm")
        if k == highlight:
            draw.line([(tx, cy + lh * 0.34), (x + width, cy + lh * 0.34)], fill=colour, width=2)
        x += width + gap


def encode_jpeg(image: np.ndarray, quality: int = 85) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image.astype(np.uint8)).save(buf, format="JPEG", quality=quality)
    return buf.getvalue()


def save_png(image: np.ndarray, path) -> None:
    Image.fromarray(image.astype(np.uint8)).save(path, format="PNG")

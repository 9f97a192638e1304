"""Top-down pictures of generated rooms: one room with its six routes, and a contact sheet of many rooms
(one small panel per room, all six modes' tracks, failures marked). Mode colours are the catalog's."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..modes import BY_KEY, MODES
from ..world.scene import Scene
from .figures import _obstacles


def _frame(ax, scene: Scene) -> None:
    lo, hi = scene.bounds()
    ax.set_xlim(lo[0] - 0.1, hi[0] + 0.1)
    ax.set_ylim(lo[1] - 0.1, hi[1] + 0.1)
    ax.set_aspect("equal")
    s, g = scene.mission.start, scene.mission.goal
    ax.plot(*s[:2], "o", color="#222", ms=4, zorder=5)
    ax.plot(*g[:2], "*", color="#222", ms=7, zorder=5)


def room_picture(scene: Scene, path, routes=None, title: str | None = None) -> None:
    """One room from above, with each mode's route (planning/routes.py) when given."""
    fig, ax = plt.subplots(figsize=(8, 5))
    _obstacles(ax, scene)
    for r in routes or []:
        m = BY_KEY[r.key]
        style = "--" if r.fallback else "-"
        ax.plot(r.points[:, 0], r.points[:, 1], style, color=m.colour, lw=1.8, zorder=3, label=m.name)
    _frame(ax, scene)
    ax.set_title(title or f"{scene.name} (obstacles shaded by height: darker is taller; dashed: fallback route)")
    if routes:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def contact_sheet(panels: list[dict], path, cols: int = 10, panel_in: float = 1.9) -> None:
    """panels: [{scene, tracks: {mode key: [(M, 3) xyz, ...]}, failed: [mode keys], label}] -> one PNG."""
    n = max(1, len(panels))
    cols = min(cols, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(cols * panel_in, rows * panel_in * 0.72 + 0.6), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, p in zip(axes.ravel(), panels):
        scene = p["scene"]
        _obstacles(ax, scene)
        for m in MODES:
            for tr in p["tracks"].get(m.key, []):
                ax.plot(tr[:, 0], tr[:, 1], color=m.colour, lw=0.8, alpha=0.9, zorder=3)
        _frame(ax, scene)
        failed = p.get("failed", [])
        colour = "#c00" if failed else "#222"
        label = p.get("label", scene.name) + (
            " ✗ " + ",".join(BY_KEY[k].name.split()[0] for k in failed) if failed else ""
        )
        ax.set_title(label, fontsize=6, color=colour, pad=2)
        ax.set_axis_on()
        ax.set_xticks([])
        ax.set_yticks([])
        for sp in ax.spines.values():
            sp.set_color(colour)
            sp.set_linewidth(1.4 if failed else 0.5)
    handles = [plt.Line2D([], [], color=m.colour, lw=2, label=m.name) for m in MODES]
    fig.legend(handles=handles, loc="lower center", ncol=len(MODES), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 1), pad=0.3, h_pad=0.4, w_pad=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def track_xyz(track: np.ndarray) -> np.ndarray:
    """(M, 8) t, x, y, z, ... -> (M, 3), thinned for the small panels."""
    step = max(1, len(track) // 300)
    return track[::step, 1:4]

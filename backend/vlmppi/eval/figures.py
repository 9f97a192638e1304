"""Figures like the paper's: a top-down view of all flights over the obstacles, a 3D view, and the three
panels of Fig. 5 (flight time, safety clearance, altitude bars with the speed line). Mode colours are
the catalog's."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse, Polygon
from scipy.spatial import ConvexHull

from ..modes import BY_KEY, MODES
from ..world.geometry import drawable
from ..world.scene import Scene


def footprints(scene: Scene):
    """(kind, data, top_z) per geom: a polygon or an ellipse in the xy plane; floors and ceilings are left out."""
    lo, hi = scene.bounds()
    room = (hi[0] - lo[0]) * (hi[1] - lo[1])
    out = []
    for g in scene.geoms:
        d = drawable(g)
        if d.kind == "plane" or (d.kind == "mesh" and d.mesh_vertices is None):
            continue
        if d.kind in ("box", "mesh"):
            w = d.hull_vertices
            try:
                hull = ConvexHull(w[:, :2])
            except Exception:
                continue
            top, bottom = w[:, 2].max(), w[:, 2].min()
            if hull.volume > 0.5 * room and (top - bottom) < 0.5:
                continue  # a floor or ceiling slab
            out.append(("poly", w[hull.vertices, :2], top))
        else:  # round: the ellipse of its world box in the plane
            ext = d.half_extent_world
            out.append(("ellipse", (d.pos[:2], 2 * ext[0], 2 * ext[1]), d.pos[2] + ext[2]))
    return out


def _obstacles(ax, scene: Scene):
    for kind, data, top in footprints(scene):
        shade = float(np.clip(0.85 - 0.22 * top, 0.25, 0.85))  # taller = darker
        face = (shade, shade, shade)
        if kind == "poly":
            ax.add_patch(Polygon(data, closed=True, facecolor=face, edgecolor="0.3", lw=0.6, zorder=1))
        else:
            (cx, cy), w, h = data
            ax.add_patch(Ellipse((cx, cy), w, h, facecolor=face, edgecolor="0.3", lw=0.6, zorder=1))


def topdown(trials, scene: Scene, path, title: str) -> None:
    fig, ax = plt.subplots(figsize=(10, 5.6))
    _obstacles(ax, scene)
    for m in MODES:
        ts = [x for x in trials if x.mode == m.key]
        for i, x in enumerate(ts):
            ax.plot(
                x.track[:, 1],
                x.track[:, 2],
                color=m.colour,
                lw=1.6,
                alpha=0.85,
                zorder=3,
                label=m.name if i == 0 else None,
            )
    s, g = scene.mission.start, scene.mission.goal
    ax.plot(*s[:2], "o", color="#222", ms=9, zorder=4, label="start")
    ax.plot(*g[:2], "*", color="#222", ms=14, zorder=4, label="goal")
    lo, hi = scene.bounds()
    ax.set_xlim(lo[0] - 0.2, hi[0] + 0.2)
    ax.set_ylim(lo[1] - 0.2, hi[1] + 0.2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title + " (obstacles shaded by height: darker is taller)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    ax.grid(alpha=0.25)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def view3d(trials, scene: Scene, path, title: str) -> None:
    fig = plt.figure(figsize=(10, 6.5))
    ax = fig.add_subplot(projection="3d")
    for m in MODES:
        ts = [x for x in trials if x.mode == m.key]
        for i, x in enumerate(ts):
            ax.plot(
                x.track[:, 1], x.track[:, 2], x.track[:, 3], color=m.colour, lw=1.5, label=m.name if i == 0 else None
            )
            ax.plot(x.track[:, 1], x.track[:, 2], np.zeros(len(x.track)), color=m.colour, lw=0.6, alpha=0.35)
    for kind, data, top in footprints(scene):
        if kind == "poly" and top < 2.5:
            poly = np.vstack([data, data[:1]])
            ax.plot(poly[:, 0], poly[:, 1], np.full(len(poly), top), color="0.45", lw=0.7)
    lo, hi = scene.bounds()
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(0, max(2.5, float(hi[2])))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_box_aspect((hi[0] - lo[0], hi[1] - lo[1], max(2.5, float(hi[2]))))
    ax.view_init(elev=28, azim=-60)
    ax.set_title(title + " (thin lines: ground projections)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def fig5(rows: list[dict], path, time_key: str = "active_time_s", clearance_key: str = "p5_clearance_m") -> None:
    """Three panels: flight time per mode; 5th-percentile clearance per mode; altitude bars with speed line."""
    names = [BY_KEY[r["mode"]].name for r in rows]
    colours = [BY_KEY[r["mode"]].colour for r in rows]
    x = np.arange(len(rows))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    a = axes[0]
    a.bar(
        x,
        [r[time_key] for r in rows],
        yerr=[r.get(time_key + "_std", 0) for r in rows],
        color=colours,
        edgecolor="0.2",
        capsize=4,
    )
    a.set_ylabel("active flight time [s]")
    a.set_title("Operational efficiency")
    a = axes[1]
    a.bar(
        x,
        [r[clearance_key] for r in rows],
        yerr=[r.get(clearance_key + "_std", 0) for r in rows],
        color=colours,
        edgecolor="0.2",
        capsize=4,
    )
    a.axhline(0.0, color="k", lw=0.8)
    a.set_ylabel("5th-percentile clearance [m]")
    a.set_title("Safety (gap beyond the drone's 0.16 m radius)")
    a = axes[2]
    a.bar(x, [r["mean_altitude_m"] for r in rows], color=colours, edgecolor="0.2")
    a.set_ylabel("mean altitude [m]")
    a.set_title("Behavioural signatures")
    b = a.twinx()
    b.plot(x, [r["avg_speed_mps"] for r in rows], "o-", color="k", lw=1.5, label="avg speed")
    b.set_ylabel("average speed [m/s]")
    b.legend(loc="upper left")
    for a in axes:
        a.set_xticks(x)
        a.set_xticklabels(names, rotation=25, ha="right")
        a.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)

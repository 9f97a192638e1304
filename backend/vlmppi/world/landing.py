"""Where the drone can land: free floor below it, else the nearest free spot it can reach, else none.

From the ESDF: the floor is the lowest surface under any column of the map; a column is *landable*
when its surface is the floor and the drone fits (distance >= radius + clear) everywhere from its
altitude down to just above the floor. Held above a free column the drone descends straight down;
above an obstacle (a box, a table) it first moves at its altitude, along a straight segment that keeps
the same room, to the nearest landable spot within ``search_m``; with none the landing is refused and
the reason says why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .esdf import Esdf


@dataclass
class LandingPlan:
    ok: bool
    reason: str
    floor_z: float
    waypoints: np.ndarray  # (n, 3): the drone, [the spot at its altitude], the touchdown point
    moved_m: float = 0.0  # how far it moves sideways first


def plan_landing(
    esdf: Esdf, p: np.ndarray, radius_m: float, rest_height_m: float, search_m: float = 4.0, clear_m: float = 0.03
) -> LandingPlan:
    """The landing from position p; rest_height_m is the drone's centre above the floor when it stands on it."""
    p = np.asarray(p, dtype=np.float64)
    g, vox, o = esdf.grid, esdf.voxel, esdf.origin
    nx, ny, nz = g.shape
    z = o[2] + vox * np.arange(nz)
    k_now = int(np.clip(np.floor((p[2] - o[2]) / vox), 0, nz - 1))
    col = g[:, :, : k_now + 1]
    solid = col <= 0.0
    has = solid.any(axis=2)
    k_top = k_now - np.argmax(solid[:, :, ::-1], axis=2)  # highest solid node at or below the drone
    above = np.minimum(k_top + 1, nz - 1)
    surf = np.where(has, z[above] - g[np.arange(nx)[:, None], np.arange(ny)[None, :], above], -np.inf)
    if not np.isfinite(surf).any():
        return LandingPlan(False, "no floor below the drone in the map", float("nan"), p[None])
    floor_z = float(surf[np.isfinite(surf)].min())
    k_lo = int(np.clip(np.ceil((floor_z + radius_m + 0.05 - o[2]) / vox), 0, nz - 1))
    if k_lo > k_now:
        k_lo = k_now
    room = g[:, :, k_lo : k_now + 1].min(axis=2)
    landable = (np.abs(surf - floor_z) < 0.06) & (room >= radius_m + clear_m)
    touch = lambda xy: np.array([xy[0], xy[1], floor_z + rest_height_m])  # noqa: E731
    if _column_free(esdf, p, floor_z, radius_m + clear_m):
        return LandingPlan(True, "", floor_z, np.stack([p, touch(p[:2])]))
    # the nearest landable column reachable in a straight line at this altitude
    ii, jj = np.nonzero(landable)
    if len(ii) == 0:
        return LandingPlan(False, "no free floor anywhere in the map", floor_z, p[None])
    xy = np.stack([o[0] + vox * ii, o[1] + vox * jj], axis=1)
    dist = np.hypot(xy[:, 0] - p[0], xy[:, 1] - p[1])
    for n in np.argsort(dist, kind="stable"):
        if dist[n] > search_m:
            break
        spot = np.array([xy[n, 0], xy[n, 1], p[2]])
        if _segment_free(esdf, p, spot, radius_m + clear_m) and _column_free(esdf, spot, floor_z, radius_m + clear_m):
            return LandingPlan(True, "", floor_z, np.stack([p, spot, touch(spot[:2])]), float(dist[n]))
    return LandingPlan(
        False,
        f"no free floor below the drone or within {search_m:.1f} m it can reach at {p[2]:.2f} m: holding",
        floor_z,
        p[None],
    )


def _segment_free(esdf: Esdf, a: np.ndarray, b: np.ndarray, need: float) -> bool:
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / (0.5 * esdf.voxel))) + 1)
    pts = a[None] + (b - a)[None] * np.linspace(0, 1, n)[:, None]
    return bool((esdf.query_planar_np(pts.T) >= need).all())


def _column_free(esdf: Esdf, p: np.ndarray, floor_z: float, need: float) -> bool:
    """Room for the drone from p straight down to just above the floor (where the floor itself is near)."""
    bottom = floor_z + need + 0.02
    if p[2] <= bottom:
        return True
    return _segment_free(esdf, p, np.array([p[0], p[1], bottom]), need)


def landing_reference(plan: LandingPlan, speed_h_mps: float, speed_v_mps: float, yaw: float):
    """(times, states [p, v, yaw]) along the plan's waypoints: sideways at speed_h, down at speed_v."""
    w = plan.waypoints
    times, states = [0.0], []
    for a, b in zip(w[:-1], w[1:]):
        d = b - a
        speed = speed_v_mps if abs(d[2]) > np.hypot(d[0], d[1]) else speed_h_mps
        times.append(times[-1] + max(np.linalg.norm(d) / speed, 0.1))
    times = np.array(times)
    # a sample every 0.1 s so the tracker's velocity feed-forward is the leg's speed, not a jump
    t = np.arange(0.0, times[-1] + 1e-9, 0.1)
    t = np.append(t, times[-1]) if t[-1] < times[-1] - 1e-9 else t
    pos = np.stack([np.interp(t, times, w[:, i]) for i in range(3)], axis=1)
    vel = np.gradient(pos, t, axis=0) if len(t) > 1 else np.zeros_like(pos)
    vel[-1] = 0.0
    states = np.concatenate([pos, vel, np.full((len(t), 1), yaw)], axis=1)
    # hold the touchdown point afterwards
    t = np.append(t, t[-1] + 1e6)
    states = np.vstack([states, np.concatenate([pos[-1], [0.0, 0.0, 0.0, yaw]])])
    return t, states

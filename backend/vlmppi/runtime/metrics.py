"""Metrics of flown tracks, as the paper's Tables I-III define them: what a flight's summary reports and the
evaluation's tables aggregate."""

from __future__ import annotations

import numpy as np

from ..world.esdf import Esdf
from ..world.scene import Mission


def path_length(p: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def lateral_offsets(p: np.ndarray, mission: Mission) -> np.ndarray:
    """Signed lateral offset of each point, + = LEFT of the start->goal axis."""
    return (p - mission.start) @ mission.n_lat


def clearances(p: np.ndarray, esdf: Esdf, radius_m: float) -> np.ndarray:
    """Gap between the drone's bounding sphere and the nearest obstacle (ESDF - radius; a geofence the
    planner's map folds in is not an obstacle)."""
    return esdf.obstacles.query_np(p) - radius_m


def flight_summary(t: np.ndarray, p: np.ndarray, v: np.ndarray, mission: Mission, esdf: Esdf, radius_m: float) -> dict:
    length = path_length(p)
    time_s = float(t[-1] - t[0]) if len(t) else 0.0
    clr = clearances(p, esdf, radius_m)
    return {
        "time_s": round(time_s, 3),
        "path_length_m": round(length, 3),
        "avg_speed_mps": round(length / time_s, 3) if time_s > 0 else 0.0,
        "max_speed_mps": round(float(np.linalg.norm(v, axis=1).max()), 3),
        "mean_lateral_offset_m": round(float(lateral_offsets(p, mission).mean()), 3),
        "mean_altitude_m": round(float(p[:, 2].mean()), 3),
        "min_clearance_m": round(float(clr.min()), 3),
        "p5_clearance_m": round(float(np.percentile(clr, 5)), 3),
    }


def resample_by_arc_length(p: np.ndarray, n: int = 100) -> np.ndarray:
    """n points equally spaced in arc length along the polyline p."""
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(p[:1], n, axis=0)
    q = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(q, s, p[:, i]) for i in range(3)], axis=1)


def intra_mode_rmse(paths: list[np.ndarray], n: int = 100) -> float:
    """RMS distance of each trial's arc-length-resampled path to the mode's mean path."""
    if len(paths) < 2:
        return 0.0
    R = np.stack([resample_by_arc_length(p, n) for p in paths])  # (T, n, 3)
    mean = R.mean(axis=0)
    return float(np.sqrt(((R - mean) ** 2).sum(-1).mean()))


def active_time(t: np.ndarray, v: np.ndarray, moving_mps: float = 0.1) -> float:
    """Flight time without the idle start and end (paper Table II): first to last sample faster than
    ``moving_mps``."""
    speed = np.linalg.norm(v, axis=1)
    moving = np.nonzero(speed > moving_mps)[0]
    if len(moving) == 0:
        return 0.0
    return float(t[moving[-1]] - t[moving[0]])

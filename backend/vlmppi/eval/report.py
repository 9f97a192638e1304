"""Tables (Markdown and CSV), raw tracks, figures like the paper's and report.md, all from the trials.

Every number in a table is computed here from the raw tracks written beside it (and the scene's ESDF),
so anyone can recompute it.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..modes import BY_KEY, MODES
from ..runtime.metrics import active_time, clearances, intra_mode_rmse, lateral_offsets, path_length
from ..world.esdf import Esdf
from ..world.scene import Scene
from .trials import Trial

# the paper's own values (mean, std), labelled as the paper's wherever they are shown
PAPER_TABLE_I = {  # path length m, avg velocity m/s, avg lateral offset m (unsigned in the paper), RMSE m
    "shortest": ((8.30, 0.08), (1.06, 0.02), (0.15, 0.03), 0.091),
    "safe_center": ((8.36, 0.07), (0.97, 0.03), (0.19, 0.01), 0.090),
    "left_hug": ((8.83, 0.34), (1.03, 0.05), (0.46, 0.03), 0.131),
    "right_hug": ((8.91, 0.12), (1.01, 0.03), (0.88, 0.03), 0.158),
    "high_fly": ((12.49, 1.22), (0.95, 0.02), (0.33, 0.03), 0.215),
    "aggressive": ((8.39, 0.23), (1.27, 0.02), (0.17, 0.04), 0.215),
}
PAPER_TABLE_II = {  # time s, path m, latency s, safety m, lateral offset m, RMSE m
    "shortest": ((9.47, 0.35), (8.41, 0.29), (2.64, 0.25), (0.03, 0.00), (-0.13, 0.02), 0.115),
    "safe_center": ((10.75, 0.46), (8.34, 0.14), (2.86, 0.04), (0.04, 0.00), (-0.19, 0.01), 0.058),
    "left_hug": ((11.18, 1.14), (8.85, 0.19), (2.76, 0.16), (0.03, 0.00), (0.24, 0.02), 0.110),
    "right_hug": ((11.17, 1.15), (8.94, 0.11), (2.63, 0.12), (0.03, 0.00), (-0.64, 0.06), 0.111),
    "high_fly": ((16.55, 3.78), (10.64, 1.24), (2.75, 0.10), (0.02, 0.00), (0.13, 0.41), 0.641),
    "aggressive": ((7.90, 0.24), (8.26, 0.07), (2.36, 0.15), (0.03, 0.00), (-0.15, 0.06), 0.110),
}

MODES_COLUMNS = [
    "mode",
    "trials",
    "reached",
    "path_length_m",
    "path_length_m_std",
    "avg_speed_mps",
    "avg_speed_mps_std",
    "mean_lateral_offset_m",
    "mean_lateral_offset_m_std",
    "rmse_m",
]
LANGUAGE_COLUMNS = [
    "mode",
    "trials",
    "selected_intended",
    "collision_free",
    "active_time_s",
    "active_time_s_std",
    "path_length_m",
    "path_length_m_std",
    "latency_s",
    "latency_s_std",
    "p5_clearance_m",
    "p5_clearance_m_std",
    "mean_lateral_offset_m",
    "mean_lateral_offset_m_std",
    "rmse_m",
    "mean_altitude_m",
    "avg_speed_mps",
]


def _ms(vals):
    vals = list(vals)
    return (float(np.mean(vals)), float(np.std(vals))) if vals else (float("nan"), float("nan"))


def track_metrics(track: np.ndarray, scene: Scene, esdf: Esdf, radius_m: float) -> dict:
    t, p, v = track[:, 0], track[:, 1:4], track[:, 4:7]
    length = path_length(p)
    duration = float(t[-1] - t[0])
    clr = clearances(p, esdf, radius_m)
    active = active_time(t, v)
    return {
        "path_length_m": length,
        "avg_speed_mps": length / active if active > 0 else 0.0,
        "mean_lateral_offset_m": float(lateral_offsets(p, scene.mission).mean()),
        "mean_altitude_m": float(p[:, 2].mean()),
        "p5_clearance_m": float(np.percentile(clr, 5)),
        "active_time_s": active,
        "time_s": duration,
    }


def _by_mode(trials: list[Trial], scene: Scene, esdf: Esdf, radius_m: float):
    """(mode, its trials, their track metrics) for each mode that was flown, in catalog order."""
    for m in MODES:
        ts = [x for x in trials if x.mode == m.key]
        if ts:
            yield m, ts, [track_metrics(x.track, scene, esdf, radius_m) for x in ts]


def modes_table(trials: list[Trial], scene: Scene, esdf: Esdf, radius_m: float) -> list[dict]:
    rows = []
    for m, ts, ms in _by_mode(trials, scene, esdf, radius_m):
        row = {"mode": m.key, "trials": len(ts), "reached": sum(x.summary["reached_goal"] for x in ts)}
        for c in ("path_length_m", "avg_speed_mps", "mean_lateral_offset_m"):
            row[c], row[c + "_std"] = _ms(r[c] for r in ms)
        row["rmse_m"] = intra_mode_rmse([x.track[:, 1:4] for x in ts])
        rows.append(row)
    return rows


def language_table(trials: list[Trial], scene: Scene, esdf: Esdf, radius_m: float) -> list[dict]:
    rows = []
    for m, ts, ms in _by_mode(trials, scene, esdf, radius_m):
        first = [next((d for d in x.decisions if d["outcome"] == "ok"), None) for x in ts]
        lat = [d["latency_s"] for x in ts for d in x.decisions if d["outcome"] == "ok" and d["latency_s"] is not None]
        row = {
            "mode": m.key,
            "trials": len(ts),
            "selected_intended": sum(1 for d in first if d is not None and d["key"] == m.key) / len(ts),
            "collision_free": sum(1 for x in ts if not x.summary["collided"]) / len(ts),
        }
        for c in ("active_time_s", "path_length_m", "p5_clearance_m", "mean_lateral_offset_m"):
            row[c], row[c + "_std"] = _ms(r[c] for r in ms)
        row["latency_s"], row["latency_s_std"] = _ms(lat)
        row["rmse_m"] = intra_mode_rmse([x.track[:, 1:4] for x in ts])
        row["mean_altitude_m"] = float(np.mean([r["mean_altitude_m"] for r in ms]))
        row["avg_speed_mps"] = float(np.mean([r["avg_speed_mps"] for r in ms]))
        rows.append(row)
    return rows


def write_csv(rows: list[dict], columns: list[str], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()})


def write_tracks(trials: list[Trial], folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for x in trials:
        with (folder / f"{x.suite}_{x.mode}_{x.trial}.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "x", "y", "z", "vx", "vy", "vz", "yaw", "mode"])
            for row, mode in zip(x.track, x.track_modes):
                w.writerow([f"{v:.4f}" for v in row] + [mode])


def _pm(a, b, d=2):
    return f"{a:.{d}f} ± {b:.{d}f}"


def _paper_cells(values, n: int) -> str:
    """The paper's columns of a row: (mean, std) pairs and a last RMSE; dashes for a mode the paper lacks."""
    if values is None:
        return " | ".join(["—"] * n)
    return " | ".join([_pm(*v) for v in values[:-1]] + [f"{values[-1]:.3f}"])


def modes_markdown(rows: list[dict]) -> str:
    out = [
        "| mode | reached | path length [m] | avg speed [m/s] | lateral offset [m] | RMSE [m] "
        "| paper: path | paper: speed | paper: \\|lat\\| | paper: RMSE |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        paper = PAPER_TABLE_I.get(r["mode"])  # a plug-in mode has none
        out.append(
            f"| {BY_KEY[r['mode']].name} | {r['reached']}/{r['trials']} "
            f"| {_pm(r['path_length_m'], r['path_length_m_std'])} | {_pm(r['avg_speed_mps'], r['avg_speed_mps_std'])} "
            f"| {_pm(r['mean_lateral_offset_m'], r['mean_lateral_offset_m_std'])} "
            f"| {r['rmse_m']:.3f} | " + _paper_cells(paper, 4) + " |"
        )
    return "\n".join(out)


def language_markdown(rows: list[dict]) -> str:
    out = [
        "| mode | intended | collision-free | active time [s] | path [m] | latency [s] | p5 clearance [m] "
        "| lateral offset [m] | RMSE [m] | paper: time | paper: path | paper: latency | paper: lat. offset "
        "| paper: RMSE |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        paper = PAPER_TABLE_II.get(r["mode"])
        if paper is not None:
            paper = paper[:3] + paper[4:]  # the table shows no paper safety column
        out.append(
            f"| {BY_KEY[r['mode']].name} | {100 * r['selected_intended']:.0f} % | {100 * r['collision_free']:.0f} % "
            f"| {_pm(r['active_time_s'], r['active_time_s_std'])} | {_pm(r['path_length_m'], r['path_length_m_std'])} "
            f"| {_pm(r['latency_s'], r['latency_s_std'])} | {_pm(r['p5_clearance_m'], r['p5_clearance_m_std'])} "
            f"| {_pm(r['mean_lateral_offset_m'], r['mean_lateral_offset_m_std'])} | {r['rmse_m']:.3f} | "
            + _paper_cells(paper, 5)
            + " |"
        )
    return "\n".join(out)

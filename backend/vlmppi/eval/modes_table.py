"""The flight-core signature table: every mode flown by MPPI alone over N seeds (paper Table I),
with the checks the modes must pass (lateral sign, altitude, speed, clearance, repeatability)."""

from __future__ import annotations

import statistics

from ..config import Settings
from ..modes import MODES
from ..runtime.metrics import intra_mode_rmse
from ..world.scene import Scene
from .trials import run_trials

COLUMNS = (
    "time_s",
    "path_length_m",
    "avg_speed_mps",
    "mean_lateral_offset_m",
    "mean_altitude_m",
    "min_clearance_m",
    "p5_clearance_m",
)


def modes_table(
    settings: Settings,
    scene: Scene,
    trials: int = 5,
    workers: int = 1,
    modes: list[int] | None = None,
    progress: bool = False,
) -> dict:
    modes = list(range(len(MODES))) if modes is None else modes
    results = run_trials(settings, scene, "modes", trials, workers, progress, modes=[MODES[m].key for m in modes])
    rows = {}
    for m in modes:
        rs = [r for r in results if r.mode == MODES[m].key]
        summaries = [r.summary for r in rs]
        row = {
            "trials": len(rs),
            "reached": sum(s["reached_goal"] for s in summaries),
            "collisions": sum(s["collided"] for s in summaries),
        }
        for c in COLUMNS:
            vals = [s[c] for s in summaries]
            row[c] = round(statistics.mean(vals), 3)
            row[c + "_std"] = round(statistics.pstdev(vals), 3)
        row["rmse_m"] = round(intra_mode_rmse([r.track[:, 1:4] for r in rs]), 3)
        rows[MODES[m].key] = row
    return {
        "scene": scene.name,
        "trials": trials,
        "modes": rows,
        "checks": signature_checks(rows),
        "all_reached": all(r["reached"] == r["trials"] and r["collisions"] == 0 for r in rows.values()),
    }


def signature_checks(rows: dict) -> dict:
    """The behavioural signatures of the flight-core issue, each True/False (None when a mode is absent)."""

    def get(k, c):
        return rows[k][c] if k in rows else None

    checks = {}
    if "left_hug" in rows:
        checks["left_hug_lateral_gt_0.3"] = get("left_hug", "mean_lateral_offset_m") > 0.3
    if "right_hug" in rows:
        checks["right_hug_lateral_lt_-0.3"] = get("right_hug", "mean_lateral_offset_m") < -0.3
    if "high_fly" in rows and "shortest" in rows:
        checks["high_fly_altitude_ge_shortest_plus_0.5"] = (
            get("high_fly", "mean_altitude_m") >= get("shortest", "mean_altitude_m") + 0.5
        )
    if "aggressive" in rows:
        speeds = {k: r["avg_speed_mps"] for k, r in rows.items()}
        times = {k: r["time_s"] for k, r in rows.items()}
        checks["aggressive_fastest"] = max(speeds, key=speeds.get) == "aggressive"
        checks["aggressive_shortest_time"] = min(times, key=times.get) == "aggressive"
        if "safe_center" in rows:
            checks["aggressive_speed_ge_1.2x_safe_center"] = speeds["aggressive"] >= 1.2 * speeds["safe_center"]
    if "safe_center" in rows:
        p5 = {k: r["p5_clearance_m"] for k, r in rows.items()}
        checks["safe_center_largest_p5_clearance"] = max(p5, key=p5.get) == "safe_center"
    for k, r in rows.items():
        if k != "high_fly":
            checks[f"{k}_rmse_le_0.25"] = r["rmse_m"] <= 0.25
    return checks


def format_table(table: dict) -> str:
    head = ("mode", "ok", "time s", "path m", "speed m/s", "lat m", "alt m", "p5 clr m", "RMSE m")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for k, r in table["modes"].items():
        lines.append(
            "| "
            + " | ".join(
                [
                    k,
                    f"{r['reached']}/{r['trials']}",
                    *(
                        f"{r[c]:.2f} ± {r[c + '_std']:.2f}"
                        for c in (
                            "time_s",
                            "path_length_m",
                            "avg_speed_mps",
                            "mean_lateral_offset_m",
                            "mean_altitude_m",
                            "p5_clearance_m",
                        )
                    ),
                    f"{r['rmse_m']:.3f}",
                ]
            )
            + " |"
        )
    lines.append("")
    for name, ok in table["checks"].items():
        lines.append(f"- [{'x' if ok else ' '}] {name}")
    return "\n".join(lines)

"""The console's telemetry snapshot (server.models.Telemetry), built the same way live and in replay."""

from __future__ import annotations

import threading
import time

import numpy as np

from ..modes import MODES

DECISION_FIELDS = ("t_query", "t_applied", "instruction", "selector", "outcome", "index", "key", "reason", "latency_s")


def decision_out(d: dict | None, with_prompt: bool = False) -> dict | None:
    """A decision for the API; ``with_prompt`` adds the prompt the selector was asked (the decision log
    shows it; the 25 Hz telemetry leaves it out)."""
    if d is None:
        return None
    out = {k: d.get(k) for k in DECISION_FIELDS}
    if with_prompt:
        out["prompt"] = d.get("prompt") or ""
    return out


def mode_out(settings, index: int, enabled: bool) -> dict:
    """One entry of /api/modes: the catalog's fields, whether it is on the menu, its guide parameters."""
    m = MODES[index]
    params = getattr(settings.modes, m.key).model_dump()
    return {
        "index": m.index,
        "key": m.key,
        "name": m.name,
        "colour": m.colour,
        "description": m.description,
        "enabled": bool(enabled),
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in params.items()},
    }


def candidates_out(modes: list[int], states, feasible, enabled: list[bool]) -> list[dict]:
    """Each mode's optimal trajectory for the page and the 3D view (every second waypoint is enough)."""
    out = []
    for row, k in enumerate(modes):
        pts = np.asarray(states[row])[::2, 0:3]
        out.append(
            {
                "index": k,
                "key": MODES[k].key,
                "colour": MODES[k].colour,
                "feasible": bool(feasible[row]),
                "enabled": bool(enabled[k]),
                "points": np.round(pts, 3).tolist(),
            }
        )
    return out


def console_snapshot(
    seq: int,
    tel: dict,
    scene_name: str,
    start,
    goal,
    selector_name: str,
    reads_image: bool,
    last_decision: dict | None,
    candidates: list[dict],
    fpv_frame: int,
    replay: dict | None = None,
) -> dict:
    """``tel`` is MissionLoop.telemetry (or its record); the rest is what the console adds around it."""
    sel = tel.get("selector") or {"status": "idle", "latency_estimate_s": 0.0, "failures_in_row": 0}
    snap = {
        k: tel[k]
        for k in (
            "t",
            "flight_state",
            "hold_reason",
            "mode",
            "mode_index",
            "mode_source",
            "position",
            "velocity",
            "yaw",
            "speed_mps",
            "altitude_m",
            "clearance_m",
            "instruction",
            "planner_ms",
        )
    }
    snap.update(
        seq=seq,
        scene=scene_name,
        start=list(map(float, start)),
        goal=list(map(float, goal)),
        fpv_frame=fpv_frame,
        candidates=candidates,
        selector={
            "name": selector_name,
            "reads_image": reads_image,
            "status": sel["status"],
            "latency_estimate_s": sel["latency_estimate_s"],
            "failures_in_row": sel["failures_in_row"],
            "last_decision": decision_out(last_decision),
        },
    )
    snap["t"] = round(float(snap["t"]), 3)
    if replay is not None:
        snap["replay"] = replay
    return snap


class FrameSource:
    """The latest FPV JPEG and who waits for it: the MJPEG stream, /api/fpv.jpg (live and replay alike)."""

    def _init_frames(self) -> None:
        self._frame_id = 0
        self._frame: bytes | None = None
        self._frame_cond = threading.Condition()
        self._watchers = 0
        self._last_fpv_request = 0.0

    def _put_frame(self, jpeg: bytes) -> None:
        with self._frame_cond:
            self._frame = jpeg
            self._frame_id += 1
            self._frame_cond.notify_all()

    def fpv_wanted(self) -> bool:
        return self._watchers > 0 or time.monotonic() - self._last_fpv_request < 2.0

    def latest_frame(self) -> tuple[int, bytes | None]:
        self._last_fpv_request = time.monotonic()
        return self._frame_id, self._frame

    def wait_frame(self, after: int, timeout: float = 1.0) -> tuple[int, bytes | None]:
        with self._frame_cond:
            self._frame_cond.wait_for(lambda: self._frame_id > after, timeout=timeout)
            return self._frame_id, self._frame

    def watch(self, delta: int) -> None:
        with self._frame_cond:
            self._watchers = max(0, self._watchers + delta)

"""The summary of a mission that ended (the page's #summary): outcome, time, path, the modes flown and who chose
them, the smallest clearance."""

from __future__ import annotations

import numpy as np

from ..messages import MissionSummary, ModeTime
from .metrics import clearances, path_length


def mission_summary(loop, record: str | None = None) -> MissionSummary:
    track = loop.track
    p = np.array([s.p for s in track]) if track else np.zeros((0, 3))
    t_end = track[-1].t if track else 0.0
    time_s = float(t_end - track[0].t) if len(track) > 1 else 0.0
    length = path_length(p)
    finite = p[np.all(np.isfinite(p), axis=1)] if len(p) else p
    min_clr = None
    if len(finite):
        min_clr = round(float(clearances(finite, loop.esdf, loop.settings.vehicle.radius_m).min()), 3)
    # time in each mode from the timeline of switches ({t, key, source}), to the end of the flight
    spans: dict[str, list] = {}
    timeline = loop.timeline
    for i, seg in enumerate(timeline):
        t1 = timeline[i + 1]["t"] if i + 1 < len(timeline) else t_end
        entry = spans.setdefault(seg["key"], [0.0, []])
        entry[0] += max(0.0, float(t1) - float(seg["t"]))
        if seg["source"] not in entry[1]:
            entry[1].append(seg["source"])
    reason = loop.fault_reason or ""
    contact = getattr(loop.vehicle, "contact_geom", None)
    if not reason and loop.outcome == "collision" and contact:
        reason = f"contact with {contact}"
    safety = getattr(loop, "safety", None)
    if not reason and safety is not None and loop.outcome in ("link_lost", "odometry_lost", "emergency_stop"):
        reason = safety.summary().get("reason", "")
    return MissionSummary(
        outcome=loop.outcome or "stopped",
        reason=reason,
        time_s=round(time_s, 2),
        path_length_m=round(length, 2),
        avg_speed_mps=round(length / time_s, 2) if time_s > 0 else 0.0,
        min_clearance_m=min_clr,
        modes=[ModeTime(key=k, time_s=round(v[0], 2), sources=v[1]) for k, v in spans.items() if v[0] > 0],
        record=record,
    )

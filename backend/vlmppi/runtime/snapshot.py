"""The console's telemetry snapshot (messages.Telemetry), built the same way live and in replay."""

from __future__ import annotations

import threading
import time

import numpy as np

from ..messages import Candidate, Decision, FlightTelemetry, ModeInfo, SelectorStatus, SelectorTelemetry, Telemetry
from ..modes import MODES


def mode_out(settings, index: int, enabled: bool, params=None) -> ModeInfo:
    """One entry of /api/modes: the catalog's fields, whether it is on the menu, its guide parameters (the
    settings', or ``params``: a replay shows the recorded ones)."""
    m = MODES[index]
    params = settings.modes.params(m.key) if params is None else params
    return ModeInfo(
        index=m.index,
        key=m.key,
        name=m.name,
        colour=m.colour,
        colour_name=m.colour_name,
        description=m.description,
        enabled=bool(enabled),
        params={k: list(v) if isinstance(v, tuple) else v for k, v in params.model_dump().items()},
        params_schema=type(params).model_json_schema(),
    )


def candidates_out(modes: list[int], states, feasible, enabled: list[bool], stalled=None) -> list[Candidate]:
    """Each mode's optimal trajectory for the page and the 3D view (every second waypoint is enough)."""
    out = []
    stalled = [False] * len(modes) if stalled is None else stalled
    for row, k in enumerate(modes):
        pts = np.asarray(states[row])[::2, 0:3]
        out.append(
            Candidate(
                index=k,
                key=MODES[k].key,
                colour=MODES[k].colour,
                feasible=bool(feasible[row]),
                enabled=bool(enabled[k]),
                stalled=bool(stalled[row]),
                points=np.round(pts, 3).tolist(),
            )
        )
    return out


def console_snapshot(
    seq: int,
    tel: FlightTelemetry | dict,
    scene_name: str,
    start,
    goal,
    selector_name: str,
    reads_image: bool,
    last_decision: Decision | dict | None,
    candidates: list[Candidate],
    fpv_frame: int,
    replay: dict | None = None,
) -> Telemetry:
    """``tel`` is MissionLoop.telemetry (or its record); the rest is what the console adds around it."""
    tel = FlightTelemetry.model_validate(tel)
    sel = tel.selector or SelectorTelemetry(status="idle", latency_estimate_s=0.0, failures_in_row=0)
    return Telemetry(
        **{k: getattr(tel, k) for k in FlightTelemetry.model_fields if k != "selector"},
        seq=seq,
        scene=scene_name,
        start=list(map(float, start)),
        goal=list(map(float, goal)),
        fpv_frame=fpv_frame,
        candidates=candidates,
        selector=SelectorStatus(
            **sel.model_dump(),
            name=selector_name,
            reads_image=reads_image,
            last_decision=None if last_decision is None else _without_prompt(Decision.model_validate(last_decision)),
        ),
        replay=replay,
    ).model_copy(update={"t": round(float(tel.t), 3)})


def _without_prompt(d: Decision) -> Decision:
    """The 25 Hz stream carries the decision without its prompt (a few kB); GET /api/decisions has it."""
    return d.model_copy(update={"prompt": ""}) if d.prompt else d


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

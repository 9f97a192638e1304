"""A recorded flight played back through the console: what `vlmppi replay` runs behind the API.

It answers the same calls as MissionService (snapshot, decisions, FPV frames, the trail, the scene), so
the page and the 3D view show a record exactly as they show a live flight, at the record's time ``t``
on a timeline that plays, pauses and seeks. Every control command is refused with the reason.
"""

from __future__ import annotations

import bisect
import json
import threading
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..config import CameraConfig, Settings
from ..grounding.camera import PinholeCamera
from ..messages import ConsoleEvent, Decision, ModeInfo, ReplayState, Telemetry
from ..modes import MODES
from ..world.scene import Mission, Scene, StaticGeom
from .records import RecordError, read_record
from .service import CommandError
from .snapshot import FrameSource, candidates_out, console_snapshot, mode_out


def scene_from_info(info: dict) -> Scene:
    geoms = [
        StaticGeom(
            type=g["type"],
            size=np.array(g["size"]),
            pos=np.array(g["pos"]),
            mat=np.array(g["mat"]).reshape(3, 3),
            name=g.get("name", ""),
            vertices=None if g.get("vertices") is None else np.array(g["vertices"]),
        )
        for g in info["geoms"]
    ]
    mission = Mission(start=np.array(info["start"], dtype=float), goal=np.array(info["goal"], dtype=float))
    extent = info.get("extent")  # a world that was a scan: its bounds
    return Scene(
        name=info["name"],
        path=Path(info.get("path", "")),
        mission=mission,
        geoms=geoms,
        notes=info.get("notes", ""),
        extent=None if extent is None else (np.array(extent[0]), np.array(extent[1])),
    )


def _placeholder_jpeg(width: int, height: int, text: str) -> bytes:
    from PIL import Image, ImageDraw

    from ..grounding.overlay import encode_jpeg

    img = Image.new("RGB", (width, height), (18, 20, 24))
    d = ImageDraw.Draw(img)
    w = d.textlength(text)
    d.text(((width - w) / 2, height / 2 - 6), text, fill=(150, 156, 165))
    return encode_jpeg(np.asarray(img))


class _Timeline:
    """(t, value) pairs sorted by t; ``at(t)`` is the last one at or before t."""

    def __init__(self, items: list[tuple[float, object]]):
        self.t = [float(x[0]) for x in items]
        self.values = [x[1] for x in items]

    def index(self, t: float) -> int:
        return bisect.bisect_right(self.t, t + 1e-9) - 1

    def at(self, t: float):
        i = self.index(t)
        return self.values[i] if i >= 0 else None


class ReplayService(FrameSource):
    def __init__(self, settings: Settings, path: Path, speed: float = 1.0, rate_hz: float = 50.0):
        self.settings = settings
        self.path = Path(path)
        rec = read_record(self.path)
        info = rec.info
        self.record = rec
        self.scene = scene_from_info(info)
        self.camera = PinholeCamera.from_config(CameraConfig(**info["camera"]))
        tel = rec.messages.get("/telemetry")
        if not tel:
            raise RecordError(f"{self.path} holds no telemetry: nothing to replay")
        flown = max((max(m["modes"]) for _, m in rec.messages.get("/plan", []) if m["modes"]), default=-1)
        if flown >= len(MODES):
            raise RecordError(
                f"{self.path} was flown with {flown + 1} modes, {len(MODES)} are registered here: "
                "load its plug-ins with --mode-plugin FILE"
            )
        self.tel = _Timeline([(m["t"], m) for _, m in tel])
        self.plans = _Timeline([(m["t"], m) for _, m in rec.messages.get("/plan", [])])
        frames = rec.messages.get("/fpv/image") or rec.messages.get("/selector/image") or []
        self.frames = _Timeline([(t, bytes(m.data)) for t, m in frames])
        self.queries = [m for _, m in rec.messages.get("/selector/query", [])]
        self.commands = [(m["t"], m) for _, m in rec.messages.get("/operator/command", [])]
        self.answers = {round(m["t_query"], 4): m for _, m in rec.messages.get("/selector/answer", [])}
        t0 = info.get("t0_ns", 0) / 1e9
        self.log = [  # the record's /log as the event list, shown up to the replay's time
            ConsoleEvent(
                seq=i + 1,
                t=round(t, 3),
                wall_time=round(t0 + t, 3),
                source="record",
                kind="log",
                level="warning" if int(getattr(m, "level", 2)) >= 3 else "info",
                text=str(getattr(m, "message", ""))[:500],
            )
            for i, (t, m) in enumerate(rec.messages.get("/log", []))
        ]
        meta = rec.metadata.get("vlmppi.flight", {})
        name = meta.get("selector") or (self.queries[0]["selector"] if self.queries else "none")
        self.selector = SimpleNamespace(name=name, reads_image=any(q.get("image_sent") for q in self.queries))
        self.positions = np.array([m["position"] for m in self.tel.values])
        self.duration_s = self.tel.t[-1]
        self.complete = rec.complete
        self.time_scale = float(speed)
        self.vehicle_kind = "replay"  # the record is flown already: no vehicle to command
        self.rate_hz = rate_hz
        self._init_frames()
        self._lock = threading.Lock()
        self._t = self.tel.t[0]
        self._playing = False
        self._speed = float(speed)
        self._shown_frame = -1
        self._seq = 0
        self._snapshot: tuple[Telemetry, str] | None = None
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, name="replay", daemon=True)
        if not self.frames.t:  # a headless flight renders no FPV: say so where the image would be
            self._put_frame(
                _placeholder_jpeg(
                    self.camera.width,
                    self.camera.height,
                    "no FPV frames in this record (a headless flight renders none)",
                )
            )
        self._publish()

    # --- the timeline --------------------------------------------------------------------------------

    def start_thread(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self.thread.is_alive():
            self.thread.join(timeout=3)

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        last = time.monotonic()
        while not self._stop.wait(period):
            now = time.monotonic()
            with self._lock:
                if self._playing:
                    self._t = min(self.duration_s, self._t + (now - last) * self._speed)
                    if self._t >= self.duration_s:
                        self._playing = False
                    self._publish()
            last = now

    is_replay = True
    record_path = None  # a replay writes no record

    def replay_state(self) -> ReplayState:
        return ReplayState(
            file=str(self.path),
            duration_s=round(self.duration_s, 3),
            t=round(self._t, 3),
            playing=self._playing,
            speed=self._speed,
            complete=self.complete,
        )

    def replay_control(self, action: str, t: float | None = None, speed: float | None = None) -> ReplayState:
        with self._lock:
            if speed is not None:
                self._speed = float(speed)
                self.time_scale = self._speed
            if action == "play":
                if self._t >= self.duration_s:
                    self._t = self.tel.t[0]  # play at the end starts over
                self._playing = True
            elif action == "pause":
                self._playing = False
            elif action == "seek":
                if t is None:
                    raise CommandError("seek needs t: the record time to jump to, in seconds", 422)
                if not 0.0 <= t <= self.duration_s:
                    raise CommandError(f"t = {t:g} s is outside the record (0 .. {self.duration_s:.2f} s)", 422)
                self._t = float(t)
            self._publish()
            return self.replay_state()

    # --- what the console reads ----------------------------------------------------------------------

    def _decisions_at(self, t: float) -> list[dict]:
        out = []
        for q in self.queries:
            if q["t_query"] > t + 1e-9:
                break
            a = self.answers.get(round(q["t_query"], 4))
            if a is not None and a.get("t_applied") is not None and a["t_applied"] <= t + 1e-9:
                out.append(a)
            else:
                out.append(
                    {
                        **q,
                        "outcome": "pending",
                        "index": None,
                        "key": None,
                        "reason": "",
                        "latency_s": None,
                        "t_applied": None,
                    }
                )
        return out

    def _publish(self) -> None:
        t = self._t
        tel = self.tel.at(t)
        plan = self.plans.at(t)
        candidates = []
        if plan is not None:
            candidates = candidates_out(
                plan["modes"], np.asarray(plan["points"]), plan["feasible"], plan["enabled"], plan.get("stalled")
            )
        fi = self.frames.index(t)
        if fi >= 0 and fi != self._shown_frame:
            self._shown_frame = fi
            self._put_frame(self.frames.values[fi])
        decisions = self._decisions_at(t)
        self._seq += 1
        m = self.scene.mission
        snap = console_snapshot(
            self._seq,
            tel,
            self.scene.name,
            m.start,
            m.goal,
            self.selector.name,
            self.selector.reads_image,
            decisions[-1] if decisions else None,
            candidates,
            self._frame_id,
            replay=self.replay_state(),
        )
        shown = [e.seq for e in getattr(self, "log", []) if e.t <= t + 1e-9]
        snap = snap.model_copy(update={"events_seq": shown[-1] if shown else 0, "time_scale": self._speed})
        self._snapshot = (snap, snap.model_dump_json())  # one object, so readers see a matching pair

    def snapshot(self) -> Telemetry:
        return self._snapshot[0]

    def snapshot_json(self) -> tuple[int, str]:
        """(seq, the snapshot as JSON): what the WebSocket sends, serialised once for every viewer."""
        snap, text = self._snapshot
        return snap.seq, text

    def decisions(self) -> list[Decision]:
        return [Decision.model_validate(d) for d in self._decisions_at(self._t)]

    def events_since(self, after: int = 0, limit: int = 200) -> list[ConsoleEvent]:
        shown = [e for e in self.log if e.t <= self._t + 1e-9 and e.seq > after]
        return shown[-limit:]

    fault_reason = None  # a replay never faults the way a loop does: its record says what happened

    def trail(self) -> np.ndarray:
        return self.positions[: self.tel.index(self._t) + 1][-2000:]

    def mode_info(self, index: int) -> ModeInfo:
        plan = self.plans.at(self._t)  # on the menu as recorded, with the parameters it flew with at this time
        return mode_out(self.settings, index, plan["enabled"][index] if plan else True, self._params_at(index))

    def _params_at(self, index: int):
        """The mode's parameters as recorded (at the start, then each accepted live change up to now); None
        (today's config) for a record that has none or whose values this version no longer takes."""
        key = MODES[index].key
        start = self.record.metadata.get("vlmppi.modes", {}).get(key)
        if start is None:
            return None
        values = json.loads(start)
        for t, c in self.commands:
            if t > self._t:
                break
            if c["command"] == "patch_mode" and c["ok"] and c["args"].get("mode") == key and c["args"].get("params"):
                values.update(c["args"]["params"])
        try:
            return type(self.settings.modes.params(key)).model_validate(values)
        except ValueError:
            return None

    # --- control: refused ----------------------------------------------------------------------------

    @property
    def refusal(self) -> str:
        return (
            f"this console replays a recorded flight ({self.path.name}): controls are disabled; "
            f"run `vlmppi serve` to fly"
        )

    def _refuse(self, *a, **kw):
        raise CommandError(self.refusal, 409)

    start_mission = hold = resume = land = reset = command = lock_mode = patch_mode = _refuse
    arm = takeoff = emergency_stop = _refuse

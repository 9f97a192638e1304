"""Flight records: every flight as one MCAP file, crash-safe, that opens in Foxglove with no setup.

Foxglove's well-known schemas (protobuf, through foxglove-sdk) carry what Foxglove draws: the scene's
obstacles and the six candidates (SceneUpdate), the drone's pose (FrameTransform), the FPV overlay and
the images sent to the selector (CompressedImage), events (Log). JSON channels with a JSON schema carry
what the console replays and the plots read: telemetry, the plan, selector queries and answers,
operator commands, the scene's geometry. Message log times are the flight's clock (sim time under
SimClock) from the wall time the flight started, so a headless flight keeps its real timeline.

Crash safety: a thread closes the open chunk and flushes the file every ``flush_s`` (<= 1 s), so a
process killed with SIGKILL leaves a file that reads back (``records.read_record``) up to its last
flush. A record that cannot be written costs one warning and nothing else: the flight flies on.
(The Python ``mcap`` writer has no public way to close a chunk on a timer; foxglove-sdk's writer has
``flush()``. Reading uses the ``mcap`` library.)
"""

from __future__ import annotations

import functools
import json
import logging
import threading
import time
from datetime import datetime
from pathlib import Path

import numpy as np

from .. import __version__
from ..modes import MODES

log = logging.getLogger(__name__)

TOPICS = {
    "/scene/info": "json: the scene's geoms, mission and camera, once (what replay rebuilds the world from)",
    "/scene": "foxglove.SceneUpdate: obstacles, start and goal, once",
    "/telemetry": "json: pose, velocity, mode and its source, clearance, flight state, at the PID rate",
    "/tf": "foxglove.FrameTransform: world -> drone at the PID rate; drone -> fpv once",
    "/plan": "json: the six optimal trajectories, feasibility, the flown mode, at the planning rate",
    "/candidates": "foxglove.SceneUpdate: the six candidates in their colours, the flown one thicker",
    "/fpv/image": "foxglove.CompressedImage: the FPV overlay frames as rendered (JPEG)",
    "/fpv/calibration": "foxglove.CameraCalibration: the FPV pinhole, once",
    "/selector/query": "json: each query's prompt, instruction, menu and predicted state",
    "/selector/image": "foxglove.CompressedImage: the image sent with each query (JPEG)",
    "/selector/answer": "json: each answer: index, reason, latency, outcome",
    "/operator/command": "json: every operator command and its result",
    "/log": "foxglove.Log: mode switches, holds, commands, the outcome",
}
TELEMETRY_FIELDS = (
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
    "selector",
)


def _json_schema(name: str, required: tuple[str, ...], props: dict | None = None) -> dict:
    return {"title": name, "type": "object", "required": list(required), "properties": props or {}}


def _geom_dict(g) -> dict:
    return {
        "type": int(g.type),
        "name": g.name,
        "size": np.round(g.size, 6).tolist(),
        "pos": np.round(g.pos, 6).tolist(),
        "mat": np.round(g.mat, 9).reshape(-1).tolist(),
        "vertices": None if g.vertices is None else np.round(g.vertices, 6).tolist(),
    }


def scene_info(scene, camera_cfg: dict) -> dict:
    m = scene.mission
    lo, hi = scene.bounds()
    return {
        "name": scene.name,
        "path": str(scene.path),
        "start": m.start.tolist(),
        "goal": m.goal.tolist(),
        "bounds": [np.asarray(lo).tolist(), np.asarray(hi).tolist()],
        "notes": scene.notes,
        "geoms": [_geom_dict(g) for g in scene.geoms],
        "camera": camera_cfg,
    }


class _SinkErrors(logging.Filter):
    """foxglove-sdk reports a failed write (a full disk) as a warning per message logged, and does not raise;
    this drops those lines and raises a flag, so the recorder finds out at once and says it once."""

    def __init__(self):
        super().__init__()
        self.seen = threading.Event()

    def filter(self, record: logging.LogRecord) -> bool:
        if "error logging message" in record.getMessage():
            self.seen.set()
            return False
        return True


_SINK_ERRORS = _SinkErrors()
logging.getLogger("foxglove.log_sink_set").addFilter(_SINK_ERRORS)


def _safe(fn):
    """A failed write turns the recorder off with one warning; the flight never sees the error."""

    @functools.wraps(fn)
    def wrapper(self, *a, **kw):
        if self.dead:
            return None
        try:
            with self._lock:
                out = fn(self, *a, **kw)
                if _SINK_ERRORS.seen.is_set():  # some write failed: if it was ours, flush raises
                    _SINK_ERRORS.seen.clear()
                    self._writer.flush()
                return out
        except Exception as e:
            self._die(f"writing {self.path} failed ({type(e).__name__}: {e}); the rest of this flight is not recorded")
            return None

    return wrapper


class NullRecorder:
    """What a flight talks to when it is not recorded."""

    path = None
    dead = True

    def __getattr__(self, name):
        return lambda *a, **kw: None


class FlightRecorder:
    def __init__(self, path: Path, scene, camera_cfg: dict, meta: dict, flush_s: float = 1.0, jpeg_quality: int = 80):
        import foxglove
        from foxglove import channels as fc
        from foxglove.mcap import MCAPCompression, MCAPWriteOptions

        self.path = Path(path)
        self.dead = False
        self._lock = threading.RLock()
        self._jpeg_quality = jpeg_quality
        self._t0_ns = time.time_ns()
        self._ctx = ctx = foxglove.Context()
        self._writer = foxglove.open_mcap(
            self.path,
            context=ctx,
            writer_options=MCAPWriteOptions(
                compression=MCAPCompression.Zstd, chunk_size=1 << 20, compression_threads=0
            ),
        )
        json_channel = lambda topic, title, req: foxglove.Channel(  # noqa: E731
            topic,
            context=ctx,
            message_encoding="json",
            schema=foxglove.Schema(
                name=title, encoding="jsonschema", data=json.dumps(_json_schema(title, req)).encode()
            ),
        )
        self._ch = {
            "/scene/info": json_channel(
                "/scene/info", "vlmppi.SceneInfo", ("name", "start", "goal", "geoms", "camera")
            ),
            "/telemetry": json_channel("/telemetry", "vlmppi.Telemetry", TELEMETRY_FIELDS),
            "/plan": json_channel("/plan", "vlmppi.Plan", ("t", "modes", "feasible", "enabled", "selected", "points")),
            "/selector/query": json_channel(
                "/selector/query", "vlmppi.SelectorQuery", ("t_query", "instruction", "prompt")
            ),
            "/selector/answer": json_channel("/selector/answer", "vlmppi.SelectorAnswer", ("t_query", "outcome")),
            "/operator/command": json_channel("/operator/command", "vlmppi.OperatorCommand", ("t", "command", "ok")),
            "/scene": fc.SceneUpdateChannel("/scene", context=ctx),
            "/candidates": fc.SceneUpdateChannel("/candidates", context=ctx),
            "/tf": fc.FrameTransformChannel("/tf", context=ctx),
            "/fpv/image": fc.CompressedImageChannel("/fpv/image", context=ctx),
            "/fpv/calibration": fc.CameraCalibrationChannel("/fpv/calibration", context=ctx),
            "/selector/image": fc.CompressedImageChannel("/selector/image", context=ctx),
            "/log": fc.LogChannel("/log", context=ctx),
        }
        self.counts = {topic: 0 for topic in self._ch}
        self._last_mode: tuple | None = None
        self._writer.write_metadata(
            "vlmppi.flight", {k: str(v) for k, v in {**meta, "version": __version__, "t0_ns": self._t0_ns}.items()}
        )
        self._write_scene(scene, camera_cfg)
        self._flush_s = float(flush_s)
        self._stop = threading.Event()
        self._flusher = threading.Thread(target=self._flush_loop, name="record-flush", daemon=True)
        self._flusher.start()

    # --- plumbing ----------------------------------------------------------------------------------

    def _ns(self, t: float) -> int:
        return self._t0_ns + int(round(float(t) * 1e9))

    def _stamp(self, t: float):
        from foxglove.messages import Timestamp

        ns = self._ns(t)
        return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def _log(self, topic: str, msg, t: float) -> None:
        self._ch[topic].log(msg, log_time=self._ns(t))
        self.counts[topic] += 1

    def _die(self, why: str) -> None:
        if not self.dead:
            self.dead = True
            log.warning("flight record: %s", why)
            try:
                self._writer.close()  # let go of the file now (what was flushed stays readable)
            except Exception:
                pass

    def _flush_loop(self) -> None:
        while not self._stop.wait(self._flush_s):
            if self.dead:
                return
            try:
                with self._lock:
                    self._writer.flush()
            except Exception as e:
                self._die(f"flushing {self.path} failed ({type(e).__name__}: {e})")

    # --- what a flight writes ----------------------------------------------------------------------

    def _write_scene(self, scene, camera_cfg: dict) -> None:
        from foxglove import messages as fm

        info = scene_info(scene, camera_cfg)
        info["t0_ns"] = self._t0_ns
        self._log("/scene/info", info, 0.0)
        from scipy.spatial import ConvexHull  # here, not at import: a flight without a record needs no scipy
        from scipy.spatial.transform import Rotation

        cubes, spheres, cylinders, triangles = [], [], [], []
        grey = fm.Color(r=0.69, g=0.65, b=0.59, a=1.0)
        for g in scene.geoms:
            q = Rotation.from_matrix(g.mat).as_quat()
            pose = fm.Pose(
                position=fm.Vector3(x=float(g.pos[0]), y=float(g.pos[1]), z=float(g.pos[2])),
                orientation=fm.Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])),
            )
            s = np.asarray(g.size, dtype=float)
            kind = _GEOM_NAMES.get(int(g.type))
            ceiling = kind == "box" and s[2] < 0.06 and g.pos[2] > 2.0
            colour = fm.Color(r=0.69, g=0.65, b=0.59, a=0.25) if ceiling else grey
            if kind == "box":
                cubes.append(
                    fm.CubePrimitive(pose=pose, size=fm.Vector3(x=2 * s[0], y=2 * s[1], z=2 * s[2]), color=colour)
                )
            elif kind in ("sphere", "ellipsoid"):
                d = 2 * s if kind == "ellipsoid" else np.full(3, 2 * s[0])
                spheres.append(fm.SpherePrimitive(pose=pose, size=fm.Vector3(x=d[0], y=d[1], z=d[2]), color=grey))
            elif kind in ("cylinder", "capsule"):
                h = 2 * s[1] + (2 * s[0] if kind == "capsule" else 0.0)
                cylinders.append(
                    fm.CylinderPrimitive(pose=pose, size=fm.Vector3(x=2 * s[0], y=2 * s[0], z=h), color=grey)
                )
            elif kind == "plane":  # the floor: a thin slab (a plane of size 0 is infinite; draw 20 m)
                w, d = (2 * s[0] if s[0] > 0 else 20.0), (2 * s[1] if s[1] > 0 else 20.0)
                cubes.append(
                    fm.CubePrimitive(
                        pose=pose, size=fm.Vector3(x=w, y=d, z=0.01), color=fm.Color(r=0.5, g=0.5, b=0.5, a=0.6)
                    )
                )
            elif kind == "mesh" and g.vertices is not None:
                v = np.asarray(g.vertices) @ np.asarray(g.mat).T + g.pos
                tri = v[ConvexHull(v).simplices].reshape(-1, 3)
                triangles.append(
                    fm.TriangleListPrimitive(points=[fm.Point3(x=a, y=b, z=c) for a, b, c in tri.tolist()], color=grey)
                )
        m = scene.mission
        marks = [
            fm.SpherePrimitive(pose=_pose(p), size=fm.Vector3(x=0.24, y=0.24, z=0.24), color=_colour(c))
            for p, c in ((m.start, "#3cc85a"), (m.goal, "#e63c32"))
        ]
        stamp = self._stamp(0.0)
        self._log(
            "/scene",
            fm.SceneUpdate(
                entities=[
                    fm.SceneEntity(
                        timestamp=stamp,
                        frame_id="world",
                        id="obstacles",
                        cubes=cubes,
                        spheres=spheres,
                        cylinders=cylinders,
                        triangles=triangles,
                    ),
                    fm.SceneEntity(timestamp=stamp, frame_id="world", id="mission", spheres=marks),
                ]
            ),
            0.0,
        )
        from scipy.spatial.transform import Rotation

        from ..grounding.camera import rotation_camera_from_body

        cam = camera_cfg
        q = Rotation.from_matrix(rotation_camera_from_body(cam["pitch_deg"]).T).as_quat()  # the optical frame
        t = cam["t_bc_m"]
        self._log(
            "/tf",
            fm.FrameTransform(
                timestamp=stamp,
                parent_frame_id="drone",
                child_frame_id="fpv",
                translation=fm.Vector3(x=t[0], y=t[1], z=t[2]),
                rotation=fm.Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]),
            ),
            0.0,
        )
        fx, fy, cx, cy = cam["fx"], cam["fy"], cam["cx"], cam["cy"]
        self._log(
            "/fpv/calibration",
            fm.CameraCalibration(
                timestamp=stamp,
                frame_id="fpv",
                width=cam["width"],
                height=cam["height"],
                distortion_model="plumb_bob",
                D=[0.0] * 5,
                K=[fx, 0, cx, 0, fy, cy, 0, 0, 1],
                R=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                P=[fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0],
            ),
            0.0,
        )

    @_safe
    def telemetry(self, tel: dict) -> None:
        from foxglove import messages as fm

        t = tel["t"]
        self._log("/telemetry", tel, t)
        p, yaw = tel["position"], tel["yaw"]
        self._log(
            "/tf",
            fm.FrameTransform(
                timestamp=self._stamp(t),
                parent_frame_id="world",
                child_frame_id="drone",
                translation=fm.Vector3(x=p[0], y=p[1], z=p[2]),
                rotation=fm.Quaternion(x=0.0, y=0.0, z=float(np.sin(yaw / 2)), w=float(np.cos(yaw / 2))),
            ),
            t,
        )
        mode = (tel["mode"], tel["mode_source"], tel["flight_state"])
        if mode != self._last_mode:
            if self._last_mode is None or mode[:2] != self._last_mode[:2]:
                self._event(t, f"mode {tel['mode']} ({tel['mode_source']})")
            if self._last_mode is not None and mode[2] != self._last_mode[2]:
                extra = f": {tel['hold_reason']}" if tel["flight_state"] == "holding" and tel["hold_reason"] else ""
                self._event(t, f"flight state {tel['flight_state']}{extra}")
            self._last_mode = mode

    @_safe
    def plan(self, t: float, plan, enabled: list[bool], selected: int) -> None:
        from foxglove import messages as fm

        pts = np.round(plan.states[:, :, 0:3], 3)
        self._log(
            "/plan",
            {
                "t": round(float(t), 4),
                "modes": list(plan.modes),
                "feasible": [bool(x) for x in plan.feasible],
                "enabled": [bool(x) for x in enabled],
                "min_gap": np.round(plan.min_gap, 3).tolist(),
                "selected": int(selected),
                "compute_ms": round(float(plan.compute_ms), 3),
                "points": pts.tolist(),
            },
            t,
        )
        lines = []
        for row, k in enumerate(plan.modes):
            ok = bool(plan.feasible[row]) and enabled[k]
            lines.append(
                fm.LinePrimitive(
                    type=fm.LinePrimitiveLineType.LineStrip,
                    thickness=0.05 if k == selected else 0.02,
                    scale_invariant=False,
                    color=_colour(MODES[k].colour if ok else "#787878"),
                    points=[fm.Point3(x=a, y=b, z=c) for a, b, c in pts[row].tolist()],
                )
            )
        self._log(
            "/candidates",
            fm.SceneUpdate(
                entities=[fm.SceneEntity(timestamp=self._stamp(t), frame_id="world", id="candidates", lines=lines)]
            ),
            t,
        )

    @_safe
    def fpv(self, t: float, jpeg: bytes) -> None:
        from foxglove import messages as fm

        self._log(
            "/fpv/image", fm.CompressedImage(timestamp=self._stamp(t), frame_id="fpv", data=jpeg, format="jpeg"), t
        )

    @_safe
    def query(self, decision, frame) -> None:
        """A query as it is sent: the prompt, the menu, the image (when one was drawn)."""
        from foxglove import messages as fm

        t = decision.t_query
        jpeg = None
        if frame is not None:
            jpeg = frame.jpeg
            if jpeg is None and frame.overlay is not None:
                from ..grounding.overlay import encode_jpeg

                jpeg = encode_jpeg(frame.overlay, self._jpeg_quality)
        self._log(
            "/selector/query",
            {
                "t_query": t,
                "instruction": decision.instruction,
                "selector": decision.selector,
                "prompt": frame.prompt if frame is not None else "",
                "available": decision.available,
                "predicted_state": decision.predicted_state,
                "image_sent": frame is not None and frame.jpeg is not None,
                "image_bytes": len(jpeg) if jpeg else 0,
            },
            t,
        )
        if jpeg:
            self._log(
                "/selector/image",
                fm.CompressedImage(timestamp=self._stamp(t), frame_id="fpv", data=jpeg, format="jpeg"),
                t,
            )

    @_safe
    def answer(self, decision, t: float | None = None) -> None:
        t = decision.t_applied if decision.t_applied is not None else (t if t is not None else decision.t_query)
        self._log("/selector/answer", decision.as_dict(), t)
        what = decision.key if decision.outcome == "ok" else decision.reason
        self._event(t, f"selector {decision.outcome}: {what}", warn=decision.outcome != "ok")

    @_safe
    def command(self, t: float, command: str, args: dict, ok: bool, message: str) -> None:
        self._log(
            "/operator/command",
            {"t": round(float(t), 4), "command": command, "args": args, "ok": bool(ok), "message": message},
            t,
        )
        self._event(
            t,
            f"operator {command} {json.dumps(args) if args else ''}".strip() + ("" if ok else f": {message}"),
            warn=not ok,
        )

    def _event(self, t: float, text: str, warn: bool = False) -> None:
        from foxglove import messages as fm

        level = fm.LogLevel.Warning if warn else fm.LogLevel.Info
        self._log("/log", fm.Log(timestamp=self._stamp(t), level=level, message=text, name="vlmppi"), t)

    def close(self, outcome: dict | None = None, t: float | None = None) -> None:
        """Write the outcome (when the flight has one) and the file's summary; idempotent."""
        self._stop.set()
        with self._lock:
            if self.dead:  # closed already, or after a failure (which let go of the file)
                return
            try:
                if outcome is not None:
                    if t is not None:
                        self._event(t, f"outcome {outcome.get('outcome')}")
                    self._writer.write_metadata("vlmppi.outcome", {k: json.dumps(v) for k, v in outcome.items()})
                self._writer.close()
            except Exception as e:
                self._die(f"closing {self.path} failed ({type(e).__name__}: {e})")
            self.dead = True


_GEOM_NAMES = {0: "plane", 2: "sphere", 3: "capsule", 4: "ellipsoid", 5: "cylinder", 6: "box", 7: "mesh"}


def _pose(p):
    from foxglove import messages as fm

    return fm.Pose(
        position=fm.Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
        orientation=fm.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
    )


def _colour(hex_colour: str):
    from foxglove import messages as fm

    h = hex_colour.lstrip("#")
    return fm.Color(r=int(h[0:2], 16) / 255, g=int(h[2:4], 16) / 255, b=int(h[4:6], 16) / 255, a=1.0)


def run_folder(root: Path, label: str) -> Path:
    """runs/<time>-<label>/, a fresh one (a suffix when two flights start in the same second)."""
    stem = f"{datetime.now().strftime('%Y%m%d-%H%M%S')}-{label}"
    folder = Path(root) / stem
    n = 2
    while folder.exists():
        folder = Path(root) / f"{stem}-{n}"
        n += 1
    return folder


def open_recorder(settings, scene, kind: str, meta: dict | None = None, path: Path | None = None):
    """The recorder of one flight, or a NullRecorder when recording is off or the folder cannot be written
    (one warning; the flight flies)."""
    rc = settings.record
    if not rc.enabled:
        return NullRecorder()
    try:
        if path is None:
            folder = run_folder(rc.dir, scene.name)
            folder.mkdir(parents=True, exist_ok=False)
            path = folder / "flight.mcap"
        else:
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
        return FlightRecorder(
            path,
            scene,
            settings.camera.model_dump(mode="json"),
            {
                "kind": kind,
                "scene": scene.name,
                "started": datetime.now().isoformat(timespec="seconds"),
                **(meta or {}),
            },
            flush_s=rc.flush_s,
            jpeg_quality=rc.jpeg_quality,
        )
    except Exception as e:
        where = path or rc.dir
        log.warning("flight record: cannot write %s (%s: %s); this flight is not recorded", where, type(e).__name__, e)
        return NullRecorder()

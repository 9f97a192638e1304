"""Flight records: every flight as one MCAP file, crash-safe, that opens in Foxglove with no setup.

Foxglove's well-known schemas (protobuf, through foxglove-sdk) carry what Foxglove draws: the scene's
obstacles and every mode's candidate (SceneUpdate), the drone's pose (FrameTransform), the FPV overlay and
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
from ..messages import (
    Decision,
    Event,
    FlightTelemetry,
    GeomInfo,
    OperatorCommand,
    Plan,
    SafetyEventOut,
    SceneRecord,
    SelectorQuery,
    standalone_schema,
)
from ..modes import MODES
from ..world.geometry import drawable, quat_xyzw, yaw_matrix

log = logging.getLogger(__name__)


def _geom_info(g) -> GeomInfo:
    return GeomInfo(
        type=int(g.type),
        name=g.name,
        size=np.round(g.size, 6).tolist(),
        pos=np.round(g.pos, 6).tolist(),
        mat=np.round(g.mat, 9).reshape(-1).tolist(),
        vertices=None if g.vertices is None else np.round(g.vertices, 6).tolist(),
    )


def scene_info(scene, camera_cfg: dict, t0_ns: int = 0) -> SceneRecord:
    m = scene.mission
    lo, hi = scene.bounds()
    return SceneRecord(
        name=scene.name,
        path=str(scene.path),
        start=m.start.tolist(),
        goal=m.goal.tolist(),
        bounds=[np.asarray(lo).tolist(), np.asarray(hi).tolist()],
        notes=scene.notes,
        geoms=[_geom_info(g) for g in scene.geoms],
        camera=camera_cfg,
        t0_ns=t0_ns,
        extent=[np.asarray(a).tolist() for a in scene.extent] if getattr(scene, "extent", None) else None,
    )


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
    def __init__(
        self,
        path: Path,
        scene,
        camera_cfg: dict,
        meta: dict,
        flush_s: float = 1.0,
        jpeg_quality: int = 80,
        mode_params: dict | None = None,
        fpv_max_mb: float = 500.0,
    ):
        import foxglove
        from foxglove import channels as fc
        from foxglove.mcap import MCAPCompression, MCAPWriteOptions

        self.path = Path(path)
        self.dead = False
        self._lock = threading.RLock()
        self._jpeg_quality = jpeg_quality
        self._fpv_left = int(fpv_max_mb * 1e6)  # bytes of FPV frames this record still takes
        self._t0_ns = time.time_ns()
        self._ctx = ctx = foxglove.Context()
        self._writer = foxglove.open_mcap(
            self.path,
            context=ctx,
            writer_options=MCAPWriteOptions(
                compression=MCAPCompression.Zstd, chunk_size=1 << 20, compression_threads=0
            ),
        )
        json_channel = lambda topic, model: foxglove.Channel(  # noqa: E731
            topic,
            context=ctx,
            message_encoding="json",
            schema=foxglove.Schema(
                name=f"vlmppi.{model.__name__}",
                encoding="jsonschema",
                data=json.dumps(standalone_schema(model)).encode(),
            ),
        )
        # the JSON channels carry messages.py's models; the others Foxglove's well-known schemas
        self._ch = {
            "/scene/info": json_channel("/scene/info", SceneRecord),
            "/telemetry": json_channel("/telemetry", FlightTelemetry),
            "/plan": json_channel("/plan", Plan),
            "/selector/query": json_channel("/selector/query", SelectorQuery),
            "/selector/answer": json_channel("/selector/answer", Decision),
            "/operator/command": json_channel("/operator/command", OperatorCommand),
            "/safety": json_channel("/safety", SafetyEventOut),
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
        if mode_params:  # each mode's guide parameters at the start (live changes: /operator/command patch_mode)
            self._writer.write_metadata("vlmppi.modes", {k: json.dumps(v) for k, v in mode_params.items()})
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

        self._log("/scene/info", scene_info(scene, camera_cfg, self._t0_ns).model_dump_json(), 0.0)
        cubes, spheres, cylinders, triangles = [], [], [], []
        grey = fm.Color(r=0.69, g=0.65, b=0.59, a=1.0)
        for g in scene.geoms:
            d = drawable(g)
            x, y, z, w = d.xyzw
            pose = fm.Pose(
                position=fm.Vector3(x=float(d.pos[0]), y=float(d.pos[1]), z=float(d.pos[2])),
                orientation=fm.Quaternion(x=x, y=y, z=z, w=w),
            )
            ex, ey, ez = map(float, d.extents)
            size = fm.Vector3(x=ex, y=ey, z=ez if d.kind != "plane" else 0.01)  # the floor: a thin slab
            if d.kind == "box":
                colour = fm.Color(r=0.69, g=0.65, b=0.59, a=0.25) if d.is_ceiling else grey
                cubes.append(fm.CubePrimitive(pose=pose, size=size, color=colour))
            elif d.kind in ("sphere", "ellipsoid"):
                spheres.append(fm.SpherePrimitive(pose=pose, size=size, color=grey))
            elif d.kind in ("cylinder", "capsule"):
                cylinders.append(fm.CylinderPrimitive(pose=pose, size=size, color=grey))
            elif d.kind == "plane":
                cubes.append(fm.CubePrimitive(pose=pose, size=size, color=fm.Color(r=0.5, g=0.5, b=0.5, a=0.6)))
            elif d.kind == "mesh" and d.mesh_vertices is not None:
                tri = d.hull_vertices[d.hull_faces].reshape(-1, 3)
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
        from ..grounding.camera import rotation_camera_from_body

        cam = camera_cfg
        q = quat_xyzw(rotation_camera_from_body(cam["pitch_deg"]).T)  # the optical frame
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
    def telemetry(self, tel: FlightTelemetry) -> None:
        from foxglove import messages as fm

        t = tel.t
        self._log("/telemetry", tel.model_dump_json(), t)
        p, yaw = tel.position, tel.yaw
        self._log(
            "/tf",
            fm.FrameTransform(
                timestamp=self._stamp(t),
                parent_frame_id="world",
                child_frame_id="drone",
                translation=fm.Vector3(x=p[0], y=p[1], z=p[2]),
                rotation=fm.Quaternion(**dict(zip("xyzw", quat_xyzw(yaw_matrix(yaw))))),
            ),
            t,
        )
        mode = (tel.mode, tel.mode_source, tel.flight_state)
        if mode != self._last_mode:
            if self._last_mode is None or mode[:2] != self._last_mode[:2]:
                self._event(t, f"mode {tel.mode} ({tel.mode_source})")
            if self._last_mode is not None and mode[2] != self._last_mode[2]:
                extra = f": {tel.hold_reason}" if tel.flight_state == "holding" and tel.hold_reason else ""
                self._event(t, f"flight state {tel.flight_state}{extra}")
            self._last_mode = mode

    @_safe
    def plan(self, t: float, plan, enabled: list[bool], selected: int) -> None:
        from foxglove import messages as fm

        pts = np.round(plan.states[:, :, 0:3], 3)
        message = Plan.model_construct(  # built from trusted values at 20 Hz: not validated again
            t=round(float(t), 4),
            modes=[int(k) for k in plan.modes],
            feasible=[bool(x) for x in plan.feasible],
            stalled=[bool(x) for x in (plan.stalled if plan.stalled is not None else plan.feasible * False)],
            enabled=[bool(x) for x in enabled],
            min_gap=np.round(plan.min_gap, 3).tolist(),
            selected=int(selected),
            compute_ms=round(float(plan.compute_ms), 3),
            points=pts.tolist(),
        )
        self._log("/plan", message.model_dump_json(warnings=False), t)
        lines = []
        for row, k in enumerate(plan.modes):
            ok = bool(plan.feasible[row]) and enabled[k] and not (plan.stalled is not None and plan.stalled[row])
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

        if len(jpeg) > self._fpv_left:  # a console watched for hours: the frames stop, the flight's data goes on
            if self._fpv_left >= 0:
                self._fpv_left = -1
                self._event(t, "FPV frames are no longer recorded: this record reached record.fpv_max_mb", warn=True)
            return
        self._fpv_left -= len(jpeg)
        self._log(
            "/fpv/image", fm.CompressedImage(timestamp=self._stamp(t), frame_id="fpv", data=jpeg, format="jpeg"), t
        )

    @_safe
    def safety(self, event) -> None:
        """One safety action (vehicle/safety.py SafetyEvent): its own channel and the event log."""
        d = event.as_dict()
        self._log("/safety", SafetyEventOut.model_validate(d).model_dump_json(), d["t"])
        self._event(d["t"], f"safety {d['action']} ({d['cause']}): {d['reason']}", warn=d["action"] != "resume")

    @_safe
    def query(self, decision, frame, extra: dict | None = None) -> None:
        """A query as it is sent: the prompt, the menu, the image (when one was drawn); ``extra``: where the
        image came from (a streamed camera and the frame's age)."""
        from foxglove import messages as fm

        t = decision.t_query
        jpeg = None
        if frame is not None:
            jpeg = frame.jpeg
            if jpeg is None and frame.overlay is not None:
                from ..grounding.overlay import encode_jpeg

                jpeg = encode_jpeg(frame.overlay, self._jpeg_quality)
        query = SelectorQuery(
            t_query=t,
            instruction=decision.instruction,
            selector=decision.selector,
            prompt=frame.prompt if frame is not None else "",
            available=decision.available,
            predicted_state=decision.predicted_state,
            image_sent=frame is not None and frame.jpeg is not None,
            image_bytes=len(jpeg) if jpeg else 0,
            camera=(extra or {}).get("camera"),
            frame_age_s=(extra or {}).get("frame_age_s"),
        )
        self._log("/selector/query", query.model_dump_json(), t)
        if jpeg:
            self._log(
                "/selector/image",
                fm.CompressedImage(timestamp=self._stamp(t), frame_id="fpv", data=jpeg, format="jpeg"),
                t,
            )

    @_safe
    def answer(self, decision, t: float | None = None) -> None:
        t = decision.t_applied if decision.t_applied is not None else (t if t is not None else decision.t_query)
        self._log("/selector/answer", decision.model_dump_json(), t)
        what = decision.key if decision.outcome == "ok" else decision.reason
        self._event(t, f"selector {decision.outcome}: {what}", warn=decision.outcome != "ok")

    @_safe
    def command(self, t: float, command: str, args: dict, ok: bool, message: str) -> None:
        cmd = OperatorCommand(t=round(float(t), 4), command=command, args=args, ok=bool(ok), message=message)
        self._log("/operator/command", cmd.model_dump_json(), t)
        self._event(
            t,
            f"operator {command} {json.dumps(args) if args else ''}".strip() + ("" if ok else f": {message}"),
            warn=not ok,
        )

    @_safe
    def event(self, t: float, text: str, warn: bool = False) -> None:
        """A line in /log from outside the recorder's own channels: a planner event (a stall, a recovery, a route
        fallback), a fault of the loop."""
        self._event(t, text, warn)

    def _event(self, t: float, text: str, warn: bool = False) -> None:
        from foxglove import messages as fm

        event = Event(t=t, level="warning" if warn else "info", text=text)
        level = fm.LogLevel.Warning if event.level == "warning" else fm.LogLevel.Info
        self._log("/log", fm.Log(timestamp=self._stamp(t), level=level, message=event.text, name="vlmppi"), t)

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
            mode_params={m.key: settings.modes.params(m.key).model_dump(mode="json") for m in MODES},
            fpv_max_mb=rc.fpv_max_mb,
        )
    except Exception as e:
        where = path or rc.dir
        log.warning("flight record: cannot write %s (%s: %s); this flight is not recorded", where, type(e).__name__, e)
        return NullRecorder()

"""A camera from a stream (RTSP, UDP, HTTP MJPEG, a V4L2 device) read by OpenCV in its own thread: newest frame wins.

The projection of eq. 12-14 needs the camera's intrinsics and its pose on the body: they come from a calibration
YAML (the ROS camera_info layout that camera_calibration and Kalibr-to-ROS tools write, plus our extrinsics):

    image_width: 640
    image_height: 480
    camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
    distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}   # frames are undistorted
    t_bc_m: [0.09, 0.0, 0.02]   # the camera in the body frame (x forward, y left, z up), metres
    pitch_deg: 10.0             # tilted down from the body x axis; or R_cb: 9 numbers, body -> optical rows

A frame whose size differs from the calibration is resized to it (the intrinsics scale with the image); a
different aspect ratio is an error the camera's status names.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ..config import CameraConfig
from .camera import PinholeCamera, rotation_camera_from_body

log = logging.getLogger(__name__)


class CalibrationError(ValueError):
    """A calibration file that cannot be used, with what is wrong in it."""


def load_calibration(path: Path, base: CameraConfig) -> tuple[CameraConfig, PinholeCamera, np.ndarray | None]:
    """(the camera settings with the file's intrinsics and extrinsics, the pinhole, distortion or None)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as e:
        raise CalibrationError(f"cannot read the calibration {path}: {e.strerror or e}") from None
    except yaml.YAMLError as e:
        raise CalibrationError(f"{path} is not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise CalibrationError(f"{path}: expected a mapping with image_width, image_height, camera_matrix")

    def matrix(key: str, n: int) -> np.ndarray:
        m = data.get(key)
        vals = m.get("data") if isinstance(m, dict) else m
        try:
            a = np.asarray(vals, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise CalibrationError(f"{path}: {key} must hold {n} numbers") from None
        if a.size != n or not np.all(np.isfinite(a)):
            raise CalibrationError(f"{path}: {key} must hold {n} finite numbers, it has {a.size}")
        return a

    try:
        width, height = int(data["image_width"]), int(data["image_height"])
    except (KeyError, TypeError, ValueError):
        raise CalibrationError(f"{path}: image_width and image_height (pixels) are required") from None
    K = matrix("camera_matrix", 9).reshape(3, 3)
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    if fx <= 0 or fy <= 0:
        raise CalibrationError(f"{path}: the focal lengths in camera_matrix must be positive")
    dist = None
    if data.get("distortion_coefficients") is not None:
        d = data["distortion_coefficients"]
        vals = d.get("data") if isinstance(d, dict) else d
        dist = np.asarray(vals, dtype=float).reshape(-1)
        if not np.any(dist):
            dist = None
    t_bc = matrix("t_bc_m", 3) if "t_bc_m" in data else np.array(base.t_bc_m)
    pitch = float(data.get("pitch_deg", base.pitch_deg))
    if "R_cb" in data:
        R_CB = matrix("R_cb", 9).reshape(3, 3)
        if not np.allclose(R_CB @ R_CB.T, np.eye(3), atol=1e-3):
            raise CalibrationError(f"{path}: R_cb is not a rotation matrix")
    else:
        R_CB = rotation_camera_from_body(pitch)
    cfg = base.model_copy(
        update={"width": width, "height": height, "fx": fx, "fy": fy, "cx": cx, "cy": cy, "t_bc_m": tuple(t_bc)}
    )
    cfg.pitch_deg = pitch
    cam = PinholeCamera(
        width=width, height=height, fx=fx, fy=fy, cx=cx, cy=cy, R_CB=R_CB, t_BC=np.asarray(t_bc), near_m=base.near_m
    )
    return cfg, cam, dist


@dataclass
class Frame:
    image: np.ndarray  # (H, W, 3) uint8 RGB, at the calibration's size, undistorted
    age_s: float
    seq: int


class StreamCamera:
    """Reads ``source`` (a URL or /dev/videoN) in a thread; ``latest()`` is the newest frame and its age."""

    def __init__(
        self,
        source: str,
        camera: PinholeCamera,
        distortion: np.ndarray | None = None,
        max_age_s: float = 1.0,
        clock=time.monotonic,
    ):
        self.source = source
        self.max_age_s = max_age_s
        self.camera = camera
        self.distortion = distortion
        self._now = clock
        self._lock = threading.Lock()
        self._frame: np.ndarray | None = None
        self._t: float | None = None
        self._seq = 0
        self._times: list[float] = []
        self._error = ""
        self._stop = threading.Event()
        self._maps = None
        self._thread = threading.Thread(target=self._run, name="camera-stream", daemon=True)
        self._thread.start()

    def _open(self):
        import cv2

        src = self.source
        # bounded waits, so a dead stream is noticed and close() is never stuck behind a read
        params = [cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, 5000, cv2.CAP_PROP_READ_TIMEOUT_MSEC, 2000]
        if src.startswith("/dev/video") and src[len("/dev/video") :].isdigit():
            cap = cv2.VideoCapture(int(src[len("/dev/video") :]), cv2.CAP_V4L2, params)
        else:
            cap = cv2.VideoCapture(src, cv2.CAP_FFMPEG, params)
        try:
            cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)  # keep the driver's queue short: the newest frame matters
        except Exception:
            pass
        return cap

    def _run(self) -> None:
        import cv2

        backoff = 0.5
        while not self._stop.is_set():
            cap = self._open()
            if not cap.isOpened():
                self._set_error("cannot open the stream")
                self._stop.wait(backoff)
                backoff = min(backoff * 2, 1.5)  # a camera back from a glitch is seen soon
                continue
            backoff = 0.5
            while not self._stop.is_set():
                ok, bgr = cap.read()  # blocks until the next frame: this thread only ever holds the newest
                if not ok or bgr is None:
                    self._set_error("the stream ended")
                    break
                try:
                    rgb = self._prepare(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
                except ValueError as e:
                    self._set_error(str(e))
                    continue
                now = self._now()
                with self._lock:
                    self._frame, self._t = rgb, now
                    self._seq += 1
                    self._error = ""
                    self._times = [t for t in self._times if now - t < 2.0] + [now]
            cap.release()
            self._stop.wait(0.5)

    def _set_error(self, why: str) -> None:
        with self._lock:
            if why != self._error:
                log.warning("camera %s: %s", self.source, why)
            self._error = why

    def _prepare(self, rgb: np.ndarray) -> np.ndarray:
        import cv2

        c = self.camera
        h, w = rgb.shape[:2]
        if (w, h) != (c.width, c.height):
            if abs(w / h - c.width / c.height) > 0.01:
                raise ValueError(f"frames are {w}x{h} but the calibration is for {c.width}x{c.height} (another aspect)")
            rgb = cv2.resize(rgb, (c.width, c.height), interpolation=cv2.INTER_AREA)
        if self.distortion is not None:
            if self._maps is None:
                K = np.array([[c.fx, 0, c.cx], [0, c.fy, c.cy], [0, 0, 1]])
                self._maps = cv2.initUndistortRectifyMap(K, self.distortion, None, K, (c.width, c.height), cv2.CV_16SC2)
            rgb = cv2.remap(rgb, *self._maps, cv2.INTER_LINEAR)
        return rgb

    def latest(self) -> Frame | None:
        with self._lock:
            if self._frame is None:
                return None
            return Frame(image=self._frame, age_s=self._now() - self._t, seq=self._seq)

    def status(self) -> dict:
        """The telemetry's ``camera`` object: source, ok | stale | dead | connecting, age and frame rate."""
        now = self._now()
        with self._lock:
            age = None if self._t is None else now - self._t
            fps = len([t for t in self._times if now - t < 2.0]) / 2.0
            if age is None:
                state = "dead" if self._error else "connecting"
            else:  # what the selector would be shown: the newest frame's age decides, whatever the socket does
                state = "stale" if age > self.max_age_s else "ok"
            return {
                "source": self.source,
                "status": state,
                "age_s": None if age is None else round(age, 3),
                "fps": round(fps, 1),
                "frames": self._seq,
                "error": self._error,
            }

    def describe(self) -> str:
        s = self.status()
        age = "no frame yet" if s["age_s"] is None else f"newest frame {s['age_s']:.1f} s old"
        return f"{self.source}: {age}" + (f", {s['error']}" if s["error"] else "")

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=5.0)  # a capture torn down mid-read aborts the process

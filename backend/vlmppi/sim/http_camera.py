"""The sim-vehicle's HTTP side: its FPV camera as an MJPEG stream, its calibration, its status and fault switches.

| path | what |
|---|---|
| `GET /fpv.mjpg` | the FPV camera, multipart/x-mixed-replace JPEG parts (what OpenCV, a browser or VLC reads) |
| `GET /fpv.jpg` | the newest frame |
| `GET /calibration.yaml` | intrinsics and camera-to-body extrinsics (what `--camera-calibration` reads) |
| `GET /status` | the autopilot's state as JSON: armed, mode, position, setpoint age, battery, crashes, faults |
| `POST /fault` | `{"odometry": "freeze"\\|"ok", "camera": "stop"\\|"ok", "link": "mute"\\|"ok"}`: inject a fault |
"""

from __future__ import annotations

import json
import logging
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

log = logging.getLogger(__name__)
FAULTS = {"odometry": ("ok", "freeze"), "camera": ("ok", "stop"), "link": ("ok", "mute")}


class FrameBox:
    """The newest JPEG and who waits for it."""

    def __init__(self):
        self.cond = threading.Condition()
        self.jpeg: bytes | None = None
        self.seq = 0
        self.watchers = 0

    def put(self, jpeg: bytes) -> None:
        with self.cond:
            self.jpeg = jpeg
            self.seq += 1
            self.cond.notify_all()

    def wait(self, after: int, timeout: float) -> tuple[int, bytes | None]:
        with self.cond:
            self.cond.wait_for(lambda: self.seq > after, timeout=timeout)
            return self.seq, self.jpeg


class CameraServer:
    def __init__(self, host: str, port: int, frames: FrameBox, status_fn, calibration_yaml: str):
        self.frames = frames
        self.status_fn = status_fn
        self.calibration_yaml = calibration_yaml
        self.faults = {k: v[0] for k, v in FAULTS.items()}
        self.stopping = threading.Event()
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, fmt, *args):
                log.debug("camera http: " + fmt, *args)

            def _send(self, code: int, body: bytes, ctype: str) -> None:
                self.send_response(code)
                self.send_header("Content-Type", ctype)
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def _json(self, code: int, obj) -> None:
                self._send(code, json.dumps(obj).encode(), "application/json")

            def do_GET(self):
                path = self.path.split("?")[0]
                if path == "/fpv.mjpg":
                    return self._stream()
                if path == "/fpv.jpg":
                    if server.faults["camera"] != "ok":
                        return self._json(503, {"detail": "camera stopped (fault injected)"})
                    frames.watchers += 1
                    try:
                        _, jpeg = frames.wait(0 if frames.jpeg is None else frames.seq - 1, 3.0)
                    finally:
                        frames.watchers -= 1
                    if jpeg is None:
                        return self._json(503, {"detail": "no frame yet"})
                    return self._send(200, jpeg, "image/jpeg")
                if path == "/calibration.yaml":
                    return self._send(200, server.calibration_yaml.encode(), "application/yaml")
                if path == "/status":
                    return self._json(200, {**server.status_fn(), "faults": dict(server.faults)})
                return self._json(404, {"detail": f"no such path {path}; try /fpv.mjpg, /status"})

            def do_POST(self):
                if self.path.split("?")[0] != "/fault":
                    return self._json(404, {"detail": "POST /fault only"})
                try:
                    n = int(self.headers.get("Content-Length", "0"))
                    body = json.loads(self.rfile.read(n) or b"{}")
                    if not isinstance(body, dict):
                        raise ValueError("the body must be a JSON object")
                    for k, v in body.items():
                        if k not in FAULTS or v not in FAULTS[k]:
                            raise ValueError(f"unknown fault {k}={v!r}; known: {FAULTS}")
                except ValueError as e:
                    return self._json(422, {"detail": str(e)})
                server.faults.update(body)
                log.warning("sim-vehicle: faults now %s", server.faults)
                return self._json(200, {"faults": dict(server.faults)})

            def _stream(self):
                if server.faults["camera"] != "ok":
                    return self._json(503, {"detail": "camera stopped (fault injected)"})
                self.send_response(200)
                self.send_header("Content-Type", "multipart/x-mixed-replace; boundary=frame")
                self.send_header("Cache-Control", "no-store")
                self.send_header("Connection", "close")
                self.end_headers()
                frames.watchers += 1
                last = 0
                try:
                    while not server.stopping.is_set() and server.faults["camera"] == "ok":
                        seq, jpeg = frames.wait(last, 1.0)
                        if jpeg is None or seq == last:
                            continue
                        last = seq
                        self.wfile.write(
                            b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: "
                            + str(len(jpeg)).encode()
                            + b"\r\n\r\n"
                            + jpeg
                            + b"\r\n"
                        )
                        self.wfile.flush()
                except (BrokenPipeError, ConnectionResetError):
                    pass
                finally:
                    frames.watchers -= 1
                    self.close_connection = True

        self.httpd = ThreadingHTTPServer((host, port), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, name="camera-http", daemon=True)

    def start(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self.stopping.set()
        self.httpd.shutdown()
        self.httpd.server_close()

"""The state of a Betaflight drone comes from an odometry source, not from the FC (it has no position).

``MavlinkOdometry`` listens for MAVLink ODOMETRY (#331) on UDP, as a VIO or LiDAR-odometry bridge sends it
(pose in local NED, velocity in the child frame: body FRD or local NED); in the SITL the MuJoCo bridge
sends the same message. Frames are converted in vehicle/frames.py.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from .. import frames


@dataclass
class Odometry:
    received_monotonic: float
    time_usec: int  # the sender's timestamp
    p: np.ndarray  # world
    v: np.ndarray  # world
    R: np.ndarray  # world <- body (FLU)
    omega_body: np.ndarray  # FLU
    quality_pct: int = -1

    @property
    def yaw(self) -> float:
        return math.atan2(self.R[1, 0], self.R[0, 0])


def parse_udp_url(url: str) -> tuple[str, int]:
    """``udp:HOST:PORT`` (or ``HOST:PORT``) to listen on."""
    rest = url[4:] if url.startswith("udp:") else url
    host, _, port = rest.rpartition(":")
    if not port.isdigit():
        raise ValueError(f"bad odometry address {url!r}: expected udp:HOST:PORT, e.g. udp:0.0.0.0:14540")
    return host or "0.0.0.0", int(port)


class MavlinkOdometry:
    def __init__(self, url: str = "udp:127.0.0.1:0"):
        from pymavlink.dialects.v20 import common as mavlink

        self._m = mavlink
        self._parser = mavlink.MAVLink(None)
        self._parser.robust_parsing = True
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(parse_udp_url(url))
        self.sock.settimeout(0.1)
        self.port = self.sock.getsockname()[1]
        self.url = f"udp:{self.sock.getsockname()[0]}:{self.port}"
        self._latest: Odometry | None = None
        self._arrivals: deque[float] = deque(maxlen=200)
        self.rejected = 0  # messages we cannot use (unknown frames)
        self._new = threading.Condition()
        self._closed = False
        self._thread = threading.Thread(target=self._loop, name="odometry", daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._closed:
            try:
                data = self.sock.recv(4096)
            except TimeoutError:
                continue
            except OSError:
                return
            try:
                msgs = self._parser.parse_buffer(data) or []
            except Exception:  # a malformed datagram: skip it, keep listening
                self.rejected += 1
                continue
            for msg in msgs:
                if msg.get_type() == "ODOMETRY":
                    self._take(msg)

    def _take(self, msg) -> None:
        m = self._m
        if msg.frame_id not in (m.MAV_FRAME_LOCAL_NED, m.MAV_FRAME_LOCAL_FRD):
            self.rejected += 1
            return
        q = np.array(msg.q, dtype=float)
        if not np.all(np.isfinite(q)) or np.linalg.norm(q) < 0.5:
            self.rejected += 1
            return
        R = frames.quat_wxyz_to_matrix(frames.quat_ned_frd_to_world_flu(q))
        p = frames.ned_to_world([msg.x, msg.y, msg.z])
        vel = np.array([msg.vx, msg.vy, msg.vz], dtype=float)
        if msg.child_frame_id in (m.MAV_FRAME_BODY_FRD, m.MAV_FRAME_BODY_NED):  # BODY_NED is the old name of FRD
            v = R @ frames.frd_to_body(vel)
        elif msg.child_frame_id in (m.MAV_FRAME_LOCAL_NED, m.MAV_FRAME_LOCAL_FRD):
            v = frames.ned_to_world(vel)
        else:
            self.rejected += 1
            return
        w = frames.frd_to_body([msg.rollspeed, msg.pitchspeed, msg.yawspeed])
        now = time.monotonic()
        odo = Odometry(now, int(msg.time_usec), p, v, R, np.nan_to_num(w), int(getattr(msg, "quality", -1)))
        with self._new:
            self._latest = odo
            self._arrivals.append(now)
            self._new.notify_all()

    def latest(self) -> Odometry | None:
        return self._latest

    def wait(self, timeout_s: float) -> Odometry | None:
        """The latest sample, waiting up to timeout_s for the first one (None if none came)."""
        with self._new:
            self._new.wait_for(lambda: self._latest is not None, timeout=timeout_s)
            return self._latest

    def wait_newer(self, time_usec: int, timeout_s: float) -> Odometry | None:
        """The first sample stamped at or after time_usec (the sender's clock), or None after timeout_s."""
        with self._new:
            ok = self._new.wait_for(
                lambda: self._latest is not None and self._latest.time_usec >= time_usec, timeout=timeout_s
            )
            return self._latest if ok else None

    def age_s(self) -> float | None:
        o = self._latest
        return None if o is None else time.monotonic() - o.received_monotonic

    def rate_hz(self) -> float | None:
        a = list(self._arrivals)
        if len(a) < 2 or time.monotonic() - a[-1] > 1.0:
            return None
        return (len(a) - 1) / (a[-1] - a[0]) if a[-1] > a[0] else None

    def close(self) -> None:
        self._closed = True
        try:
            self.sock.close()
        except OSError:
            pass
        self._thread.join(timeout=1.0)

"""Console figures measured in one run against a real `vlmppi serve` (real time, apartment, offline):
FPV stream frame rate to one client at 640x480 while flying, telemetry rate over the WebSocket, and
the time from a lock request to the mode showing in telemetry.

    .venv/bin/python benchmarks/console_bench.py [--seconds 8] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import threading
import time
from pathlib import Path

import httpx
from websockets.sync.client import connect

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "backend"))
from console_server import ConsoleServer  # noqa: E402


def mjpeg_fps(url: str, seconds: float) -> float:
    n, t0 = 0, time.monotonic()
    with httpx.stream("GET", url + "/stream/fpv", timeout=10) as s:
        for chunk in s.iter_bytes():
            n += chunk.count(b"--frame\r\n")
            if time.monotonic() - t0 >= seconds:
                break
    return n / (time.monotonic() - t0)


def ws_rate(url: str, seconds: float) -> float:
    n, t0 = 0, time.monotonic()
    with connect(url.replace("http", "ws") + "/ws/telemetry") as ws:
        while time.monotonic() - t0 < seconds:
            ws.recv(timeout=5)
            n += 1
    return n / (time.monotonic() - t0)


def lock_latency(url: str, mode: str) -> float:
    with connect(url.replace("http", "ws") + "/ws/telemetry") as ws:
        ws.recv(timeout=5)
        t0 = time.monotonic()
        httpx.post(url + "/api/mode", json={"mode": mode}, timeout=10)
        while True:
            msg = json.loads(ws.recv(timeout=5))
            if msg["mode"] == mode and msg["mode_source"] == "lock":
                return time.monotonic() - t0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    with ConsoleServer("--time-scale", "1.0", "--scene", "office") as s:
        httpx.post(s.url + "/api/mission/start", json={}, timeout=10)
        time.sleep(1.0)
        res = {}
        fps = []
        t = threading.Thread(target=lambda: fps.append(mjpeg_fps(s.url, args.seconds)))
        t.start()
        res["telemetry_hz"] = round(ws_rate(s.url, args.seconds), 1)
        t.join()
        res["fpv_fps_one_client_while_flying"] = round(fps[0], 1)
        lat = []
        for mode in ("high_fly", "left_hug", "safe_center", "right_hug", "shortest"):
            lat.append(lock_latency(s.url, mode))
        res["lock_to_telemetry_ms_median"] = round(1e3 * statistics.median(lat), 1)
        res["lock_to_telemetry_ms_max"] = round(1e3 * max(lat), 1)
        res["flight_state_at_end"] = s.state()["flight_state"]
    print(json.dumps(res) if args.json else json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

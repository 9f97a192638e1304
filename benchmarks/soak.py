"""Soak: the console at real time with five viewers for ten minutes (not run in CI).

Starts `vlmppi serve` (MuJoCo sim at 1x real time, offline selector, recording on), connects five viewers
(each the telemetry WebSocket and the MJPEG FPV stream, as a browser tab does) and flies missions back to
back with a new instruction each time. Every ``--interval`` seconds it prints the server's resident memory
and thread count, the telemetry rate and FPV frame rate each viewer received, and the missions flown;
the last line is one JSON object with the figures README quotes.

    python benchmarks/soak.py                  # 10 minutes
    python benchmarks/soak.py --minutes 1      # a quick look
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
from websockets.sync.client import connect

ROOT = Path(__file__).resolve().parents[1]
INSTRUCTIONS = [
    "keep to the left",
    "hug the right wall",
    "go over the boxes",
    "fly safely in the middle",
    "as fast as you can",
    "take the direct path",
]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def proc_status(pid: int) -> dict:
    out = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        k, _, v = line.partition(":")
        if k in ("VmRSS", "Threads"):
            out[k] = int(v.split()[0])
    return {"rss_mb": out.get("VmRSS", 0) / 1024, "threads": out.get("Threads", 0)}


class Viewer:
    """A browser tab's worth of streams: telemetry over the WebSocket and the MJPEG FPV stream."""

    def __init__(self, base: str, stop: threading.Event):
        self.base, self.stop = base, stop
        self.telemetry = 0
        self.frames = 0
        self.errors = 0
        self.threads = [
            threading.Thread(target=self._ws, daemon=True),
            threading.Thread(target=self._mjpeg, daemon=True),
        ]
        for t in self.threads:
            t.start()

    def _ws(self) -> None:
        while not self.stop.is_set():
            try:
                with connect(self.base.replace("http", "ws") + "/ws/telemetry") as ws:
                    while not self.stop.is_set():
                        ws.recv(timeout=5)
                        self.telemetry += 1
            except Exception:
                self.errors += 1
                time.sleep(0.5)

    def _mjpeg(self) -> None:
        while not self.stop.is_set():
            try:
                with httpx.stream("GET", self.base + "/stream/fpv", timeout=10) as r:
                    for chunk in r.iter_bytes():
                        self.frames += chunk.count(b"X-Frame-Id: ")
                        if self.stop.is_set():
                            return
            except Exception:
                self.errors += 1
                time.sleep(0.5)


def fly_missions(base: str, stop: threading.Event, stats: dict) -> None:
    i = 0
    while not stop.is_set():
        try:
            httpx.post(base + "/api/mission/reset", timeout=30)
            httpx.post(base + "/api/command", json={"text": INSTRUCTIONS[i % len(INSTRUCTIONS)]}, timeout=30)
            httpx.post(base + "/api/mission/start", json={}, timeout=30)
            t0 = time.monotonic()
            while not stop.is_set() and time.monotonic() - t0 < 60:
                st = httpx.get(base + "/api/state", timeout=10).json()["flight_state"]
                if st in ("goal", "collision", "timeout"):
                    stats[st] = stats.get(st, 0) + 1
                    break
                time.sleep(0.5)
            i += 1
        except httpx.HTTPError:
            stats["http_errors"] = stats.get("http_errors", 0) + 1
            time.sleep(1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--viewers", type=int, default=5)
    ap.add_argument("--interval", type=float, default=30.0, help="seconds between samples")
    args = ap.parse_args()
    port = free_port()
    runs = tempfile.mkdtemp(prefix="vlmppi-soak-runs-")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), VLMPPI_RECORD__DIR=runs)
    server = subprocess.Popen(
        [sys.executable, "-m", "vlmppi.cli", "serve", "--port", str(port), "--viser-port", "0", "--time-scale", "1"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        try:
            if httpx.get(base + "/api/health", timeout=1).status_code == 200:
                break
        except httpx.HTTPError:
            time.sleep(0.3)
    else:
        print(
            "the console did not come up:", server.stderr.read() if server.poll() is not None else "", file=sys.stderr
        )
        server.kill()
        return 1
    stop = threading.Event()
    viewers = [Viewer(base, stop) for _ in range(args.viewers)]
    stats: dict = {}
    threading.Thread(target=fly_missions, args=(base, stop, stats), daemon=True).start()
    samples = []
    t_start = time.monotonic()
    last = (t_start, [0] * len(viewers), [0] * len(viewers))
    print(
        f"{'t_s':>6} {'rss_mb':>8} {'threads':>7} {'telemetry_hz(min/mean)':>23} {'fpv_fps(min/mean)':>18} "
        f"{'missions':>8} {'errors':>6}",
        flush=True,
    )
    try:
        while time.monotonic() - t_start < args.minutes * 60:
            time.sleep(args.interval)
            now = time.monotonic()
            tel = [v.telemetry for v in viewers]
            fr = [v.frames for v in viewers]
            dt = now - last[0]
            hz = [(a - b) / dt for a, b in zip(tel, last[1])]
            fps = [(a - b) / dt for a, b in zip(fr, last[2])]
            last = (now, tel, fr)
            ps = proc_status(server.pid)
            flown = sum(v for k, v in stats.items() if k in ("goal", "collision", "timeout"))
            s = {
                "t_s": round(now - t_start, 1),
                **{k: round(v, 1) for k, v in ps.items()},
                "telemetry_hz_min": round(min(hz), 1),
                "telemetry_hz_mean": round(sum(hz) / len(hz), 1),
                "fpv_fps_min": round(min(fps), 1),
                "fpv_fps_mean": round(sum(fps) / len(fps), 1),
                "missions": flown,
                "viewer_errors": sum(v.errors for v in viewers),
            }
            samples.append(s)
            print(
                f"{s['t_s']:>6} {s['rss_mb']:>8.1f} {s['threads']:>7} {s['telemetry_hz_min']:>11.1f} / "
                f"{s['telemetry_hz_mean']:<9.1f} {s['fpv_fps_min']:>7.1f} / {s['fpv_fps_mean']:<8.1f} "
                f"{flown:>8} {s['viewer_errors']:>6}",
                flush=True,
            )
    finally:
        stop.set()
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
    first = samples[0] if samples else {}
    after_warmup = samples[min(1, len(samples) - 1)] if samples else {}
    final = samples[-1] if samples else {}
    records = sorted(Path(runs).rglob("*.mcap"))
    print(
        json.dumps(
            {
                "minutes": args.minutes,
                "viewers": args.viewers,
                "rss_mb_first_sample": first.get("rss_mb"),
                "rss_mb_after_warmup": after_warmup.get("rss_mb"),
                "rss_mb_end": final.get("rss_mb"),
                "rss_growth_after_warmup_mb": round(final.get("rss_mb", 0) - after_warmup.get("rss_mb", 0), 1),
                "telemetry_hz_min": min((s["telemetry_hz_min"] for s in samples), default=None),
                "telemetry_hz_mean": round(sum(s["telemetry_hz_mean"] for s in samples) / max(1, len(samples)), 1),
                "fpv_fps_min": min((s["fpv_fps_min"] for s in samples), default=None),
                "fpv_fps_mean": round(sum(s["fpv_fps_mean"] for s in samples) / max(1, len(samples)), 1),
                "missions": {k: v for k, v in stats.items()},
                "records": len(records),
                "record_mb": round(sum(p.stat().st_size for p in records) / 2**20, 1),
                "viewer_errors": final.get("viewer_errors"),
                "threads_end": final.get("threads"),
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Drive a running console over its API: send an instruction, start, follow the telemetry, hold.

    .venv/bin/vlmppi serve &            # in another terminal
    .venv/bin/python examples/drive_console.py --url http://127.0.0.1:8000 "keep to the right"

Shows: the REST calls an operator's buttons make and the telemetry WebSocket a viewer reads.
"""

import argparse
import json
import time

import httpx
from websockets.sync.client import connect

ap = argparse.ArgumentParser()
ap.add_argument("instruction", nargs="?", default="keep to the right")
ap.add_argument("--url", default="http://127.0.0.1:8000")
ap.add_argument("--seconds", type=float, default=6.0)
args = ap.parse_args()

print(httpx.post(args.url + "/api/command", json={"text": args.instruction}).json()["message"])
print(httpx.post(args.url + "/api/mission/start", json={}).json()["message"])
seen = []
with connect(args.url.replace("http", "ws", 1) + "/ws/telemetry") as ws:
    t0 = time.monotonic()
    while time.monotonic() - t0 < args.seconds:
        s = json.loads(ws.recv(timeout=5))
        if not seen or (s["mode"], s["flight_state"]) != seen[-1][1:]:
            seen.append((round(s["t"], 2), s["mode"], s["flight_state"]))
            print(f"t={s['t']:6.2f} s  {s['flight_state']:8s} mode={s['mode']:12s} ({s['mode_source']})")
print(httpx.post(args.url + "/api/mission/hold").json()["message"])
print(json.dumps({"timeline": seen}))

"""The console's API against the real app: a `vlmppi serve` process on a free loopback port, real HTTP
and WebSocket clients, the headless sim underneath."""

import io
import json
import socket
import struct
import threading
import time

import httpx
import pytest
from PIL import Image
from websockets.sync.client import connect

from conftest import ROOT
from console_server import ConsoleServer
from vlmppi.modes import MODES


@pytest.fixture(scope="module")
def server():
    # slower than real time, so that the whole scripted mission below fits before the goal even on a busy CI machine
    with ConsoleServer("--time-scale", "0.7", "--latency", "1.0") as s:
        yield s


def post(server, path, body=None, **kw):
    return httpx.post(server.url + path, json=body, timeout=15, **kw)


def test_reads(server):
    h = httpx.get(server.url + "/api/health").json()
    assert h["status"] == "ok" and h["selector"] == "offline" and not h["control_requires_token"]
    modes = httpx.get(server.url + "/api/modes").json()
    assert [m["key"] for m in modes] == [m.key for m in MODES]
    assert all(m["enabled"] and m["colour"].startswith("#") and m["params"] for m in modes)
    scenes = {s["name"] for s in httpx.get(server.url + "/api/scenes").json()}
    assert {"apartment", "office"} <= scenes
    st = server.state()
    for key in (
        "flight_state",
        "mode",
        "mode_source",
        "position",
        "speed_mps",
        "instruction",
        "candidates",
        "selector",
    ):
        assert key in st
    assert st["flight_state"] == "idle" and len(st["candidates"]) == 6
    spec = httpx.get(server.url + "/openapi.json").json()
    for path in (
        "/api/health",
        "/api/modes",
        "/api/state",
        "/api/decisions",
        "/api/mission/start",
        "/api/command",
        "/api/mode",
        "/api/modes/left_hug",  # one PATCH path per mode, each with its parameters' schema (server/openapi.py)
        "/api/fpv.jpg",
        "/stream/fpv",
    ):
        assert path in spec["paths"], path
    assert httpx.get(server.url + "/docs").status_code == 200


def test_fpv_frame_and_stream(server):
    r = httpx.get(server.url + "/api/fpv.jpg", timeout=10)
    assert r.status_code == 200 and r.headers["content-type"] == "image/jpeg"
    assert Image.open(io.BytesIO(r.content)).size == (640, 480)
    ids = []
    with httpx.stream("GET", server.url + "/stream/fpv", timeout=10) as s:
        assert s.headers["content-type"].startswith("multipart/x-mixed-replace")
        buf = b""
        for chunk in s.iter_bytes():
            buf += chunk
            while b"X-Frame-Id: " in buf and b"\r\n\r\n" in buf.split(b"X-Frame-Id: ", 1)[1]:
                head, rest = buf.split(b"X-Frame-Id: ", 1)
                fid, rest = rest.split(b"\r\n", 1)
                ids.append(int(fid))
                buf = rest
            if len(ids) >= 3:
                break
    assert len(set(ids)) >= 3 and ids == sorted(ids)


def test_a_whole_mission_over_the_api(server):
    assert post(server, "/api/command", {"text": "keep to the right"}).status_code == 200
    r = post(server, "/api/mission/start", {})
    assert r.status_code == 200, r.text
    r = post(server, "/api/mission/start", {})
    assert r.status_code == 409 and "already flying" in r.json()["detail"]
    seen = []
    with connect(server.url.replace("http", "ws") + "/ws/telemetry") as ws:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            msg = json.loads(ws.recv(timeout=5))
            seen.append(msg)
            if msg["mode"] == "right_hug" and msg["mode_source"] == "selector" and msg["flight_state"] == "flying":
                break
    assert seen[-1]["mode"] == "right_hug", [m["mode"] for m in seen[-5:]]
    assert seen[-1]["selector"]["last_decision"]["key"] == "right_hug"
    # telemetry arrives at >= 10 Hz
    with connect(server.url.replace("http", "ws") + "/ws/telemetry") as ws:
        t0 = time.monotonic()
        n = sum(1 for _ in range(25) if ws.recv(timeout=5))
        assert n / (time.monotonic() - t0) >= 10

    # hold: the speed falls near zero; resume
    assert post(server, "/api/mission/hold").status_code == 200
    s = server.wait_for(lambda s: s["flight_state"] == "holding" and s["speed_mps"] < 0.1, 15, "the hold")
    assert s["hold_reason"] == "operator hold"
    assert post(server, "/api/mission/resume").json()["flight_state"] == "flying"
    # take right_hug off the menu: the selector avoids it
    r = httpx.patch(server.url + "/api/modes/right_hug", json={"enabled": False})
    assert r.status_code == 200 and r.json()["enabled"] is False
    s = server.wait_for(
        lambda s: (
            s["selector"]["last_decision"]["t_query"] > s["t"] - 3.0
            and s["mode"] != "right_hug"
            and s["selector"]["last_decision"]["outcome"] == "ok"
        ),
        20,
        "a decision without right_hug",
    )
    assert "right_hug" not in [c["key"] for c in s["candidates"] if c["enabled"]]
    assert httpx.patch(server.url + "/api/modes/right_hug", json={"enabled": True}).status_code == 200

    # tune a guide parameter live
    r = httpx.patch(server.url + "/api/modes/left_hug", json={"params": {"delta_ref_m": 0.7}})
    assert r.status_code == 200 and r.json()["params"]["delta_ref_m"] == 0.7

    # lock and unlock a mode
    assert post(server, "/api/mode", {"mode": "high_fly"}).status_code == 200
    s = server.wait_for(lambda s: s["mode"] == "high_fly" and s["mode_source"] == "lock", 5, "the lock")
    assert s["flight_state"] == "flying"
    assert post(server, "/api/mode", {"mode": None}).status_code == 200
    server.wait_for(lambda s: s["mode_source"] == "selector" and s["mode"] == "right_hug", 20, "auto selection again")

    decisions = httpx.get(server.url + "/api/decisions").json()
    assert decisions and {"t_query", "instruction", "index", "reason", "latency_s", "outcome"} <= set(decisions[0])
    assert all(f"{m.index}: {m.name}, {m.colour_name} line" in decisions[0]["prompt"] for m in MODES)
    assert not server.state()["selector"]["last_decision"]["prompt"]  # the 25 Hz telemetry does not carry it


@pytest.mark.parametrize(
    "method,path,body,status,needle",
    [
        ("post", "/api/mode", {"mode": "sideways"}, 422, "unknown mode"),
        ("post", "/api/mode", {"mode": 7}, 422, "out of range"),
        ("patch", "/api/modes/sideways", {"enabled": False}, 404, "unknown mode"),
        ("patch", "/api/modes/left_hug", {"params": {"delta_ref_m": 99}}, 422, "delta_ref_m"),
        ("patch", "/api/modes/left_hug", {"params": {"flux": 1}}, 422, "unknown parameter"),
        ("post", "/api/command", {"text": "x" * 10000}, 422, "text"),
        ("post", "/api/command", {"text": "x" * 600}, 422, "limit is 500"),
        ("post", "/api/command", {"text": "   "}, 422, "empty"),
        ("post", "/api/command", {"txt": "hello"}, 422, "text"),
        ("post", "/api/mission/start", {"scene": "moon"}, 422, "unknown scene"),
        ("post", "/api/mission/start", {"start": [2.8, -0.4, 0.5]}, 422, "inside an obstacle"),
        ("post", "/api/mission/start", {"goal": [1, 2]}, 422, "goal"),
    ],
)
def test_bad_input_gets_a_clear_4xx_and_the_flight_goes_on(server, method, path, body, status, needle):
    before = server.state()
    r = getattr(httpx, method)(server.url + path, json=body, timeout=15)
    assert r.status_code == status, r.text
    assert needle in r.json()["detail"]
    after = server.state()
    assert after["t"] >= before["t"] and after["flight_state"] not in ("collision",)


def test_bad_json_is_a_422(server):
    r = httpx.post(server.url + "/api/command", content=b'{"text": ', headers={"content-type": "application/json"})
    assert r.status_code == 422 and "not valid JSON" in r.json()["detail"]


def test_five_viewers_see_the_same_state_and_clients_vanishing_mid_frame_cost_nothing(server):
    url = server.url.replace("http", "ws") + "/ws/telemetry"
    got = [[] for _ in range(5)]

    start = threading.Barrier(5)

    def viewer(i):
        with connect(url) as ws:
            start.wait(timeout=10)
            t0 = time.monotonic()
            while time.monotonic() - t0 < 1.5:
                got[i].append(json.loads(ws.recv(timeout=5)))

    threads = [threading.Thread(target=viewer, args=(i,)) for i in range(5)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=30)
    assert all(len(g) >= 25 for g in got), [len(g) for g in got]  # each at >= ~17 Hz
    # the same stream at the same time: overlapping snapshot ranges, equal payloads wherever two saw one
    assert max(g[0]["seq"] for g in got) < min(g[-1]["seq"] for g in got)
    by_seq = {}
    for g in got:
        for m in g:
            by_seq.setdefault(m["seq"], []).append(m)
    shared = [ms for ms in by_seq.values() if len(ms) > 1]
    assert shared and all(all(m == ms[0] for m in ms) for ms in shared)
    assert max(g[-1]["t"] for g in got) - min(g[-1]["t"] for g in got) < 0.3
    # clients that vanish mid-frame, 50 in a row on each stream: a few bytes of a frame read, then a reset
    for _ in range(50):
        vanish_mid_frame(server.port, WS_REQUEST)
        vanish_mid_frame(server.port, b"GET /stream/fpv HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
    assert httpx.get(server.url + "/api/health", timeout=5).status_code == 200
    s1 = server.state()
    time.sleep(0.5)
    assert server.state()["seq"] > s1["seq"]  # still publishing
    with connect(url) as ws:  # and a new viewer is served as before
        assert json.loads(ws.recv(timeout=5))["seq"] > s1["seq"]
    r = httpx.get(server.url + "/api/fpv.jpg", timeout=10)
    assert r.status_code == 200 and r.content[:2] == b"\xff\xd8"


WS_REQUEST = (
    b"GET /ws/telemetry HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
)


def vanish_mid_frame(port: int, request: bytes) -> None:
    """A client that asks, reads the response head and part of the first frame, and is gone (TCP reset)."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(request)
        got = b""
        while b"\r\n\r\n" not in got or len(got.split(b"\r\n\r\n", 1)[1]) < 200:
            chunk = sock.recv(256)
            assert chunk, "the server closed first"
            got += chunk
        assert got.startswith((b"HTTP/1.1 101", b"HTTP/1.1 200"))
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))  # reset, not a clean close


def test_schema_in_shared_is_fresh():
    from vlmppi.messages import api_schema_text

    assert (ROOT / "shared" / "api.schema.json").read_text() == api_schema_text(), (
        "regenerate: vlmppi schema --out shared/api.schema.json"
    )


def test_control_needs_a_token_off_loopback():
    with ConsoleServer("--time-scale", "3", host="0.0.0.0", env={"VLMPPI_TOKEN": "s3cret"}) as s:
        assert httpx.get(s.url + "/api/health").json()["control_requires_token"]
        assert httpx.get(s.url + "/api/state").status_code == 200  # watching needs no token
        r = httpx.post(s.url + "/api/command", json={"text": "keep left"})
        assert r.status_code == 401 and "token" in r.json()["detail"]
        r = httpx.post(s.url + "/api/command", json={"text": "keep left"}, headers={"Authorization": "Bearer nope"})
        assert r.status_code == 401
        r = httpx.post(s.url + "/api/command", json={"text": "keep left"}, headers={"Authorization": "Bearer s3cret"})
        assert r.status_code == 200
    with ConsoleServer("--time-scale", "3", host="0.0.0.0", env={"VLMPPI_TOKEN": ""}) as s:
        r = httpx.post(s.url + "/api/mission/start", json={})
        assert r.status_code == 403 and "watch" in r.json()["detail"]


def test_the_fpv_has_a_frame_before_anyone_asks_and_a_busy_loop_does_not_hide_it(tmp_path):
    """The loop renders one FPV frame as it starts, watched or not, so /api/fpv.jpg answers with the
    latest frame at once even while the loop thread is busy for longer than the request waits (it gave
    a 503 "no FPV frame yet" when its first request met the loop building a new mission's routes)."""
    from vlmppi.config import Settings
    from vlmppi.runtime.service import MissionService

    s = Settings()
    s.record.enabled = False
    service = MissionService(s, scene="apartment", selector="offline")
    service.start_thread()
    try:
        fid, frame = service.wait_frame(0, timeout=30)  # waiting is not asking: nobody watches the FPV
        assert frame is not None and fid >= 1
        assert Image.open(io.BytesIO(frame)).size == (s.camera.width, s.camera.height)
        busy = threading.Thread(target=service.call, args=(lambda: time.sleep(3.0),), kwargs={"timeout": 10})
        busy.start()
        time.sleep(0.2)  # the loop thread is in the command now
        t0 = time.monotonic()
        fid2, frame2 = service.latest_frame()
        assert frame2 is not None and fid2 >= fid and time.monotonic() - t0 < 0.5
        busy.join()
    finally:
        service.stop()

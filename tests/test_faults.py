"""Faults the flight survives, end to end in the console: a selector answer that takes 10 s while the drone
flies. (The selector's own faults — timeout, HTTP 500, refused connection, garbage, an out-of-range index —
are in test_selectors.py; N failures in a row holding the drone in test_language.py and, recorded, in
test_recording.py; clients that vanish mid-frame in test_console_api.py; an unwritable run folder and a
full disk in test_recording.py.)"""

import time

import httpx
import numpy as np

from console_server import ConsoleServer
from fake_vlm import FakeVlm
from vlmppi.runtime.records import read_record


def test_a_10_s_answer_while_the_drone_flies():
    """The drone keeps flying the last mode for the 10 s the answer takes, then switches."""
    with FakeVlm(answer_index=2) as fake:
        env = {
            "VLMPPI_GROUNDING__OPENAI__BASE_URL": fake.url + "/v1",
            "VLMPPI_GROUNDING__OPENAI__API_KEY": "sk-local",
            "VLMPPI_GROUNDING__TIMEOUT_S": "20",
            "VLMPPI_GROUNDING__REQUERY_S": "60",
            # a slow left_hug, so the mission is still flying when the slow answer lands
            "VLMPPI_MODES__LEFT_HUG__V_MAX_MPS": "0.45",
        }
        with ConsoleServer("--selector", "openai", "--time-scale", "1", env=env) as server:
            post = lambda path, body=None: httpx.post(server.url + path, json=body, timeout=15)  # noqa: E731
            assert post("/api/command", {"text": "keep to the left"}).status_code == 200
            assert post("/api/mission/start", {}).status_code == 200
            server.wait_for(lambda s: s["mode"] == "left_hug" and s["flight_state"] == "flying", 30, "left_hug")
            fake.behaviour, fake.sleep_s, fake.answer_index = "sleep", 10.0, 3
            asked = time.monotonic()
            assert post("/api/command", {"text": "keep to the right"}).status_code == 200
            seen = []
            while time.monotonic() - asked < 9.0:
                seen.append(server.state())
                time.sleep(0.25)
            assert all(s["flight_state"] == "flying" and s["mode"] == "left_hug" for s in seen)
            assert sum(s["selector"]["status"] == "querying" for s in seen) >= 0.9 * len(seen)
            path = np.array([s["position"] for s in seen])
            assert np.linalg.norm(path[-1] - path[0]) > 1.5  # it flew on meanwhile (0.45 m/s for 9 s)
            assert np.all(np.diff([s["t"] for s in seen]) > 0)  # and the loop kept its clock
            s = server.wait_for(lambda s: s["mode"] == "right_hug", 20, "the slow answer")
            d = s["selector"]["last_decision"]
            assert d["outcome"] == "ok" and d["latency_s"] >= 10.0 and s["selector"]["failures_in_row"] == 0
            assert s["flight_state"] == "flying"
            record = httpx.get(server.url + "/api/health", timeout=5).json()["record"]
        rec = read_record(record)  # the console stopped: the record is complete
        assert rec.complete and rec.outcome["outcome"] == "stopped"
        answers = [m for _, m in rec.messages["/selector/answer"]]
        slow = [a for a in answers if a["key"] == "right_hug"]
        assert slow and slow[0]["latency_s"] >= 10.0
        cmds = [m["command"] for _, m in rec.messages["/operator/command"]]
        assert cmds[:3] == ["instruction", "start", "instruction"]
        assert rec.count("/fpv/image") == 0  # nobody watched the FPV, so none was rendered


def test_sigterm_with_a_viewer_attached_stops_the_console_and_closes_the_record():
    """Stopping the console (SIGTERM, as docker stop does) while a browser holds the MJPEG stream open:
    it exits within seconds and the flight's record is closed with its outcome."""
    import threading

    with ConsoleServer("--time-scale", "1") as server:
        assert httpx.post(server.url + "/api/mission/start", json={}, timeout=15).status_code == 200
        record = httpx.get(server.url + "/api/health", timeout=5).json()["record"]
        got = []

        def viewer():
            try:
                with httpx.stream("GET", server.url + "/stream/fpv", timeout=30) as s:
                    for chunk in s.iter_bytes():
                        got.append(len(chunk))
            except httpx.HTTPError:
                pass

        threading.Thread(target=viewer, daemon=True).start()
        deadline = time.monotonic() + 10
        while sum(got) < 20000 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert sum(got) >= 20000  # a frame or more came through
        t0 = time.monotonic()
        server.proc.terminate()
        server.proc.wait(timeout=15)
        assert time.monotonic() - t0 < 10 and server.proc.returncode == 0
    rec = read_record(record)
    assert rec.complete and rec.outcome["outcome"] == "stopped" and rec.count("/fpv/image") > 0

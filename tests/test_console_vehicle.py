"""`vlmppi serve --vehicle mavlink` with the sim-vehicle as the drone: the vehicle in telemetry, Arm, a guarded
Take off, a mission from where the drone is, a guarded emergency stop; the page's vehicle panel in Chromium.
And the sim console refusing what only a real vehicle does."""

import time

import httpx
import pytest

from console_server import ConsoleServer
from sim_vehicle import THREAD_ENV, SimVehicle, over_dining_table
from test_console_browser import ARGS, CHROMIUM
from vlmppi.runtime.records import read_record

RELAXED = {**THREAD_ENV, "VLMPPI_SAFETY__ODOMETRY_MAX_AGE_S": "1.0"}  # a shared machine: see test_real_flight


def test_serve_mavlink_arm_takeoff_mission_and_a_guarded_emergency_stop():
    with SimVehicle() as sv:
        args = ("--vehicle", "mavlink", "--connect", sv.connect, "--camera", sv.stream, "--goal", "5,0,1")
        with ConsoleServer(*args, env=RELAXED) as server:
            post = lambda path, body=None: httpx.post(server.url + path, json=body, timeout=30)  # noqa: E731
            assert httpx.get(server.url + "/api/health", timeout=5).json()["vehicle"] == "mavlink"
            s = server.wait_for(lambda s: s["camera"]["status"] == "ok", 60, "the camera stream")
            v = s["vehicle"]
            assert v["kind"] == "mavlink" and not v["armed"] and v["autopilot_mode"] == "AUTO.LOITER"
            assert v["link_ok"] and v["message_rate_hz"] > 10 and 16.0 < v["battery_v"] < 16.9
            assert v["firmware"].startswith("PX4")

            r = post("/api/mission/start", {})
            assert r.status_code == 409 and "disarmed" in r.json()["detail"]
            r = post("/api/vehicle/takeoff", {})
            assert r.status_code == 422 and "confirm" in r.json()["detail"]
            assert post("/api/vehicle/arm").status_code == 200
            server.wait_for(lambda s: s["vehicle"]["armed"], 10, "armed")
            r = post("/api/vehicle/takeoff", {"confirm": True})
            assert r.status_code == 200, r.text
            sv.wait_for(lambda s: s["position"][2] > 0.85, 60, "the climb")

            assert post("/api/command", {"text": "keep to the left"}).status_code == 200
            r = post("/api/mission/start", {})
            assert r.status_code == 200, r.text
            s = server.wait_for(
                lambda s: s["flight_state"] == "flying" and s["mode"] == "left_hug", 60, "flying left_hug"
            )
            assert s["vehicle"]["autopilot_mode"] == "OFFBOARD"
            record = httpx.get(server.url + "/api/health", timeout=5).json()["record"]
            sv.wait_for(lambda s: s["position"][0] > 0.6, 60, "the drone under way")

            r = post("/api/vehicle/emergency-stop", {})
            assert r.status_code == 422 and "falls" in r.json()["detail"]
            assert sv.status()["armed"]  # the unconfirmed stop stopped nothing
            r = post("/api/vehicle/emergency-stop", {"confirm": True})
            assert r.status_code == 200 and r.json()["message"] == "motors disarmed"
            assert not sv.status()["armed"]
            s = server.wait_for(lambda s: s["flight_state"] == "emergency_stop", 20, "the flight ended")
            assert s["safety"]["state"] == "ended"
    rec = read_record(record)
    assert rec.complete and rec.outcome["outcome"] == "emergency_stop"
    actions = [m["action"] for _, m in rec.messages["/safety"]]
    assert "emergency_stop" in actions and "end" in actions
    cmds = [(m["command"], m["ok"]) for _, m in rec.messages["/operator/command"]]
    assert ("arm", True) in cmds and ("takeoff", True) in cmds and ("emergency_stop", True) in cmds


def test_serve_mavlink_land_above_the_table_moves_to_free_floor_first():
    """Land pressed while the drone hovers above the dining table: the autopilot's LAND would come down on it;
    the console first moves the drone to the nearest free floor the map shows (the event list says so),
    then LAND disarms it there, with no contact."""
    with SimVehicle() as sv:
        args = ("--vehicle", "mavlink", "--connect", sv.connect, "--goal", "5.3,0.3,1.3", "--viser-port", "0")
        with ConsoleServer(*args, env=RELAXED) as server:
            post = lambda path, body=None: httpx.post(server.url + path, json=body, timeout=30)  # noqa: E731
            assert post("/api/vehicle/arm").status_code == 200
            server.wait_for(lambda s: s["vehicle"]["armed"], 10, "armed")
            assert post("/api/vehicle/takeoff", {"confirm": True}).status_code == 200
            sv.wait_for(lambda s: s["position"][2] > 0.85, 60, "the climb")
            assert post("/api/mode", {"mode": "shortest"}).status_code == 200
            assert post("/api/mission/start", {}).status_code == 200
            server.wait_for(lambda s: s["flight_state"] == "goal", 120, "the goal above the table")
            r = post("/api/mission/land")
            assert r.status_code == 200, r.text
            s = sv.wait_for(lambda s: not s["armed"], 90, "the landing beside the table")
            x, y, z = s["position"]
            assert s["crashes"] == [] and z < 0.05, s
            assert not over_dining_table(x, y), s
            events = httpx.get(server.url + "/api/events", timeout=10).json()
            texts = [e["text"] for e in (events["events"] if isinstance(events, dict) else events)]
            assert any("to free floor before landing" in t for t in texts), texts


def test_the_sim_console_refuses_what_only_a_real_vehicle_does():
    with ConsoleServer("--time-scale", "1", env=THREAD_ENV) as server:
        for path, body in (("/api/vehicle/arm", None), ("/api/vehicle/takeoff", {"confirm": True})):
            r = httpx.post(server.url + path, json=body, timeout=15)
            assert r.status_code == 409 and "no autopilot" in r.json()["detail"]
        r = httpx.post(server.url + "/api/vehicle/emergency-stop", json={"confirm": "yes"}, timeout=15)
        assert r.status_code == 422  # not a boolean
        s = httpx.get(server.url + "/api/state", timeout=5).json()
        assert s["vehicle"]["kind"] == "sim" and s["safety"]["state"] == "ok"


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")
def test_the_vehicle_panel_in_chromium():
    from playwright.sync_api import expect, sync_playwright

    with SimVehicle() as sv:
        args = ("--vehicle", "mavlink", "--connect", sv.connect, "--goal", "5,0,1")
        with ConsoleServer(*args, env=RELAXED) as server, sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1600, "height": 1100})
            page.goto(server.url + "/")
            expect(page.locator("#veh-kind")).to_have_text("mavlink", timeout=20000)
            expect(page.locator("#veh-link")).to_have_attribute("data-ok", "true")
            expect(page.locator("#veh-battery")).to_contain_text(" V")
            expect(page.locator("#veh-armed")).to_have_text("disarmed")
            expect(page.locator("#estop")).to_be_disabled()
            page.click("#arm")
            expect(page.locator("#veh-armed")).to_have_text("ARMED", timeout=15000)
            # the emergency stop asks first; Cancel stops nothing
            page.click("#estop")
            expect(page.locator("#confirm")).to_be_visible()
            expect(page.locator("#confirm-text")).to_contain_text("drone falls")
            page.click("#confirm-no")
            expect(page.locator("#confirm")).to_be_hidden()
            time.sleep(0.5)
            assert sv.status()["armed"]
            # Take off asks too; Confirm climbs
            page.click("#takeoff")
            expect(page.locator("#confirm-text")).to_contain_text("1.00 m")
            page.click("#confirm-yes")
            sv.wait_for(lambda s: s["position"][2] > 0.7, 60, "the climb the page asked for")
            expect(page.locator("#veh-mode")).to_contain_text("OFFBOARD", timeout=10000)
            page.screenshot(path=str(server_shot()))
            page.click("#estop")
            page.click("#confirm-yes")
            sv.wait_for(lambda s: not s["armed"], 10, "the confirmed emergency stop")
            browser.close()


def server_shot():
    from conftest import ROOT

    out = ROOT / "test-output"
    out.mkdir(exist_ok=True)
    return out / "console-vehicle-panel.png"

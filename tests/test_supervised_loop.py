"""The supervised mission loop on a live `vlmppi serve`: a bug in a plug-in mode's guide cost (tests/faulty_mode.py,
set off by one of its parameters) raises inside the loop thread while the drone flies. The loop must not die
silently: the flight state is ``fault`` with the reason, the vehicle holds (the sim is no longer stepped), the
record closes with the reason, /api/health answers 503, the event list says it; Reset recovers and Start flies
again. Reset also restores the configured menu and parameters (the rule in runtime/service.py)."""

from __future__ import annotations

import httpx
import pytest

from conftest import ROOT
from console_server import ConsoleServer
from vlmppi.runtime.records import read_record

PLUGIN = str(ROOT / "tests" / "faulty_mode.py")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    env = {"VLMPPI_RECORD__DIR": str(tmp_path_factory.mktemp("records"))}
    with ConsoleServer("--time-scale", "0", "--latency", "0.5", "--mode-plugin", PLUGIN, env=env) as s:
        yield s


def post(server, path, body=None):
    return httpx.post(server.url + path, json=body, timeout=30)


def test_a_fault_holds_reports_and_reset_recovers(server):
    assert post(server, "/api/mission/start", {}).status_code == 200
    flying = server.wait_for(lambda s: s["flight_state"] == "flying" and s["t"] > 0.5, what="flying")
    record = httpx.get(server.url + "/api/health").json()["record"]
    assert record
    r = httpx.patch(server.url + "/api/modes/faulty", json={"params": {"fail": True}}, timeout=30)
    assert r.status_code == 200, r.text  # valid: the bug is in the plug-in, found when the planner runs it
    s = server.wait_for(lambda s: s["flight_state"] == "fault", what="the fault")
    assert "PluginBug" in s["fault_reason"] and "faulty_mode.py" in s["fault_reason"]
    t_fault = s["t"]
    assert s["t"] >= flying["t"]
    # the vehicle holds: the sim is no longer stepped, so nothing moves
    later = server.wait_for(lambda x: x["seq"] > s["seq"] + 5, what="more telemetry")
    assert later["t"] == t_fault and later["position"] == s["position"]
    assert later["real_time_factor"] is None
    h = httpx.get(server.url + "/api/health")
    assert h.status_code == 503 and h.json()["status"] == "fault" and "PluginBug" in h.json()["fault_reason"]
    events = httpx.get(server.url + "/api/events", params={"limit": 500}).json()
    faults = [e for e in events if e["source"] == "loop" and e["kind"] == "fault"]
    assert len(faults) == 1 and faults[0]["level"] == "error" and "PluginBug" in faults[0]["text"]
    assert any(e["source"] == "tuning" and "fail" in e["text"] for e in events)  # the edit that set it off
    # the summary says how it ended
    assert s["summary"]["outcome"] == "fault" and "PluginBug" in s["summary"]["reason"]
    # the record is closed with the fault as its outcome and the reason in its log
    rec = read_record(record)
    assert rec.complete and rec.outcome["outcome"] == "fault" and "PluginBug" in rec.outcome["fault"]
    assert any("fault: " in m.message and "PluginBug" in m.message for _, m in rec.messages["/log"])

    # Reset recovers: idle, healthy, the parameter back to its configured value, and Start flies again
    assert post(server, "/api/mission/reset").status_code == 200
    s = server.wait_for(lambda s: s["flight_state"] == "idle", what="idle after reset")
    assert s["fault_reason"] is None and s["summary"] is None
    assert httpx.get(server.url + "/api/health").status_code == 200
    faulty = next(m for m in httpx.get(server.url + "/api/modes").json() if m["key"] == "faulty")
    assert faulty["params"]["fail"] is False
    assert post(server, "/api/mission/start", {}).status_code == 200
    server.wait_for(lambda s: s["flight_state"] == "flying" and s["t"] > 1.0, what="flying again")
    assert post(server, "/api/mission/reset").status_code == 200


def test_reset_restores_the_configured_menu_and_parameters(server):
    """Untick a mode, tune another, lock a third: Reset puts every mode back on the menu, every parameter at its
    configured value and the selection back to Auto; /api/modes and the telemetry say so (the page renders them)."""
    modes = {m["key"]: m for m in httpx.get(server.url + "/api/modes").json()}
    z0 = modes["high_fly"]["params"]["z_ref_m"]
    rev0 = server.state()["modes_rev"]
    assert httpx.patch(server.url + "/api/modes/right_hug", json={"enabled": False}).status_code == 200
    r = httpx.patch(server.url + "/api/modes/high_fly", json={"params": {"z_ref_m": z0 - 0.5}})
    assert r.status_code == 200 and r.json()["params"]["z_ref_m"] == z0 - 0.5
    assert post(server, "/api/mode", {"mode": "left_hug"}).status_code == 200
    assert server.state()["modes_rev"] > rev0
    assert post(server, "/api/mission/reset").status_code == 200
    modes = {m["key"]: m for m in httpx.get(server.url + "/api/modes").json()}
    assert all(m["enabled"] for m in modes.values())
    assert modes["high_fly"]["params"]["z_ref_m"] == z0
    s = server.state()
    assert s["mode_source"] != "lock" and all(c["enabled"] for c in s["candidates"])
    events = httpx.get(server.url + "/api/events", params={"limit": 500}).json()
    assert any(e["source"] == "tuning" and e["kind"] == "restore" and "high_fly" in e["text"] for e in events)
    who = [e["who"] for e in events if e["source"] == "operator" and e["kind"] == "lock"]
    assert who and all(w.startswith("api @ 127.0.0.1") for w in who)  # no X-Operator header: an API client

"""The operator page in a real headless Chromium (Playwright, the Debian chromium that .ci/run installs):
FPV image changes, an instruction changes the mode indicator, a mode button locks, Hold holds."""

import os
import shutil
import time

import pytest

from conftest import ROOT
from console_server import ConsoleServer

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
OUT = ROOT / "test-output"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

# a digest of the frame the FPV <img> (an MJPEG stream) shows now
FRAME_DIGEST = """() => {
  const img = document.getElementById("fpv");
  const c = document.createElement("canvas");
  c.width = img.naturalWidth;
  c.height = img.naturalHeight;
  const g = c.getContext("2d");
  g.drawImage(img, 0, 0);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let h = 0;
  for (let i = 0; i < d.length; i += 7) h = (Math.imul(h, 31) + d[i]) | 0;
  return h;
}"""

if CHROMIUM is None and os.environ.get("CI"):
    raise RuntimeError("CI must install chromium (apt-get install chromium) for the browser test")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")


def test_the_console_page_in_chromium(tmp_path):
    from playwright.sync_api import expect, sync_playwright

    OUT.mkdir(exist_ok=True)
    # half real time: Chromium rendering the 3D view in software competes for the two cores, and the
    # mission must still be flying when Hold is clicked
    with ConsoleServer("--time-scale", "0.5", "--latency", "1.0", viser=True) as server, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(server.url + "/")
        expect(page.locator("#connection")).to_have_attribute("data-connected", "true", timeout=15000)
        expect(page.locator("[data-mode]")).to_have_count(7)  # six buttons and the mode indicator
        assert page.locator("#view3d").get_attribute("src").endswith(f":{server.viser_port}")

        page.fill("#instruction", "keep to the left")
        page.press("#instruction", "Enter")
        expect(page.locator("#instruction-current")).to_contain_text("keep to the left", timeout=30000)
        page.click("#start")
        expect(page.locator("#mode")).to_have_attribute("data-mode", "left_hug", timeout=60000)
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "flying", timeout=30000)

        # the FPV image changes while flying: two frames of the <img> the operator sees, read through a canvas
        # (a screenshot of the page takes seconds while Chromium renders the 3D view in software, and the
        # flight must still be on when Hold is clicked)
        frame_a = page.evaluate(FRAME_DIGEST)
        page.wait_for_function(f"({FRAME_DIGEST})() !== {frame_a}", timeout=10000, polling=100)
        st = server.state()
        assert st["flight_state"] == "flying", f"the flight ended before Hold: {st['flight_state']} at t={st['t']} s"
        page.click("#hold")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "holding", timeout=30000)
        expect(page.locator("#resume")).to_be_enabled()
        assert server.state()["flight_state"] == "holding"
        # a mode button locks that mode
        page.click('.mode-btn[data-mode="high_fly"]')
        expect(page.locator("#mode")).to_have_attribute("data-mode", "high_fly", timeout=30000)
        expect(page.locator('.mode-btn[data-mode="high_fly"]')).to_have_class("mode-btn active locked")
        time.sleep(1.5)
        page.screenshot(path=str(OUT / "console.png"), full_page=True)
        page.click("#tab-decisions")  # the decision log shares its panel with the event list
        rows = page.locator("#decisions tbody tr")
        expect(rows.first).to_be_visible(timeout=15000)
        # a decision's details: the prompt the selector was asked, with the mode <-> colour mapping
        rows.first.click()
        prompt = page.locator("#decisions pre.prompt").first
        expect(prompt).to_contain_text('Current operator instruction: "keep to the left"', timeout=15000)
        expect(prompt).to_contain_text("2: Left Hug, yellow line")

        # the connection indicator says when the server is gone
        server.proc.terminate()
        expect(page.locator("#connection")).to_have_attribute("data-connected", "false", timeout=10000)
        expect(page.locator("#connection")).to_contain_text("server gone")
        browser.close()


def test_a_replay_in_chromium(tmp_path):
    """`vlmppi replay` of a recorded flight: the controls are disabled and say why; Play moves the drone in
    the telemetry the page receives; the scrubber seeks."""
    import json
    import subprocess
    import sys

    from playwright.sync_api import expect, sync_playwright

    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), VLMPPI_RECORD__DIR=str(tmp_path))
    r = subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", "fly", "--prompt", "keep to the left", "--json"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    record = json.loads(r.stdout.splitlines()[-1])["record"]
    OUT.mkdir(exist_ok=True)
    with ConsoleServer(record, "--speed", "1", command="replay", viser=True) as server, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        received = []

        def on_ws(ws):
            if ws.url.endswith("/ws/telemetry"):  # not viser's own socket in the 3D view's frame
                ws.on("framereceived", lambda payload: received.append(json.loads(payload)))

        page.on("websocket", on_ws)
        page.goto(server.url + "/")
        expect(page.locator("#connection")).to_have_attribute("data-connected", "true", timeout=15000)
        expect(page.locator("#replay-bar")).to_be_visible()
        for sel in ("#start", "#hold", "#land", "#reset", "#auto", "#instruction", '.mode-btn[data-mode="left_hug"]'):
            expect(page.locator(sel)).to_be_disabled()
            expect(page.locator(sel)).to_have_attribute(
                "title",
                "Replay of " + "/".join(record.split("/")[-2:]) + ": controls are disabled — this is a recorded flight "
                "(run vlmppi serve to fly)",
            )
        expect(page.locator("#replay-note")).to_contain_text("controls are disabled")
        page.wait_for_timeout(1000)  # (sync Playwright delivers events only while it waits)
        assert received and all(m["replay"]["t"] == 0.0 and not m["replay"]["playing"] for m in received)
        n0 = len(received)
        page.click("#replay-play")
        expect(page.locator("#replay-play")).to_have_text("Pause", timeout=5000)
        page.wait_for_timeout(4000)  # the record (11 s) must still be playing at the Pause click on a busy machine
        after = received[n0:]
        ts = [m["t"] for m in after]
        assert ts == sorted(ts) and ts[-1] - ts[0] > 3.0  # about real time
        moved = [m["position"] for m in after]
        assert sum((a - b) ** 2 for a, b in zip(moved[-1], moved[0])) ** 0.5 > 1.0  # the drone moves
        assert {m["mode"] for m in after} >= {"left_hug"}
        page.click("#replay-play")
        expect(page.locator("#replay-play")).to_have_text("Play", timeout=5000)
        page.locator("#replay-scrub").fill("2")
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and server.state()["t"] != 2.0:
            time.sleep(0.1)
        assert server.state()["t"] == 2.0 and not server.state()["replay"]["playing"]
        expect(page.locator("#replay-time")).to_contain_text("2.0 /")
        page.screenshot(path=str(OUT / "replay.png"), full_page=True)
        browser.close()


def test_a_plugin_mode_on_the_page(tmp_path):
    """`vlmppi serve --mode-plugin examples/custom_mode.py`: seven modes in /api/modes, seven buttons on the
    page (the plug-in's in its colour), and its button locks it."""
    import httpx
    from playwright.sync_api import expect, sync_playwright

    plugin = str(ROOT / "examples" / "custom_mode.py")
    with ConsoleServer("--time-scale", "0.5", "--mode-plugin", plugin) as server, sync_playwright() as p:
        modes = httpx.get(server.url + "/api/modes").json()
        assert [m["key"] for m in modes][-1] == "low_fly" and len(modes) == 7
        low = modes[-1]
        assert low["index"] == 6 and low["colour"] == "#ff9900" and low["params"]["height_m"] == 0.6
        assert low["params_schema"]["properties"]["height_m"]["exclusiveMinimum"] == 0.2
        assert len(server.state()["candidates"]) == 7
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(server.url + "/")
        expect(page.locator("#connection")).to_have_attribute("data-connected", "true", timeout=15000)
        expect(page.locator(".mode-btn")).to_have_count(7)
        button = page.locator('.mode-btn[data-mode="low_fly"]')
        expect(button).to_contain_text("6 · Low Fly")
        assert "rgb(255, 153, 0)" in button.evaluate("b => getComputedStyle(b).borderLeftColor")
        button.click()
        expect(page.locator("#mode")).to_have_attribute("data-mode", "low_fly", timeout=10000)
        assert server.state()["mode_source"] == "lock"
        browser.close()

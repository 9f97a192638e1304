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
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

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
        expect(page.locator("#instruction-current")).to_contain_text("keep to the left")
        page.click("#start")
        expect(page.locator("#mode")).to_have_attribute("data-mode", "left_hug", timeout=20000)
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "flying", timeout=10000)

        # the FPV image changes while flying
        shot1 = page.locator("#fpv").screenshot()
        time.sleep(1.0)
        shot2 = page.locator("#fpv").screenshot()
        assert shot1 != shot2

        page.click("#hold")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "holding", timeout=10000)
        expect(page.locator("#resume")).to_be_enabled()
        assert server.state()["flight_state"] == "holding"
        # a mode button locks that mode
        page.click('.mode-btn[data-mode="high_fly"]')
        expect(page.locator("#mode")).to_have_attribute("data-mode", "high_fly", timeout=10000)
        expect(page.locator('.mode-btn[data-mode="high_fly"]')).to_have_class("mode-btn active locked")
        time.sleep(1.5)
        page.screenshot(path=str(OUT / "console.png"), full_page=True)
        rows = page.locator("#decisions tbody tr")
        expect(rows.first).to_be_visible(timeout=5000)

        # the connection indicator says when the server is gone
        server.proc.terminate()
        expect(page.locator("#connection")).to_have_attribute("data-connected", "false", timeout=10000)
        expect(page.locator("#connection")).to_contain_text("server gone")
        browser.close()

"""The operator's affordances on the page, in a real headless Chromium against a live `vlmppi serve` (issue 14):
the event list records lock, untick and hold with who sent them; H holds (but is a letter in the instruction box);
Land and Reset ask first, and after Reset the page shows the server's menu again; a parameter changed in the
tuning drawer reaches /api/modes; a fault in the loop shows on the page and Reset recovers; #summary after the
goal; #rtf present; at 1024x700 the FPV, HOLD, Start and the instruction box are all on screen without scrolling;
the link-lost banner greys the live values. Screenshots at 1024x700 and 1440x900 go to test-output/."""

from __future__ import annotations

import math
import time

import httpx

from conftest import ROOT
from console_server import ConsoleServer
from test_console_browser import ARGS, CHROMIUM, OUT, pytestmark  # noqa: F401  (skips without chromium)

PLUGIN = str(ROOT / "tests" / "faulty_mode.py")
MUST_SEE = ("#fpv", "#hold", "#start", "#instruction")


def outside_viewport(page, selectors) -> list[str]:
    """The selectors whose element is not wholly inside the window (as laid out, without scrolling)."""
    return page.evaluate(
        """sels => sels.filter(sel => {
            const r = document.querySelector(sel).getBoundingClientRect();
            return !(r.width > 0 && r.height > 0 && r.left >= 0 && r.top >= 0 &&
                     r.right <= innerWidth && r.bottom <= innerHeight);
        })""",
        list(selectors),
    )


def page_scrolls(page) -> bool:
    return page.evaluate("document.documentElement.scrollHeight > innerHeight + 1")


def event_row(page, source: str, kind: str):
    return page.locator(f'#events li[data-source="{source}"][data-kind="{kind}"]')


def test_the_operator_console(tmp_path):
    from playwright.sync_api import expect, sync_playwright

    OUT.mkdir(exist_ok=True)
    env = {"VLMPPI_RECORD__DIR": str(tmp_path)}
    # half real time: the mission must still be flying after the clicks below (Chromium's software WebGL competes
    # for the two cores)
    args = ("--time-scale", "0.5", "--latency", "1.0", "--mode-plugin", PLUGIN)
    with ConsoleServer(*args, env=env, viser=True) as server, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1024, "height": 700})
        page.goto(server.url + "/")
        expect(page.locator("#connection")).to_have_attribute("data-connected", "true", timeout=20000)
        expect(page.locator(".mode-btn")).to_have_count(7)
        assert outside_viewport(page, MUST_SEE) == [] and not page_scrolls(page)
        expect(page.locator("#rtf")).to_be_visible()
        assert page.locator("#vehicle-panel").is_hidden()  # the sim has nothing to arm

        page.fill("#instruction", "keep to the left")
        page.press("#instruction", "Enter")
        expect(page.locator(".toast").first).to_contain_text("instruction")  # the ack, next to the box
        page.click("#start")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "flying", timeout=40000)
        expect(page.locator("#rtf")).to_contain_text("×", timeout=10000)
        assert page.locator("#rtf").get_attribute("data-level") in ("ok", "slow", "")
        # H in the instruction box is a letter; outside a text field it holds
        if server.state()["flight_state"] in ("flying", "waiting"):
            page.click("#instruction")
            page.keyboard.press("h")
            assert page.input_value("#instruction") == "h"
            page.fill("#instruction", "")
        page.click('.mode-btn[data-mode="high_fly"]')
        expect(event_row(page, "operator", "lock").first).to_contain_text("lock high_fly", timeout=10000)
        expect(event_row(page, "operator", "lock").first).to_contain_text("console @ 127.0.0.1")
        expect(event_row(page, "mode", "lock").first).to_contain_text("locked by the operator", timeout=10000)
        page.click('[data-enable="right_hug"]')
        expect(event_row(page, "operator", "patch_mode").first).to_contain_text("right_hug off the menu")
        expect(page.locator('[data-enable="right_hug"]')).not_to_be_checked()
        assert not next(m for m in httpx.get(server.url + "/api/modes").json() if m["key"] == "right_hug")["enabled"]
        time.sleep(2.0)
        assert outside_viewport(page, MUST_SEE) == [] and not page_scrolls(page)  # flying, with events listed
        page.screenshot(path=str(OUT / "console-1024x700.png"))

        page.evaluate("document.activeElement && document.activeElement.blur()")
        page.keyboard.press("h")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "holding", timeout=10000)
        expect(event_row(page, "operator", "hold").first).to_contain_text("hold", timeout=10000)
        assert server.state()["hold_reason"] == "operator hold"
        wide = browser.new_page(viewport={"width": 1440, "height": 900})
        wide.goto(server.url + "/")
        expect(wide.locator("#connection")).to_have_attribute("data-connected", "true", timeout=20000)
        time.sleep(6.0)  # the 3D view's scene arrives and renders (software WebGL here)
        assert outside_viewport(wide, MUST_SEE + ("#modes", "#events-pane")) == [] and not page_scrolls(wide)
        wide.screenshot(path=str(OUT / "console-1440x900.png"))
        wide.close()

        # Land and Reset ask first; Cancel changes nothing
        page.click("#land")
        expect(page.locator("#confirm")).to_be_visible()
        expect(page.locator("#confirm-text")).to_contain_text("Land here?")
        page.click("#confirm-no")
        expect(page.locator("#confirm")).to_be_hidden()
        page.click("#reset")
        expect(page.locator("#confirm-text")).to_contain_text("Reset to the start")
        page.keyboard.press("Escape")
        expect(page.locator("#confirm")).to_be_hidden()
        assert server.state()["flight_state"] == "holding"
        page.click("#reset")
        page.click("#confirm-yes")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "idle", timeout=15000)
        # the page shows the server's menu again: the unticked mode is back, the lock is gone
        expect(page.locator('[data-enable="right_hug"]')).to_be_checked(timeout=10000)
        expect(page.locator("#auto")).to_have_class("auto active")
        expect(event_row(page, "operator", "reset").first).to_be_visible()

        # a parameter changed in the drawer reaches the planner (/api/modes) and the event list
        page.click("#tune")
        page.click("#tune-high_fly")
        expect(page.locator("#param-high_fly-z_ref_m")).to_be_visible()
        assert page.locator("#param-high_fly-z_ref_m").get_attribute("max") == "10"  # the schema's range
        page.fill("#param-high_fly-z_ref_m", "2.05")
        page.fill("#param-high_fly-bias-2", "0.5")
        page.click("#tuning-apply")
        expect(event_row(page, "tuning", "params").first).to_contain_text("z_ref_m 2.35 → 2.05", timeout=10000)
        high = next(m for m in httpx.get(server.url + "/api/modes").json() if m["key"] == "high_fly")
        assert high["params"]["z_ref_m"] == 2.05 and high["params"]["bias"] == [0.0, 0.0, 0.5, 0.0]
        page.fill("#param-high_fly-z_ref_m", "11")  # past the schema's maximum: refused, says why, sends nothing
        page.click("#tuning-apply")
        expect(page.locator('.toast[data-kind="error"]').last).to_contain_text("outside")
        page.click("#tuning-close")
        expect(page.locator("#tuning")).to_be_hidden()

        # a fault in the loop: the page shows it, health is 503; Reset (asked first) recovers, Start flies again
        page.click("#start")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "flying", timeout=40000)
        r = httpx.patch(server.url + "/api/modes/faulty", json={"params": {"fail": True}}, timeout=30)
        assert r.status_code == 200
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "fault", timeout=20000)
        expect(page.locator("#fault-banner")).to_be_visible()
        expect(page.locator("#fault-banner")).to_contain_text("PluginBug")
        expect(event_row(page, "loop", "fault").first).to_be_visible()
        assert httpx.get(server.url + "/api/health").status_code == 503
        expect(page.locator("#summary")).to_contain_text("fault", timeout=10000)
        page.click("#reset")
        page.click("#confirm-yes")
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "idle", timeout=15000)
        expect(page.locator("#fault-banner")).to_be_hidden()
        assert httpx.get(server.url + "/api/health").status_code == 200

        # #summary after the goal: a short mission (the goal 1 m ahead of the start)
        s = server.state()
        start, goal = s["start"], s["goal"]
        dx, dy = goal[0] - start[0], goal[1] - start[1]
        n = math.hypot(dx, dy)
        near = [start[0] + dx / n, start[1] + dy / n, start[2]]
        r = httpx.post(server.url + "/api/mission/start", json={"goal": near}, timeout=30)
        assert r.status_code == 200, r.text
        expect(page.locator("#flight-state")).to_have_attribute("data-state", "goal", timeout=120000)
        summary = page.locator("#summary")
        expect(summary).to_be_visible(timeout=10000)
        expect(summary).to_have_attribute("data-outcome", "goal")
        for needle in ("Mission ended: goal", "time", "path", "min clearance", "modes flown"):
            expect(summary).to_contain_text(needle)
        assert server.state()["selector"]["status"] == "idle"  # nothing is asked once the mission ended
        page.screenshot(path=str(OUT / "console-summary-1024x700.png"))

        # the server goes away: a banner, and the live values greyed
        server.proc.terminate()
        expect(page.locator("#link-lost")).to_be_visible(timeout=15000)
        assert "stale" in page.evaluate("document.body.className")
        assert float(page.evaluate("getComputedStyle(document.querySelector('#hud')).opacity")) < 0.5
        browser.close()

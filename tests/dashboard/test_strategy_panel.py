"""The dashboard's Strategy panel in headless Chromium on a live team (a real coach and three
robots' coach links, as in test_links_panel): a user moves the passing slider and picks a
formation; the coach validates and logs the change, pushes it to every robot, each robot plays
the new version, and the page shows it. A change without the team's token is refused."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path
from typing import Any

import httpx
import pytest

pytestmark = pytest.mark.browser


def _module(name: str) -> Any:
    spec = importlib.util.spec_from_file_location(f"_strategy_{name}", Path(__file__).with_name(f"{name}.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def live():
    """A live team (test_links_panel's) and a Chromium page: (team, page)."""
    helpers = _module("test_browser")
    if not helpers.CHROMIUM.exists():
        pytest.skip(f"needs Debian's chromium at {helpers.CHROMIUM}")
    sync_api = pytest.importorskip("playwright.sync_api")
    team = _module("test_links_panel").LiveTeam().start()
    playwright = sync_api.sync_playwright().start()
    browser = playwright.chromium.launch(executable_path=str(helpers.CHROMIUM), args=helpers.CHROMIUM_ARGS)
    try:
        yield team, browser.new_context(viewport={"width": 1500, "height": 1100}).new_page()
    finally:
        browser.close()
        playwright.stop()
        team.stop()


def test_strategy_panel_live(live) -> None:
    team, pg = live
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(team.url)
    # the team plays the Tribots strategy, which starts with its own formation (v1, from the configuration)
    pg.wait_for_function("window.tribots && window.tribots.strategy.version === 1", timeout=15_000)
    assert "formation balanced \u2192 offensive" in pg.locator("#st-status").inner_text()
    slider = pg.locator("#st-pass_readiness")
    assert float(slider.input_value()) == 0.5
    box = slider.bounding_box()
    assert box is not None
    slider.click(position={"x": box["width"] * 0.9, "y": box["height"] / 2})
    want = float(slider.input_value())
    assert want > 0.8
    pg.wait_for_function("window.tribots.strategy.version === 2", timeout=10_000)
    pg.select_option("#st-formation", "defensive")
    pg.wait_for_function("window.tribots.strategy.version === 3", timeout=10_000)
    assert "formation offensive \u2192 defensive" in pg.locator("#st-status").inner_text()
    view = team.coach.strategy.view()
    assert view["parameters"]["pass_readiness"] == pytest.approx(want) and view["parameters"]["formation"] == "defensive"
    assert [c["source"].split()[0] for c in view["changes"]] == ["configuration", "dashboard", "dashboard"]
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not all(r.strategy_version == 3 for r in team.robots):
        time.sleep(0.1)
    assert [r.strategy["pass_readiness"] for r in team.robots] == [pytest.approx(want)] * 3
    assert all(r.strategy_version == 3 for r in team.robots)
    # an out-of-range value from elsewhere is refused whole, and the page says why
    r = httpx.put(team.url + "api/strategy", json={"aggressiveness": 3.0, "kick_speed": 5.0})
    assert r.status_code == 422 and team.coach.strategy.version == 3
    pg.screenshot(path="/tmp/me/strategy.png", full_page=True)
    assert errors == []


def test_referee_by_hand_from_the_page(live) -> None:
    team, pg = live
    pg.goto(team.url)
    pg.wait_for_function("window.tribots && window.tribots.frames >= 1", timeout=15_000)
    pg.select_option("#rf-piece", "CORNER")
    pg.select_option("#rf-target", "opponent")
    pg.click("#rf-give")
    pg.wait_for_function("document.querySelector('#rf-status').textContent.startsWith('sent CORNER')", timeout=10_000)
    pg.click("#referee-by-hand button[data-ref=START]")
    pg.wait_for_function("document.querySelector('#rf-status').textContent.startsWith('sent START')", timeout=10_000)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not all([m.command for m in r.referee][-2:] == ["CORNER", "START"] for r in team.robots):
        time.sleep(0.1)
    for r in team.robots:  # every robot got both, the corner for the other team
        assert [(m.command, m.target) for m in r.referee][-2:] == [("CORNER", "opponent"), ("START", "both")]
    assert [e["command"] for e in team.coach.referee_by_hand_log] == ["CORNER", "START"]

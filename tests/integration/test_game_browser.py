"""A user's view of a real game: `tribots game` in lock-step with its dashboards, the blue coach's
page opened in headless Debian Chromium, robots seen moving between two frames, and the Viser 3D
view of the same coach loaded."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run", "--disable-quic", "--enable-unsafe-swiftshader"]

pytestmark = [
    pytest.mark.integration,
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason=f"needs Debian's chromium at {CHROMIUM}"),
]


@pytest.fixture
def game(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "tribots.cli", "game", "--mode", "lockstep", "--duration", "600", "--team-size", "3",
         "--seed", "2", "--http-port", "0", "--run-dir", str(tmp_path / "run")],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        # The browser is what is under test; a lock-step game runs as fast as the CPU lets it and
        # does not care how fast that is. At the lowest priority it leaves Chromium (software WebGL)
        # the cores: in CI (stops 14 and 15) the Viser page's renderer, starved by the game, did not
        # answer Playwright within 30-60 s.
        preexec_fn=lambda: os.nice(19),
    )
    urls = {}
    deadline = time.monotonic() + 120
    lines = []
    while time.monotonic() < deadline and len(urls) < 2:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        m = re.search(r"(blue|yellow)\s+dashboard: (http://\S+)\s+3D view: (http://\S+)", line)
        if m:
            urls[m.group(1)] = (m.group(2), m.group(3))
    try:
        assert len(urls) == 2, "".join(lines)
        yield urls
    finally:
        proc.send_signal(signal.SIGINT)  # as a user's Ctrl-C
        try:
            rc = proc.wait(60)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise
        assert rc == 0, proc.stdout.read()
        # no orphans: nothing that the game started is still running
        import psutil

        config = str(tmp_path / "run" / "config.toml")
        left = [p.info for p in psutil.process_iter(["pid", "cmdline"]) if config in " ".join(p.info["cmdline"] or [])]
        assert left == []


def test_coach_page_shows_robots_moving_and_viser_loads(game):
    sync_api = pytest.importorskip("playwright.sync_api")
    page_url, viser_url = game["blue"]
    outside = []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 800})
            page.route("**/*", lambda route: (outside.append(route.request.url), route.abort())
                       if not route.request.url.startswith("http://127.0.0.1") else route.continue_())
            page.goto(page_url)
            # the game starts once every robot and coach is up: wait for robots on the page
            page.wait_for_function("() => window.tribots && window.tribots.last && window.tribots.last.robots.length === 3", timeout=90_000)
            page.wait_for_function("() => window.tribots.last.referee.last === 'START' || window.tribots.last.time > 5", timeout=90_000)
            first = page.evaluate("() => window.tribots.last.robots.map(r => [r.number, r.x, r.y])")
            frames = page.evaluate("() => window.tribots.frames")
            page.wait_for_function(f"() => window.tribots.frames > {frames} + 5", timeout=30_000)
            page.wait_for_timeout(1500)
            second = page.evaluate("() => window.tribots.last.robots.map(r => [r.number, r.x, r.y])")
            moved = [a for a, b in zip(sorted(first), sorted(second)) if abs(a[1] - b[1]) + abs(a[2] - b[2]) > 0.01]
            assert moved, (first, second)
            page.screenshot(path="/tmp/game-dashboard.png")
            viser = browser.new_page(viewport={"width": 800, "height": 500})
            viser.route("**/*", lambda route: (outside.append(route.request.url), route.abort())
                        if not route.request.url.startswith("http://127.0.0.1") else route.continue_())
            # the coach's Viser server streams the scene over a websocket: count what arrives
            received = []
            viser.on("websocket", lambda ws: ws.on("framereceived", lambda payload: received.append(len(payload))))
            viser.goto(viser_url)
            viser.wait_for_selector("canvas", timeout=60_000)
            box = viser.locator("canvas").first.bounding_box(timeout=90_000)
            assert box and box["width"] > 100 and box["height"] > 100, box
            assert viser.evaluate(
                "(() => { const c = document.querySelector('canvas');"
                " return !!(c && (c.getContext('webgl2') || c.getContext('webgl'))); })()"
            ), "the Viser canvas has no WebGL context"
            # the robots move, so the coach keeps sending updates while the page is open
            deadline = time.monotonic() + 60
            while len(received) < 20 and time.monotonic() < deadline:
                viser.wait_for_timeout(500)
            assert len(received) >= 20, received
            # No screenshot of the 3D view here: with a whole game on two cores, software WebGL
            # drew no frame within 60 s in CI (stop 14) and Playwright's screenshot waits for one.
            # tests/dashboard/test_browser.py checks the rendered pixels on a quiet page.
        finally:
            browser.close()
    assert outside == []

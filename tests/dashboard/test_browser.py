"""Browser tests of the dashboard page and the Viser 3D view, in headless Debian Chromium.

Servers bind 127.0.0.1 on ephemeral ports: the dashboard app runs in uvicorn on a background
thread, the Viser view in its own threads; every request the browser makes to another host is
recorded and aborted, so the pages are shown to work offline. Screenshots go to
/tmp/dashboard.png and /tmp/viser.png.
"""

from __future__ import annotations

import base64
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import pytest
import uvicorn

from dashboard.app import DashboardSource, create_app
from dashboard.viser_view import ViserView

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    # WebGL for the Viser client: software rendering, as there is no GPU
    "--enable-unsafe-swiftshader",
]
LOCAL_HOSTS = {"127.0.0.1", "localhost"}

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason=f"needs Debian's chromium at {CHROMIUM} (apt-get install chromium)"),
]

sync_api = pytest.importorskip("playwright.sync_api", reason="needs the playwright package")


class ServerThread:
    """uvicorn serving `app` on 127.0.0.1 from a background thread."""

    def __init__(self, app: Any, port: int = 0) -> None:
        config = uvicorn.Config(
            app, host="127.0.0.1", port=port, log_level="warning", lifespan="off", timeout_graceful_shutdown=2
        )
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, name="dashboard-uvicorn", daemon=True)
        self.port = 0

    def start(self) -> ServerThread:
        self.thread.start()
        deadline = time.monotonic() + 10.0
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("uvicorn did not start")
            time.sleep(0.02)
        self.port = self.server.servers[0].sockets[0].getsockname()[1]
        return self

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=10.0)
        assert not self.thread.is_alive(), "uvicorn did not stop"


@pytest.fixture
def dashboard_server(fake_source: DashboardSource) -> Iterator[ServerThread]:
    server = ServerThread(create_app(fake_source, viser_url=":1")).start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    playwright = sync_api.sync_playwright().start()
    try:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()
    finally:
        playwright.stop()


@pytest.fixture
def page(browser: Any) -> Iterator[tuple[Any, list[str]]]:
    """A page in a fresh context, with requests to other hosts aborted and listed."""
    context = browser.new_context(viewport={"width": 1400, "height": 800})
    foreign: list[str] = []

    def guard(route: Any) -> None:
        url = route.request.url
        parsed = urlparse(url)
        if parsed.scheme in ("data", "blob") or parsed.hostname in LOCAL_HOSTS:
            route.continue_()
        else:
            foreign.append(url)
            route.abort()

    context.route("**/*", guard)
    page = context.new_page()
    try:
        yield page, foreign
    finally:
        context.close()


def robot_position(page: Any, row_id: str) -> tuple[float, float]:
    row = page.locator(f"#{row_id}")
    return float(row.get_attribute("data-x")), float(row.get_attribute("data-y"))


CANVAS_STATS = """() => {
  const c = document.getElementById('field');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const s = {pixels: c.width * c.height, green: 0, white: 0, blue: 0, yellow: 0, orange: 0};
  for (let i = 0; i < d.length; i += 4) {
    const r = d[i], g = d[i + 1], b = d[i + 2];
    if (g > 100 && g < 140 && r < 60 && b < 70) s.green++;
    else if (r > 240 && g > 240 && b > 240) s.white++;
    else if (b > 200 && r < 90 && g > 100 && g < 150) s.blue++;
    else if (r > 230 && g > 190 && b < 60) s.yellow++;
    else if (r > 230 && g > 120 && g < 160 && b < 30) s.orange++;
  }
  return s;
}"""

IMAGE_STATS = """async (src) => {
  const img = new Image();
  img.src = src;
  await img.decode();
  const c = document.createElement('canvas');
  c.width = img.width; c.height = img.height;
  const ctx = c.getContext('2d');
  ctx.drawImage(img, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  const s = {pixels: c.width * c.height, green: 0, orange: 0, colours: 0};
  const seen = new Set();
  for (let i = 0; i < d.length; i += 16) {
    const r = d[i], g = d[i + 1], b = d[i + 2];
    if (g > r + 30 && g > b + 30) s.green++;
    if (r > 200 && g > 70 && g < 170 && b < 60) s.orange++;
    seen.add((r >> 4) << 8 | (g >> 4) << 4 | (b >> 4));
  }
  s.colours = seen.size;
  return s;
}"""


def test_dashboard_page_live(dashboard_server: ServerThread, page: tuple[Any, list[str]]) -> None:
    pg, foreign = page
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(dashboard_server.url)
    pg.wait_for_function("window.tribots && window.tribots.frames >= 2", timeout=10_000)

    first = robot_position(pg, "robot-blue-2")
    frames = pg.evaluate("window.tribots.frames")
    pg.wait_for_timeout(300)
    second = robot_position(pg, "robot-blue-2")
    assert first != second, "robot 2 did not move"
    assert pg.evaluate("window.tribots.frames") > frames
    last = pg.evaluate("window.tribots.last")
    assert last["team"] == "blue" and len(last["robots"]) == 5

    # tables and header
    assert pg.locator("#robot-rows tr").count() == 5
    assert pg.locator("#link-rows tr").count() == 10
    assert "attacker/approach_ball" in pg.locator("#robot-blue-4").inner_text()
    # how each robot's loop is scheduled: at real-time priority (RT) or not
    assert pg.locator("#robot-blue-4 td").nth(5).inner_text().endswith(" / 3 RT")
    assert "real-time priority 10" in pg.locator("#robot-blue-4 td").nth(5).get_attribute("title")
    assert pg.locator("#robot-blue-5 td").nth(5).inner_text().endswith(" / 4")
    assert pg.locator("#score-blue").inner_text() == "1"
    assert pg.locator("#referee-last").inner_text() == "START"
    assert pg.locator("#referee-phase").inner_text() == "first_half"
    assert pg.locator("#conn").inner_text() == "live"
    assert pg.locator("#viser-link").get_attribute("href") == "http://127.0.0.1:1"

    pg.screenshot(path="/tmp/dashboard.png")
    # the canvas shows carpet, lines, both teams and the ball
    stats = pg.evaluate(CANVAS_STATS)
    assert stats["green"] > 0.3 * stats["pixels"], stats
    for colour in ("white", "blue", "yellow", "orange"):
        assert stats[colour] > 30, (colour, stats)
    assert not errors, errors
    assert not foreign, f"the page tried to load from other hosts: {foreign}"


def test_dashboard_reconnects(fake_source: DashboardSource, page: tuple[Any, list[str]]) -> None:
    pg, foreign = page
    server = ServerThread(create_app(fake_source)).start()
    port = server.port
    try:
        pg.goto(server.url)
        pg.wait_for_function("window.tribots.frames >= 2", timeout=10_000)
    finally:
        server.stop()
    pg.wait_for_function("!window.tribots.connected", timeout=10_000)
    frames = pg.evaluate("window.tribots.frames")
    pg.wait_for_timeout(500)
    assert "reconnecting" in pg.locator("#conn").inner_text()
    server = ServerThread(create_app(fake_source), port=port).start()
    try:
        pg.wait_for_function(f"window.tribots.connected && window.tribots.frames > {frames + 1}", timeout=15_000)
    finally:
        server.stop()
    assert not foreign


def test_docs_page_renders_offline(dashboard_server: ServerThread, page: tuple[Any, list[str]]) -> None:
    pg, foreign = page
    pg.goto(dashboard_server.url + "docs")
    pg.get_by_text("/api/state", exact=True).first.wait_for(timeout=15_000)
    assert not foreign, f"/docs tried to load from other hosts: {foreign}"


def test_viser_view_loads(fake_source: DashboardSource, page: tuple[Any, list[str]]) -> None:
    pg, foreign = page
    view = ViserView(team="blue")
    try:
        port = view.start()
        assert port > 0 and view.url == f"http://127.0.0.1:{port}/"
        view.update(fake_source.snapshot())
        time.sleep(0.2)
        assert view.updates_applied == 0  # nobody watches yet: the snapshot waits

        pg.goto(view.url)
        pg.wait_for_selector("canvas", timeout=20_000)
        deadline = time.monotonic() + 10.0
        while view.updates_applied < 1 and time.monotonic() < deadline:  # the browser's client came
            time.sleep(0.02)
        assert view.updates_applied >= 1 and view.watched
        assert pg.evaluate(
            "(() => { const c = document.querySelector('canvas');"
            " return !!(c && (c.getContext('webgl2') || c.getContext('webgl'))); })()"
        ), "the Viser canvas has no WebGL context"
        # the client fades the scene in once it has it: poll until the carpet shows, while the
        # robots keep moving (software WebGL renders only a few frames a second)
        stats: dict[str, int] = {}
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            view.update(fake_source.snapshot())
            pg.wait_for_timeout(1000)
            png = pg.screenshot()
            stats = pg.evaluate(IMAGE_STATS, "data:image/png;base64," + base64.b64encode(png).decode())
            if stats["green"] > 0.05 * stats["pixels"] / 4 and stats["orange"] > 0:
                break
        Path("/tmp/viser.png").write_bytes(png)
        assert stats["green"] > 0.05 * stats["pixels"] / 4, stats  # the carpet
        assert stats["orange"] > 0, stats  # the ball
        assert stats["colours"] > 20, stats
        assert view.last_apply_ms > 0.0  # snapshots were applied (how fast is a benchmark's question, not a test's)
        assert not foreign, f"the Viser client tried to load from other hosts: {foreign}"
    finally:
        view.stop()

"""The dashboard's Links panel in headless Chromium, on a live team: a real coach and three
robots' real coach links (`CoachClient`) exchanging over loopback UDP in one event loop, which
also serves the coach's app (as `tribots coach` does). A user moves the loss slider of one
link and sees that link's loss figure (the share of the datagrams the impairment dropped) rise,
for the coach's own direction (down) and for one the robot applies (up, pushed to it); the
other links stay clean; "outage now" cuts a robot's link. The screenshot of the panel goes to
/tmp/h4/links.png."""

from __future__ import annotations

import asyncio
import importlib.util
import threading
from pathlib import Path
from typing import Any

import pytest
import uvicorn

from coach_server.server import CoachServer
from dashboard.app import create_app
from robot_agent.coach_link import CoachClient
from shared.clock import WallClock
from shared.config import TribotsConfig
from shared.messages import LoopStatsMsg, RobotStateMsg
from shared.transport import open_endpoint

SCREENSHOT = Path("/tmp/h4/links.png")

pytestmark = pytest.mark.browser


def _browser_helpers() -> Any:
    """The server helpers and Chromium settings of test_browser.py (a module, not a package)."""
    spec = importlib.util.spec_from_file_location("_dashboard_browser_links", Path(__file__).with_name("test_browser.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class LiveTeam:
    """A blue coach of three robots and the robots' side of their links, all in one event loop
    on a thread: each robot sends its state 20 times a second (with its link counters), the coach
    exchanges 10 times a second, both run their link timers; uvicorn serves the coach's app."""

    def __init__(self, size: int = 3) -> None:
        d = TribotsConfig().model_dump()
        d["game"]["team_size"] = size
        d["coach"]["exchange_hz"] = 10.0
        self.coach = CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)
        self.size = size
        self.robots: list[CoachClient] = []
        self.port = 0
        self._ready = threading.Event()
        self._stop = False
        self._error: BaseException | None = None
        self.thread = threading.Thread(target=lambda: asyncio.run(self._main()), name="live-team", daemon=True)

    async def _main(self) -> None:
        try:
            transport, addr = await open_endpoint(self.coach.link, "127.0.0.1", 0)
            robots = [CoachClient(n, addr, self.coach.tc.key, WallClock(), seed=n) for n in range(1, self.size + 1)]
            for r in robots:
                await r.start()
            self.robots = robots
            server = uvicorn.Server(uvicorn.Config(create_app(self.coach, title="tribots coach (blue)"), host="127.0.0.1",
                                                   port=0, log_level="warning", lifespan="off"))
            server.install_signal_handlers = lambda: None  # type: ignore[method-assign]
            serving = asyncio.create_task(server.serve())
            while not server.started:
                await asyncio.sleep(0.02)
            self.port = server.servers[0].sockets[0].getsockname()[1]
            self._ready.set()
            loop = asyncio.get_running_loop()
            next_state = next_exchange = loop.time()
            t = 0.0
            while not self._stop:
                now = loop.time()
                if now >= next_state:
                    next_state += 0.05
                    t += 0.05
                    for r in robots:
                        r.poll()
                        stats = LoopStatsMsg(cycles=int(t * 30), deadline_misses=0, compute_ms_p50=2.0, compute_ms_p99=4.0,
                                             **r.link_counts())
                        r.send_state(RobotStateMsg(number=r.number, time=t, x=-6.0 + 3 * r.number, y=0.5 * r.number, phi=0.0,
                                                   pose_quality=0.9, stats=stats, strategy_version=r.strategy_version))
                if now >= next_exchange:
                    next_exchange += 0.1
                    self.coach.exchange()
                else:
                    self.coach._take_messages()
                for r in robots:
                    r.tick()
                self.coach.link.tick()
                await asyncio.sleep(0.005)
            server.should_exit = True
            await asyncio.wait_for(serving, 5.0)
            for r in robots:
                r.close()
            transport.close()
        except BaseException as e:  # pragma: no cover - reported by start()/stop()
            self._error = e
            self._ready.set()
            raise

    def start(self) -> LiveTeam:
        self.thread.start()
        assert self._ready.wait(15.0), "the live team did not start"
        if self._error is not None:
            raise self._error
        return self

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    def stop(self) -> None:
        self._stop = True
        self.thread.join(10.0)
        assert not self.thread.is_alive(), "the live team did not stop"


def share(pg: Any, row: str) -> float:
    v = pg.evaluate(f"window.tribots.links.share[{row!r}]")
    return -1.0 if v is None else float(v)


def test_links_panel_live() -> None:
    helpers = _browser_helpers()
    if not helpers.CHROMIUM.exists():
        pytest.skip(f"needs Debian's chromium at {helpers.CHROMIUM}")
    sync_api = pytest.importorskip("playwright.sync_api")
    team = LiveTeam().start()
    playwright = sync_api.sync_playwright().start()
    browser = playwright.chromium.launch(executable_path=str(helpers.CHROMIUM), args=helpers.CHROMIUM_ARGS)
    try:
        context = browser.new_context(viewport={"width": 1500, "height": 1000})
        foreign: list[str] = []

        def guard(route: Any) -> None:
            host = route.request.url.split("/")[2].split(":")[0] if "://" in route.request.url else ""
            if host in helpers.LOCAL_HOSTS or route.request.url.startswith(("data:", "blob:")):
                route.continue_()
            else:
                foreign.append(route.request.url)
                route.abort()

        context.route("**/*", guard)
        pg = context.new_page()
        errors: list[str] = []
        pg.on("pageerror", lambda exc: errors.append(str(exc)))
        pg.goto(team.url)
        pg.wait_for_function("window.tribots && window.tribots.frames >= 2", timeout=15_000)
        assert pg.locator("#link-rows tr").count() == 6
        assert pg.locator("#lc-outage-buttons button").count() == 3
        # a clean network first: every link carries, nothing dropped
        pg.wait_for_function("Object.keys(window.tribots.links.share).length === 6 && "
                             "Object.values(window.tribots.links.share).every(s => s === 0)", timeout=15_000)

        # robot 1, coach -> robot: the user drags the loss slider to about 70 %
        pg.select_option("#lc-robot", "1")
        pg.select_option("#lc-direction", "down")
        slider = pg.locator("#lc-loss")
        box = slider.bounding_box()
        assert box is not None
        slider.click(position={"x": box["width"] * 0.7, "y": box["height"] / 2})
        value = float(slider.input_value())
        assert 0.55 < value < 0.85, value
        pg.wait_for_function("window.tribots.links.status.startsWith('robot 1, down')", timeout=5_000)
        assert team.coach.link.peers[1].impairment.config.loss == pytest.approx(value)
        pg.wait_for_function("(window.tribots.links.share['link-1-coach_to_robot'] || 0) > 0.4", timeout=15_000)
        assert int(pg.locator("#link-1-coach_to_robot td").nth(4).inner_text()) > 0
        assert "loss" in pg.locator("#link-1-coach_to_robot td.impairment").inner_text()
        assert share(pg, "link-2-coach_to_robot") == 0.0 and share(pg, "link-1-robot_to_coach") == 0.0

        # robot 2, robot -> coach: applied in the robot, which the coach tells
        pg.select_option("#lc-robot", "2")
        pg.select_option("#lc-direction", "up")
        assert float(slider.input_value()) == 0.0  # the form shows the chosen link's impairment
        slider.click(position={"x": box["width"] * 0.5, "y": box["height"] / 2})
        pg.wait_for_function("window.tribots.links.status.startsWith('robot 2, up')", timeout=5_000)
        pg.wait_for_function("(window.tribots.links.share['link-2-robot_to_coach'] || 0) > 0.25", timeout=20_000)
        pg.wait_for_function("!document.querySelector('#link-2-robot_to_coach td.impairment').classList.contains('pending')",
                             timeout=10_000)
        assert share(pg, "link-3-robot_to_coach") == 0.0

        # a refused value says which field and why
        pg.locator("#lc-more summary").click()
        pg.fill("#lc-duplicate", "2")
        pg.locator("#lc-duplicate").dispatch_event("change")
        pg.wait_for_function("window.tribots.links.status.includes('duplicate')", timeout=5_000)
        assert "less than or equal to 1" in pg.locator("#lc-status").inner_text()
        assert team.coach.link_control.up[2].duplicate == 0.0
        pg.fill("#lc-duplicate", "0")

        # outage now: robot 3's link is cut in both directions
        pg.click("#lc-outage-3")
        pg.wait_for_function("document.querySelector('#link-3-coach_to_robot td.impairment').textContent.startsWith('OUTAGE')",
                             timeout=5_000)
        pg.wait_for_function("(window.tribots.links.share['link-3-coach_to_robot'] || 0) > 0.3", timeout=10_000)
        pg.wait_for_timeout(400)
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        pg.locator("#links-panel").screenshot(path=str(SCREENSHOT))
        pg.screenshot(path=str(SCREENSHOT.with_name("links-page.png")))
        kinds = [(c.kind, c.robot, c.direction) for c in team.coach.link_changes()]
        assert kinds == [("impairment", 1, "down"), ("impairment", 2, "up"), ("outage", 3, "both")]
        assert all(c.source.startswith("dashboard ") for c in team.coach.link_changes())
        assert not errors, errors
        assert not foreign, foreign
    finally:
        browser.close()
        playwright.stop()
        team.stop()

"""The dashboard's behaviour-tree panel (paper 5.1.5, Figure 10), in headless Chromium: a real
coach, fed by two robots running the Figure 9 attacker through the situations of Figure 10 (one
cycle per snapshot), shows the selected robot's tree with the active path highlighted and the
options that just gained and lost control marked; tabs switch between robots. The screenshot
goes to /tmp/h3/tree.png."""

from __future__ import annotations

import importlib.util
import threading
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from coach_server.server import CoachServer
from dashboard.app import create_app
from dashboard.models import BehaviorTreeView, TeamSnapshot
from robot_agent.behavior.examples.attacker import figure10_course, make_attacker_strategy
from robot_agent.behavior.framework import BehaviorTree
from robot_agent.coach_link import TreeReporter
from shared.config import TribotsConfig
from shared.messages import RobotStateMsg, dump
from shared.transport import Message

SCREENSHOT = Path("/tmp/h3/tree.png")
CALLS_PER_SITUATION = 8


def _browser_helpers() -> Any:
    """The servers, browser and page fixtures of test_browser.py (a module, not a package)."""
    spec = importlib.util.spec_from_file_location("_dashboard_browser", Path(__file__).with_name("test_browser.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class TreeTeam:
    """A blue coach of five robots. Robots 2 and 4 run the Figure 9 attacker, one cycle for each
    snapshot the dashboard takes, through the situations of Figure 10 over and over (robot 4 a
    few situations behind); robots 1, 3 and 5 play without a tree."""

    def __init__(self) -> None:
        d = TribotsConfig().model_dump()
        d["game"]["team_size"] = 5
        self.coach = CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)
        self.course = [s for _, s in figure10_course()]
        self.trees = {2: BehaviorTree(make_attacker_strategy()), 4: BehaviorTree(make_attacker_strategy())}
        self.reporters = {n: TreeReporter() for n in self.trees}
        self.calls = 0
        self._lock = threading.Lock()
        for n, tree in self.trees.items():
            self.reporters[n].attach(tree)
            for part in self.reporters[n].structure.parts():  # type: ignore[union-attr]
                self._feed(n, "behavior_tree", dump(part))

    def _feed(self, n: int, typ: str, payload: dict) -> None:
        self.coach.link.inbox.append(Message(n, typ, payload, False, 0.0))

    def _advance(self) -> None:
        self.calls += 1
        for n in range(1, 6):
            tree = self.trees.get(n)
            activity, behavior = None, "simple/keep_position"
            if tree is not None:
                shift = 0 if n == 2 else 3
                k = (self.calls // CALLS_PER_SITUATION + shift) % len(self.course)
                tree.step(self.course[k])
                activity = self.reporters[n].take_activity()
                behavior = "/".join(tree.last_record.intentions)  # type: ignore[union-attr]
            state = RobotStateMsg(number=n, time=self.calls / 15, x=-6.0 + 2 * n, y=(-1) ** n * 1.5, phi=0.0,
                                  pose_quality=0.9, behavior=behavior, tree=activity)
            self._feed(n, "robot_state", dump(state))
        self.coach.exchange()

    def snapshot(self) -> TeamSnapshot:
        with self._lock:
            self._advance()
            return self.coach.snapshot()

    def behavior_tree(self, number: int) -> BehaviorTreeView:
        with self._lock:
            return self.coach.behavior_tree(number)


def test_api_of_the_tree_team() -> None:
    team = TreeTeam()
    with TestClient(create_app(team)) as client:
        snap = TeamSnapshot.model_validate(client.get("/api/state").json())
        trees = {r.number: r.tree for r in snap.robots}
        assert trees[1] is None and trees[2] is not None and trees[2].known
        view = BehaviorTreeView.model_validate(client.get("/api/robots/2/behavior").json())
        assert len(view.nodes) == 7 and view.intentions == ["AttackerStrategy", "Patrol"]
        assert client.get("/api/robots/1/behavior").status_code == 404


def test_source_without_trees_answers_404(fake_source: Any) -> None:
    with TestClient(create_app(fake_source)) as client:
        r = client.get("/api/robots/2/behavior")
        assert r.status_code == 404 and "no behaviour trees" in r.json()["detail"]


ACTIVE_BACKGROUND = "rgb(46, 139, 69)"  # .bt-active in style.css
GAINED_BACKGROUND = "rgb(182, 242, 196)"  # .bt-gained: light green
LOST_BACKGROUND = "rgb(127, 29, 29)"  # .bt-lost: dark red
WHITE = "rgb(255, 255, 255)"


@pytest.mark.browser
def test_tree_panel_live() -> None:
    helpers = _browser_helpers()
    if not helpers.CHROMIUM.exists():
        pytest.skip(f"needs Debian's chromium at {helpers.CHROMIUM}")
    sync_api = pytest.importorskip("playwright.sync_api")
    team = TreeTeam()
    server = helpers.ServerThread(create_app(team)).start()
    playwright = sync_api.sync_playwright().start()
    browser = playwright.chromium.launch(executable_path=str(helpers.CHROMIUM), args=helpers.CHROMIUM_ARGS)
    try:
        context = browser.new_context(viewport={"width": 1500, "height": 950})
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
        pg.goto(server.url)
        pg.wait_for_function("window.tribots && window.tribots.tree && window.tribots.tree.nodes === 7", timeout=15_000)
        assert pg.evaluate("window.tribots.tree.robot") == 2  # the first robot with a tree
        assert pg.locator("#bt-tree .bt-node").count() == 7
        assert pg.locator("#bt-tab-1").is_disabled() and pg.locator("#bt-tab-2").is_enabled()

        # the active path is highlighted: the root and one option below it
        pg.wait_for_function("window.tribots.tree.active.length >= 2", timeout=10_000)
        root = pg.locator("#bt-node-0")
        assert "bt-active" in (root.get_attribute("class") or "")
        # one look at the page (it changes between two): classes, marks and colours agree
        nodes = pg.evaluate("""() => Array.from(document.querySelectorAll('#bt-tree .bt-node')).map(e =>
            [e.className, e.firstChild.textContent, getComputedStyle(e).backgroundColor])""")
        expected = {"bt-node": ("\u00a0", WHITE), "bt-node bt-active": ("*", ACTIVE_BACKGROUND),
                    "bt-node bt-active bt-gained": ("+", GAINED_BACKGROUND), "bt-node bt-lost": ("\u2212", LOST_BACKGROUND)}
        for cls, mark, colour in nodes:
            assert (mark, colour) == expected[cls], (cls, mark, colour)
        assert sum("bt-active" in cls for cls, _, _ in nodes) >= 2

        # the course reaches (d): Kick just activated (light green), TurnToMiddle just deactivated (dark red)
        pg.wait_for_function("window.tribots.tree.robot === 2 && window.tribots.tree.gained.includes('Kick')"
                             " && window.tribots.tree.lost.includes('TurnToMiddle')", timeout=20_000)
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        pg.screenshot(path=str(SCREENSHOT))
        kick = pg.locator("#bt-node-4")
        turn = pg.locator("#bt-node-3")
        style = "e => [getComputedStyle(e).backgroundColor, e.className, e.firstChild.textContent]"
        k_colour, k_class, k_mark = kick.evaluate(style)
        t_colour, t_class, t_mark = turn.evaluate(style)
        if "bt-gained" in k_class:  # the marks fade after a second: the screenshot's moment is the proof
            assert k_colour == GAINED_BACKGROUND and k_mark == "+"
        if "bt-lost" in t_class:
            assert t_colour == LOST_BACKGROUND and t_mark == "\u2212"
        assert pg.locator("#bt-node-5").evaluate("e => getComputedStyle(e).backgroundColor") in (WHITE, GAINED_BACKGROUND,
                                                                                                 ACTIVE_BACKGROUND, LOST_BACKGROUND)
        assert "just activated" in pg.locator("#bt-legend").inner_text()

        # compact mode (off for a tree this small): WingAttack folds while it is not in play
        assert not pg.locator("#bt-compact").is_checked() and pg.evaluate("window.tribots.tree.folded") == 0
        pg.check("#bt-compact")
        pg.wait_for_function("window.tribots.tree.folded === 1", timeout=20_000)
        assert pg.locator("#bt-tree li.bt-folded > .bt-node").inner_text().strip().startswith("WingAttack")
        assert not pg.locator("#bt-node-2").is_visible()  # DribbleAlongTouchLine, inside the fold
        pg.uncheck("#bt-compact")
        pg.wait_for_function("window.tribots.tree.folded === 0", timeout=5_000)

        # another robot: a tab, or a click on its row
        pg.click("#bt-tab-4")
        pg.wait_for_function("window.tribots.tree.robot === 4 && window.tribots.tree.nodes === 7", timeout=5_000)
        assert "selected" in (pg.locator("#bt-tab-4").get_attribute("class") or "")
        pg.click("#robot-blue-2")
        pg.wait_for_function("window.tribots.tree.robot === 2", timeout=5_000)
        # it goes on living: the path changes with the course
        seen = set()
        for _ in range(30):
            seen.add(tuple(pg.evaluate("window.tribots.tree.active")))
            if len(seen) >= 3:
                break
            pg.wait_for_timeout(200)
        assert len(seen) >= 3, seen
        assert not errors, errors
        assert not foreign, foreign
    finally:
        browser.close()
        playwright.stop()
        server.stop()

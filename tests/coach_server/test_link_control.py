"""Live control of the links' impairment through the coach's REST API (issue 5, "Impairment,
live"): reading every link with its health, changing one direction of one link or all links at
once, outages, refusals (422 with the field and the reason, 404 for a robot not in the team,
nothing changed), the log of changes, the write hook; and end to end over loopback UDP, a changed
up impairment taking effect in the robot's own link."""

from __future__ import annotations

import asyncio

import httpx
import pytest
from fastapi import HTTPException, Request
from fastapi.testclient import TestClient

from coach_server import link_control
from coach_server.server import CoachServer
from dashboard.app import create_app
from robot_agent.coach_link import CoachClient
from shared.clock import WallClock
from shared.config import TribotsConfig
from shared.impairment import ImpairmentConfig
from shared.messages import LinkImpairmentMsg, LoopStatsMsg, RobotStateMsg, dump, parse
from shared.transport import Message, open_endpoint


def coach(team_size: int = 3, **impairment_links: dict) -> CoachServer:
    d = TribotsConfig().model_dump()
    d["game"]["team_size"] = team_size
    d["impairment_links"] = {k.replace("_", "."): v for k, v in impairment_links.items()}
    return CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)


@pytest.fixture
def team() -> CoachServer:
    return coach(blue_2_up={"loss": 0.1})


@pytest.fixture
def client(team: CoachServer) -> TestClient:
    return TestClient(create_app(team))


def pushes(c: CoachServer, n: int) -> list[LinkImpairmentMsg]:
    return [parse(p.type, p.payload) for p in c.link.peers[n].unacked.values() if p.type == "link_impairment"]  # type: ignore[misc]


def report_version(c: CoachServer, n: int, version: int) -> None:
    """Robot n's state arrives, saying which up impairment it applies."""
    stats = LoopStatsMsg(cycles=1, deadline_misses=0, compute_ms_p50=1.0, compute_ms_p99=2.0, up_impairment_version=version)
    state = RobotStateMsg(number=n, time=1.0, x=0.0, y=0.0, phi=0.0, pose_quality=0.9, stats=stats)
    c.link.inbox.append(Message(n, "robot_state", dump(state), False, 0.0))
    c._take_messages()


# -- reading -------------------------------------------------------------------------------------------


def test_links_list_every_direction_with_health_and_impairment(client: TestClient) -> None:
    links = client.get("/api/links").json()
    assert {(x["robot"], x["direction"]) for x in links} == {(n, d) for n in (1, 2, 3) for d in ("robot_to_coach", "coach_to_robot")}
    for x in links:
        for key in ("sent", "delivered", "dropped_by_impairment", "rejected", "retransmitted", "rate_limited",
                    "latency_ms_p50", "latency_ms_p99", "state_age_s", "impairment", "impairment_applied"):
            assert key in x
    up2 = next(x for x in links if x["robot"] == 2 and x["direction"] == "robot_to_coach")
    assert up2["impairment"]["loss"] == 0.1  # from [impairment_links] "blue.2.up"


def test_get_one_link(client: TestClient) -> None:
    r = client.get("/api/links/2/up/impairment")
    assert r.status_code == 200
    v = r.json()
    assert v["robot"] == 2 and v["direction"] == "up" and v["impairment"]["loss"] == 0.1
    assert v["version"] == 0 and v["applied"]
    assert client.get("/api/links/2/down/impairment").json()["impairment"]["loss"] == 0.0


# -- changing ------------------------------------------------------------------------------------------


def test_put_down_is_in_force_at_once(team: CoachServer, client: TestClient) -> None:
    body = {"loss": 0.25, "delay_ms": 80.0, "jitter_ms": 10.0, "jitter_distribution": "exponential"}
    r = client.put("/api/links/3/down/impairment", json=body)
    assert r.status_code == 200, r.text
    assert r.json()["applied"] and r.json()["version"] == 1
    cfg = team.link.peers[3].impairment.config
    assert (cfg.loss, cfg.delay_ms, cfg.jitter_distribution) == (0.25, 80.0, "exponential")
    assert team.link.peers[1].impairment.config.loss == 0.0  # the others untouched


def test_put_up_is_pushed_and_applied_once_the_robot_reports_it(team: CoachServer, client: TestClient) -> None:
    r = client.put("/api/links/1/up/impairment", json={"loss": 0.4, "reorder": 0.1})
    assert r.status_code == 200
    v = r.json()
    assert v["version"] == 1 and not v["applied"] and v["applied_version"] == 0
    [msg] = pushes(team, 1)
    assert msg.version == 1 and msg.impairment.loss == 0.4 and msg.impairment.reorder == 0.1 and msg.cut_start is None
    report_version(team, 1, 1)
    assert client.get("/api/links/1/up/impairment").json()["applied"]
    up1 = next(x for x in client.get("/api/links").json() if x["robot"] == 1 and x["direction"] == "robot_to_coach")
    assert up1["impairment"]["loss"] == 0.4 and up1["impairment_applied"] and up1["state_age_s"] is not None


def test_a_robot_reporting_another_version_gets_it_again(team: CoachServer, monkeypatch: pytest.MonkeyPatch) -> None:
    team.set_link_impairment(2, "up", ImpairmentConfig(loss=0.3), "test")
    team.link.peers[2].unacked.clear()  # acknowledged...
    report_version(team, 2, 0)  # ...but the robot restarted and plays its configuration again
    monkeypatch.setattr(link_control, "REPUSH_S", 0.0)
    team.link_control.maintain()
    [msg] = pushes(team, 2)
    assert msg.version == 1 and msg.impairment.loss == 0.3
    team.link_control.maintain()
    assert len(pushes(team, 2)) == 1  # not while one is on its way


def test_team_wide_put(team: CoachServer, client: TestClient) -> None:
    r = client.put("/api/links/impairment", json={"delay_ms": 300.0, "jitter_ms": 75.0})
    assert r.status_code == 200
    assert {(v["robot"], v["direction"]) for v in r.json()} == {(n, d) for n in (1, 2, 3) for d in ("up", "down")}
    for n in (1, 2, 3):
        assert team.link.peers[n].impairment.config.delay_ms == 300.0
        assert team.link_control.up[n].delay_ms == 300.0 and team.link_control.up[n].loss == 0.0  # replaced whole
        assert pushes(team, n)[-1].impairment.jitter_ms == 75.0
    r = client.put("/api/links/impairment?direction=down", json={"loss": 0.5})
    assert [v["direction"] for v in r.json()] == ["down"] * 3
    assert team.link_control.up[1].delay_ms == 300.0 and team.link.peers[1].impairment.config.loss == 0.5
    assert len(team.link_changes()) == 2  # one entry a call


def test_outage_now(team: CoachServer, client: TestClient) -> None:
    r = client.post("/api/links/2/outage", json={"seconds": 5.0})
    assert r.status_code == 200, r.text
    views = {v["direction"]: v for v in r.json()}
    assert set(views) == {"up", "down"}
    assert views["down"]["outage_remaining_s"] == pytest.approx(5.0, abs=0.1)
    assert views["up"]["outage_remaining_s"] == pytest.approx(5.0, abs=0.1)
    imp = team.link.peers[2].impairment
    assert imp.in_outage(team.link.link_time()) and imp.submit(team.link.link_time(), b"x") == []
    [msg] = pushes(team, 2)
    assert msg.cut_s == 5.0 and msg.cut_start == pytest.approx(team.link.shared_time(), abs=0.5)
    r = client.post("/api/links/3/outage", json={"seconds": 2.0, "direction": "up"})
    assert [v["direction"] for v in r.json()] == ["up"]
    assert not team.link.peers[3].impairment.in_outage(team.link.link_time())


# -- refusals ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "body, field",
    [
        ({"loss": 1.5}, "loss"),
        ({"loss": "a lot"}, "loss"),
        ({"jitter_distribution": "pareto"}, "jitter_distribution"),
        ({"delay_ms": -5.0}, "delay_ms"),
        ({"rate_pps": 0.0}, "rate_pps"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_impairment_is_422_naming_the_field_and_changes_nothing(team: CoachServer, client: TestClient, body: dict, field: str) -> None:
    for url in ("/api/links/1/down/impairment", "/api/links/1/up/impairment", "/api/links/impairment"):
        r = client.put(url, json={"delay_ms": 50.0, **body})
        assert r.status_code == 422, r.text
        [err] = r.json()["detail"]
        assert err["loc"][-1] == field and err["msg"]
    assert team.link.peers[1].impairment.config == ImpairmentConfig()
    assert team.link_control.up[1] == ImpairmentConfig() and not pushes(team, 1)
    assert team.link_changes() == []


def test_bad_direction_and_outage_bodies_are_422(client: TestClient) -> None:
    r = client.get("/api/links/1/sideways/impairment")
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["path", "direction"]
    assert client.put("/api/links/impairment?direction=left", json={}).status_code == 422
    for body, field in (({"seconds": 0.0}, "seconds"), ({"seconds": 5.0, "direction": "sideways"}, "direction"),
                        ({"seconds": "5"}, "seconds"), ({}, "seconds")):
        r = client.post("/api/links/1/outage", json=body)
        assert r.status_code == 422 and r.json()["detail"][0]["loc"][-1] == field, r.text


def test_unknown_robot_is_404_and_changes_nothing(team: CoachServer, client: TestClient) -> None:
    assert client.get("/api/links/9/up/impairment").status_code == 404
    r = client.put("/api/links/9/down/impairment", json={"loss": 0.5})
    assert r.status_code == 404 and "robot 9" in r.json()["detail"]
    assert client.post("/api/links/0/outage", json={"seconds": 1.0}).status_code == 404
    assert team.link_changes() == []


def test_changes_are_logged_with_time_and_source(team: CoachServer, client: TestClient) -> None:
    client.put("/api/links/1/down/impairment", json={"loss": 0.2}, headers={"X-Tribots-Source": "dashboard"})
    client.post("/api/links/2/outage", json={"seconds": 3.0, "direction": "down"})
    log = client.get("/api/links/changes").json()
    assert [(c["kind"], c["robot"], c["direction"]) for c in log] == [("impairment", 1, "down"), ("outage", 2, "down")]
    assert log[0]["source"].startswith("dashboard ") and log[1]["source"].startswith("rest ")
    assert log[0]["impairment"]["loss"] == 0.2 and log[1]["seconds"] == 3.0
    assert log[0]["time"] <= log[1]["time"]
    summary = team.summary()
    assert [c["kind"] for c in summary["link_changes"]] == ["impairment", "outage"]
    assert summary["robots"][1]["down"]["impairment"]["loss"] == 0.2


def test_the_write_hook_guards_changes(team: CoachServer) -> None:
    def refuse(request: Request) -> None:
        if request.headers.get("authorization") != "Bearer s3cret":
            raise HTTPException(status_code=401, detail="a bearer token is needed")

    client = TestClient(create_app(team, authorize_write=refuse))
    assert client.put("/api/links/1/down/impairment", json={"loss": 0.5}).status_code == 401
    assert client.post("/api/links/1/outage", json={"seconds": 1.0}).status_code == 401
    assert client.get("/api/links").status_code == 200  # reads stay open
    assert team.link_changes() == []
    ok = client.put("/api/links/1/down/impairment", json={"loss": 0.5}, headers={"authorization": "Bearer s3cret"})
    assert ok.status_code == 200


# -- end to end: the robot applies what the coach is told --------------------------------------------


async def test_a_changed_up_impairment_takes_effect_in_the_robots_link() -> None:
    """A coach and a robot's real `CoachClient` over loopback UDP; PUT through the REST app (in
    this event loop); the robot's own link to the coach drops its share, the coach sees it
    applied, and an outage of the up direction silences the robot."""
    team = coach(team_size=1)
    transport, addr = await open_endpoint(team.link, "127.0.0.1", 0)
    robot = CoachClient(1, addr, team.tc.key, WallClock(), seed=5)
    await robot.start()
    api = httpx.AsyncClient(transport=httpx.ASGITransport(app=create_app(team)), base_url="http://coach")

    async def play(seconds: float) -> None:
        """The robot sends a state every 10 ms, both sides run their timers, for `seconds` (wall)."""
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        while loop.time() < end:
            stats = LoopStatsMsg(cycles=1, deadline_misses=0, compute_ms_p50=1.0, compute_ms_p99=1.0, **robot.link_counts())
            robot.send_state(RobotStateMsg(number=1, time=0.0, x=0.0, y=0.0, phi=0.0, pose_quality=1.0, stats=stats))
            robot.poll()
            robot.tick()
            team.exchange()
            team.link.tick()
            await asyncio.sleep(0.01)

    try:
        await play(0.5)
        up = robot.link.peers[0].counters
        assert team.robots[1].state is not None and up.dropped_by_impairment == 0
        r = await api.put("/api/links/1/up/impairment", json={"loss": 0.5})
        assert r.status_code == 200 and not r.json()["applied"]
        await play(0.3)
        assert robot.impairment_version == 1 and robot.link.peers[0].impairment.config.loss == 0.5
        sent0, dropped0 = up.sent, up.dropped_by_impairment
        await play(1.5)
        share = (up.dropped_by_impairment - dropped0) / (up.sent - sent0)
        assert 0.35 < share < 0.65, share
        assert (await api.get("/api/links/1/up/impairment")).json()["applied"]
        links = {x["direction"]: x for x in (await api.get("/api/links")).json()}
        assert links["robot_to_coach"]["dropped_by_impairment"] > 0  # the robot's count, as the coach shows it
        assert links["robot_to_coach"]["latency_ms_p50"] is not None and links["robot_to_coach"]["latency_ms_p50"] < 50.0
        assert links["coach_to_robot"]["dropped_by_impairment"] == 0

        r = await api.post("/api/links/1/outage", json={"seconds": 1.0, "direction": "up"})
        assert r.status_code == 200
        await play(0.15)
        delivered = team.link.peers[1].counters.delivered
        await play(0.4)
        assert team.link.peers[1].counters.delivered == delivered  # silent
        assert robot.link.peers[0].impairment.stats.outage_dropped > 10
        await play(0.8)
        assert team.link.peers[1].counters.delivered > delivered  # and back
    finally:
        await api.aclose()
        robot.close()
        transport.close()

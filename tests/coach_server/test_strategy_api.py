"""Strategy parameters through the coach's REST API: read, changed live, validated whole (422
naming the field, nothing half-applied), logged, pushed reliably to every robot and again to a
robot that reports another version; the formation changes the coach's roles."""

from fastapi.testclient import TestClient

from coach_server.server import CoachServer
from dashboard.app import create_app
from shared.config import TribotsConfig
from shared.messages import RobotStateMsg, dump, parse
from shared.transport import Message


def config():
    """A configuration whose teams play the simple play: a behaviour without parameters of its
    own (`shared.strategy.BEHAVIOR_STRATEGY`), so that a coach starts with the defaults."""
    d = TribotsConfig().model_dump()
    d["robot"]["behavior"] = "simple_play"
    return d


def coach(team_size=5):
    d = config()
    d["game"]["team_size"] = team_size
    return CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)


def heard(c, n, x, version=0):
    msg = RobotStateMsg(number=n, time=1.0, x=x, y=0.0, phi=0.0, pose_quality=0.9, strategy_version=version)
    c.link.inbox.append(Message(n, "robot_state", dump(msg), False, 0.0))


def pushed(c, n):
    return [parse("strategy", p.payload) for p in c.link.peers[n].unacked.values() if p.type == "strategy"]


def test_read_change_and_log():
    c = coach()
    api = TestClient(create_app(c))
    got = api.get("/api/strategy").json()
    assert got["version"] == 0 and got["parameters"]["pass_readiness"] == 0.5 and got["changes"] == []
    r = api.put("/api/strategy", json={"pass_readiness": 0.9, "formation": "offensive"}, headers={"X-Tribots-Source": "test"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["version"] == 1 and body["parameters"]["pass_readiness"] == 0.9 and body["parameters"]["aggressiveness"] == 1.0
    (change,) = body["changes"]
    assert change["source"].startswith("test") and change["changes"] == {"pass_readiness": [0.5, 0.9], "formation": ["balanced", "offensive"]}
    assert c.summary()["strategy"]["version"] == 1


def test_bad_values_are_refused_whole_with_the_field_and_the_reason():
    c = coach()
    api = TestClient(create_app(c))
    for body, field in (({"pass_readiness": 1.5}, "pass_readiness"), ({"aggressiveness": "high"}, "aggressiveness"),
                        ({"formation": "wedge"}, "formation"), ({"set_piece_distance": 1.0}, "set_piece_distance"),
                        ({"readiness": 0.3}, "readiness")):
        r = api.put("/api/strategy", json={"kick_speed": 5.0, **body})
        assert r.status_code == 422, (body, r.text)
        assert any(field in d["loc"] for d in r.json()["detail"]), r.json()
    got = api.get("/api/strategy").json()
    assert got["version"] == 0 and got["parameters"]["kick_speed"] == 7.0  # nothing of it applied


def test_a_change_reaches_every_robot_and_again_a_robot_that_missed_it():
    c = coach(team_size=3)
    for n, x in ((1, -8.0), (2, 0.0), (3, -4.0)):
        heard(c, n, x)
    c.exchange()
    for n in (1, 2, 3):
        c.link.peers[n].addr = ("127.0.0.1", 9 + n)
    c.set_strategy({"aggressiveness": 0.3}, "test")
    for n in (1, 2, 3):
        (msg,) = pushed(c, n)
        assert msg.version == 1 and msg.params["aggressiveness"] == 0.3
    # robots 1 and 2 report the new version; robot 3 restarted and plays the defaults (0)
    for n in (1, 2, 3):
        c.link.peers[n].unacked.clear()
    heard(c, 1, -8.0, version=1)
    heard(c, 2, 0.0, version=1)
    heard(c, 3, -4.0, version=0)
    c.clock.t0 -= 2.0  # later than the push interval
    c.exchange()
    assert pushed(c, 1) == [] and pushed(c, 2) == [] and [m.version for m in pushed(c, 3)] == [1]


def test_the_formation_changes_the_roles_of_five():
    c = coach()
    for n, x in ((1, -8.0), (2, 0.0), (3, -4.0), (4, -3.0), (5, -2.0)):
        heard(c, n, x)
    c.exchange()
    assert sorted(r.role for r in c.robots.values()).count("supporter") <= 1
    c.set_strategy({"formation": "defensive"}, "test")
    c.exchange()
    roles = sorted(r.role for r in c.robots.values())
    assert "supporter" not in roles and roles.count("goalkeeper") == 1
    assert {"defender", "defender_left", "defender_right"} <= set(roles)


def test_changes_need_the_teams_bearer_token_reads_do_not(monkeypatch):
    from coach_server.server import api_token_for, bearer_check

    monkeypatch.delenv("TRIBOTS_API_TOKEN", raising=False)
    monkeypatch.delenv("TRIBOTS_API_TOKEN_BLUE", raising=False)
    d = config()
    d["teams"]["blue"]["api_token"] = "s3cret-token"
    c = CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)
    assert (c.api_token, c.api_token_generated) == ("s3cret-token", False)
    api = TestClient(create_app(c, authorize_write=bearer_check(c.api_token)))
    assert api.get("/api/strategy").status_code == 200
    assert api.put("/api/strategy", json={"aggressiveness": 0.1}).status_code == 401
    assert api.put("/api/strategy", json={"aggressiveness": 0.1}, headers={"Authorization": "Bearer nope"}).status_code == 403
    assert api.put("/api/links/1/down/impairment", json={"loss": 0.5}, headers={"Authorization": "Bearer nope"}).status_code == 403
    assert c.strategy.version == 0  # nothing changed
    ok = api.put("/api/strategy", json={"aggressiveness": 0.1}, headers={"Authorization": "Bearer s3cret-token"})
    assert ok.status_code == 200 and ok.json()["version"] == 1
    # without one in the configuration: the environment's, else a generated one
    monkeypatch.setenv("TRIBOTS_API_TOKEN", "from-the-env")
    assert api_token_for(TribotsConfig().team("yellow"), "yellow") == ("from-the-env", False)
    monkeypatch.setenv("TRIBOTS_API_TOKEN_YELLOW", "yellow-only")
    assert api_token_for(TribotsConfig().team("yellow"), "yellow") == ("yellow-only", False)
    monkeypatch.delenv("TRIBOTS_API_TOKEN")
    monkeypatch.delenv("TRIBOTS_API_TOKEN_YELLOW")
    token, generated = api_token_for(TribotsConfig().team("yellow"), "yellow")
    assert generated and len(token) >= 16


def test_untyped_messages_pass_the_filter_chain():
    from shared.messages import TextMsg

    c = coach(team_size=3)
    for n, x in ((1, -8.0), (2, 0.0), (3, -4.0)):
        heard(c, n, x)
    c.exchange()
    for n in (1, 2, 3):
        c.link.peers[n].addr = ("127.0.0.1", 9 + n)
        c.link.peers[n].unacked.clear()
    texts = lambda n: [parse("text", p.payload).text for p in c.link.peers[n].unacked.values() if p.type == "text"]  # noqa: E731
    # a robot asks the coach to change the strategy: interpreted, applied, recorded
    c.relay_text(TextMsg(sender=2, to="coach", text="strategy aggressiveness=0.25 formation=offensive"))
    assert c.strategy.params.aggressiveness == 0.25 and c.strategy.params.formation == "offensive"
    assert c.strategy.changes[-1].source == "robot 2"
    # a refused one is answered with the reason, nothing changes
    c.relay_text(TextMsg(sender=3, to="coach", text="strategy aggressiveness=4"))
    assert c.strategy.params.aggressiveness == 0.25 and any(t.startswith("refused: aggressiveness") for t in texts(3))
    # a runaway robot is limited to 10 messages a second; the others pass
    for i in range(25):
        c.relay_text(TextMsg(sender=1, to="all", text=f"pass {i}"))
    assert len(texts(2)) == 10 and c.filters.filters[0].dropped == 15
    # from the REST API (sender 0)
    api = TestClient(create_app(c))
    r = api.post("/api/messages", json={"to": 3, "text": "keep away"})
    assert r.status_code == 200 and r.json()[-1]["text"] == "keep away" and "keep away" in texts(3)
    assert api.post("/api/messages", json={"to": 9, "text": "x"}).status_code == 404
    assert api.post("/api/messages", json={"to": "everyone", "text": "x"}).status_code == 422


def test_a_plugged_in_filter_can_rewrite_and_a_failing_one_is_skipped(monkeypatch):
    import sys
    import types

    from shared.messages import TextMsg

    mod = types.ModuleType("tribots_test_filters")
    mod.shout = lambda msg, coach: msg.model_copy(update={"text": msg.text.upper()})  # type: ignore[attr-defined]

    def broken(msg, coach):
        raise RuntimeError("a plug-in's bug")

    mod.broken = broken  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "tribots_test_filters", mod)
    d = TribotsConfig().model_dump()
    d["game"]["team_size"] = 2
    d["coach"]["message_filters"] = ["tribots_test_filters:broken", "tribots_test_filters:shout"]
    c = CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)
    c.relay_text(TextMsg(sender=1, to="coach", text="hello"))
    assert c.texts[-1].text == "HELLO" and c.filters.errors == 1


def test_the_dashboard_can_act_as_the_referee_by_hand():
    c = coach(team_size=2)
    for n, x in ((1, -8.0), (2, 0.0)):
        heard(c, n, x)
    c.exchange()
    for n in (1, 2):
        c.link.peers[n].addr = ("127.0.0.1", 9 + n)
        c.link.peers[n].unacked.clear()
    api = TestClient(create_app(c))
    r = api.post("/api/referee", json={"command": "CORNER", "target": "own"}, headers={"X-Tribots-Source": "referee"})
    assert r.status_code == 200 and r.json()["command"] == "CORNER" and r.json()["target"] == "own"
    assert api.post("/api/referee", json={"command": "START"}).status_code == 200
    for n in (1, 2):
        got = [parse("referee", p.payload) for p in c.link.peers[n].unacked.values() if p.type == "referee"]
        assert [(m.command, m.target) for m in got] == [("CORNER", "own"), ("START", "both")]
    assert c.phase == "running" and [e["command"] for e in c.summary()["referee_by_hand"]] == ["CORNER", "START"]
    assert api.post("/api/referee", json={"command": "DANCE"}).status_code == 422


def test_a_team_starts_with_the_strategy_of_its_configuration():
    """`teams.<team>.strategy`: the coach starts with these parameters (version 1, pushed to every
    robot like a change, the formation applied to its roles); a wrong name or value fails the
    configuration with the field named."""
    import pytest
    from pydantic import ValidationError

    d = config()
    d["game"]["team_size"] = 5
    d["teams"]["blue"]["strategy"] = {"formation": "offensive", "pass_readiness": 0.3}
    c = CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)
    got = TestClient(create_app(c)).get("/api/strategy").json()
    assert got["version"] == 1 and got["parameters"]["formation"] == "offensive" and got["parameters"]["pass_readiness"] == 0.3
    assert got["changes"][0]["source"] == "configuration"
    assert c.roles.formation_style == "offensive"
    heard(c, 1, -8.0)
    c.exchange()
    (msg,) = pushed(c, 1)
    assert msg.version == 1 and msg.params["formation"] == "offensive"
    # the other team keeps the defaults
    y = CoachServer(TribotsConfig.model_validate(d), "yellow", use_sim=False, dashboard=False)
    assert y.strategy.version == 0 and y.roles.formation_style == "balanced"
    for bad, field in (({"formation": "wedge"}, "formation"), ({"readiness": 0.3}, "readiness")):
        d["teams"]["blue"]["strategy"] = bad
        with pytest.raises(ValidationError, match=field):
            TribotsConfig.model_validate(d)


def test_a_team_of_the_tribots_strategy_starts_with_its_formation():
    """The Tribots strategy plays the offensive formation (`BEHAVIOR_STRATEGY`): its team's coach
    starts with it (version 1, from the configuration, pushed like a change) unless the team's
    configuration names another; a team of the simple play keeps the defaults."""
    d = TribotsConfig().model_dump()  # robot.behavior "tribots"
    d["teams"]["yellow"]["behavior"] = "simple_play"
    cfg = TribotsConfig.model_validate(d)
    b = CoachServer(cfg, "blue", use_sim=False, dashboard=False)
    assert b.strategy.version == 1 and b.strategy.params.formation == "offensive" and b.roles.formation_style == "offensive"
    assert b.strategy.changes[0].source == "configuration" and b.strategy.changes[0].changes == {"formation": ["balanced", "offensive"]}
    y = CoachServer(cfg, "yellow", use_sim=False, dashboard=False)
    assert y.strategy.version == 0 and y.roles.formation_style == "balanced"
    d["teams"]["blue"]["strategy"] = {"formation": "balanced"}
    b = CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)
    assert b.strategy.version == 0 and b.roles.formation_style == "balanced"

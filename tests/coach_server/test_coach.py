"""The coach's hub logic, driven through its link's inbox: roles, captaincy, the team's ball,
relay of untyped messages, referee forwarding, and bad messages counted."""

import asyncio
import logging

import pytest

from shared.clock import WallClock
from shared.config import TribotsConfig
from shared.impairment import ImpairmentConfig
from shared.messages import BallMsg, RobotStateMsg, TextMsg, dump
from shared.transport import LinkEndpoint, Message, open_endpoint
from shared.wire import key_bytes
from coach_server.server import CoachServer


def coach(team_size=3, camera="detections"):
    """A coach of robots without the goalkeeper's stereo camera (which ties the goal to the
    robot that carries it, see the test of the keeper camera) unless `camera` says "omni"."""
    d = TribotsConfig().model_dump()
    d["game"]["team_size"] = team_size
    d["robot"]["camera"] = camera
    return CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)


def state(n, x, y, possession=False, ball=None):
    return dump(RobotStateMsg(number=n, time=1.0, x=x, y=y, phi=0.0, pose_quality=0.9, ball_possession=possession,
                              ball=ball, ball_seen=ball is not None))


def feed(c, peer, typ, payload, reliable=False):
    c.link.inbox.append(Message(peer, typ, payload, reliable, 0.0))


def pending(c, n, typ):
    return [p.payload for p in c.link.peers[n].unacked.values() if p.type == typ]


def test_roles_captain_and_team_ball():
    c = coach()
    ball = BallMsg(x=1.0, y=0.0, confidence=0.9, age=0.0)
    feed(c, 1, "robot_state", state(1, -8.0, 0.0))
    feed(c, 2, "robot_state", state(2, 0.8, 0.0, possession=True, ball=ball))
    feed(c, 3, "robot_state", state(3, -4.0, 1.0, possession=True, ball=BallMsg(x=-3.7, y=1.0, confidence=0.5, age=0.2)))
    c.exchange()
    # robot 2 has the ball: the team attacks (goalkeeper, attacker, supporter for three robots)
    assert {n: r.role for n, r in c.robots.items()} == {1: "goalkeeper", 2: "attacker", 3: "supporter"}
    assert pending(c, 2, "role") == [{"role": "attacker", "epoch": 1}]
    assert c.ball is not None and c.ball.x == 1.0  # the more confident own observation
    assert c.captain == 2  # both claim the ball: the one nearer to the team's ball leads


def test_silent_robot_loses_its_role():
    c = coach()
    for n, x in ((1, -8.0), (2, 0.0), (3, -4.0)):
        feed(c, n, "robot_state", state(n, x, 0.0))
    c.exchange()
    assert c.robots[1].role == "goalkeeper"
    c.clock.t0 -= 2.0  # two seconds pass; only robots 2 and 3 speak again
    for n, x in ((2, 0.0), (3, -4.0)):
        feed(c, n, "robot_state", state(n, x, 0.0))
    c.exchange()
    assert not c.active(1)
    # the robot nearer the own goal takes it over
    assert c.roles.roles == {2: "attacker", 3: "goalkeeper"}


def test_text_relay():
    c = coach()
    feed(c, 2, "text", dump(TextMsg(sender=2, to="all", text="pass to 3")))
    feed(c, 3, "text", dump(TextMsg(sender=3, to=1, text="keep away")))
    c._take_messages()
    assert [p["text"] for p in pending(c, 1, "text")] == ["pass to 3", "keep away"]
    assert [p["text"] for p in pending(c, 3, "text")] == ["pass to 3"]
    assert pending(c, 2, "text") == []  # not back to the sender


def test_referee_forwarded_to_every_robot_in_order():
    c = coach()
    for cmd, target in (("KICKOFF", "own"), ("START", "both"), ("GOAL", "opponent")):
        c.on_referee(cmd, target, None)
    for n in (1, 2, 3):
        assert [p["command"] for p in pending(c, n, "referee")] == ["KICKOFF", "START", "GOAL"]
        assert [p["index"] for p in pending(c, n, "referee")] == [0, 1, 2]
    assert c.score == {"blue": 0, "yellow": 1}


def test_bad_and_impersonating_messages_are_counted():
    c = coach()
    feed(c, 2, "robot_state", {"number": 2, "x": "left"})
    feed(c, 2, "robot_state", state(3, 0.0, 0.0))  # robot 2 claims to be robot 3
    feed(c, 2, "team_state", {"time": 0.0})  # robots do not send team states
    c._take_messages()
    assert c.robots[2].malformed == 3 and c.robots[3].state is None


def test_worldstate_follows_the_schema_keys():
    c = coach()
    feed(c, 1, "robot_state", state(1, -8.0, 0.0))
    c.exchange()
    ws = c.worldstate()
    for k in ("type", "teamName", "intention", "robots", "balls", "obstacles", "ageMs"):
        assert k in ws
    assert ws["type"] == "worldstate" and ws["robots"][0]["id"] == 1


def test_snapshot_shows_each_robots_white_points_in_the_field_frame():
    for team, sign in (("blue", 1.0), ("yellow", -1.0)):
        d = TribotsConfig().model_dump()
        d["game"]["team_size"] = 2
        c = CoachServer(TribotsConfig.model_validate(d), team, use_sim=False, dashboard=False)
        msg = RobotStateMsg(number=2, time=1.0, x=1.0, y=2.0, phi=0.0, pose_quality=0.9, line_points=[(3.0, 6.0), (-9.0, 0.5)])
        feed(c, 2, "robot_state", dump(msg))
        c.exchange()
        view = next(r for r in c.snapshot().robots if r.number == 2)
        assert view.line_points == [(3.0 * sign, 6.0 * sign), (-9.0 * sign, 0.5 * sign)]
        assert (view.x, view.y) == (1.0 * sign, 2.0 * sign)


def test_pose_error_is_not_measured_during_the_half_time_break():
    from shared.simlink import MonitorFrame, RobotTruth

    c = coach(team_size=1)
    def frame(t, second, phase, last="START"):
        return MonitorFrame(int(t * 30), t, (0, 0, 0.11, 0, 0, 0), (RobotTruth("blue", 1, -8.0, 0.0, 0.0, 0, 0, 0),),
                            {"blue": 0, "yellow": 0}, second, last, phase)
    rec = c.robots[1]
    msg = lambda t: RobotStateMsg(number=1, time=t, x=-7.0, y=0.0, phi=0.0, pose_quality=0.9)  # noqa: E731
    c.on_monitor(frame(1.0, False, "running"))
    c._measure(rec, msg(1.0))
    assert len(rec.pose_errors) == 1
    c.on_monitor(frame(2.0, True, "set_piece", last="KICKOFF"))  # the ends changed: robots are being carried
    c._measure(rec, msg(2.0))
    assert len(rec.pose_errors) == 1
    c.on_monitor(frame(3.0, True, "running"))  # the referee started the second half
    c._measure(rec, msg(3.0))
    c.on_monitor(frame(4.0, True, "stopped"))  # later stops count again
    c._measure(rec, msg(4.0))
    assert len(rec.pose_errors) == 3


def test_pose_error_interpolates_the_truth_between_frames():
    """Truth arrives at 15 Hz; a robot at 3 m/s moves 20 cm between two frames: its belief is
    compared with the truth interpolated to the time of its state."""
    from shared.simlink import MonitorFrame, RobotTruth

    c = coach(team_size=1)
    for t, x in ((1.0, 0.0), (1.0 + 1 / 15, 0.2)):
        c.on_monitor(MonitorFrame(int(t * 30), t, (x, 0, 0.11, 0, 0, 0), (RobotTruth("blue", 1, x, 0.0, 0.0, 3.0, 0, 0),),
                                  {"blue": 0, "yellow": 0}, False, "START", "running"))
    rec = c.robots[1]
    c._measure(rec, RobotStateMsg(number=1, time=1.0 + 1 / 30, x=0.1, y=0.0, phi=0.0, pose_quality=0.9,
                                  ball=BallMsg(x=0.1, y=0.0, confidence=1.0, age=0.0), ball_seen=True))
    assert rec.pose_errors[-1] < 1e-6 and rec.ball_errors[-1] < 1e-6


def test_the_times_a_belief_is_far_off_are_reported_as_episodes():
    """Over 0.5 m off the truth starts an episode; it lasts while the states stay off (gaps of at
    most 0.5 s within it) and says how far off at most, what the robot said of its pose and what
    it was doing: what a user needs to find the moment in the logs."""
    from shared.simlink import MonitorFrame, RobotTruth

    c = coach(team_size=1)
    for k in range(0, 91):
        t = 1.0 + k / 15
        c.on_monitor(MonitorFrame(int(t * 30), t, (0, 0, 0.11, 0, 0, 0), (RobotTruth("blue", 1, 0.0, 1.0, 0.5, 0, 0, 0),),
                                  {"blue": 0, "yellow": 0}, False, "START", "running"))
    rec = c.robots[1]
    offs = [0.1] * 5 + [0.8, 1.5, 2.0, 0.9] + [0.1] * 10 + [0.7] * 3  # m along x, at 5 states a second
    for k, dx in enumerate(offs):
        c._measure(rec, RobotStateMsg(number=1, time=1.2 + k * 0.2, x=dx, y=1.0, phi=0.5, pose_quality=0.8 - 0.1 * (dx > 1.0),
                                      lost=dx > 1.8, behavior="TribotsStrategy/NormalPlay/Attacker"))
    eps = c.summary()["robots"][1]["pose_error_episodes"]
    assert len(eps) == 2
    first = eps[0]
    assert first["t"] == 2.2 and first["duration_s"] == 0.6 and first["max_m"] == 2.0
    assert first["belief"] == [0.8, 1.0, 0.5] and first["truth"] == [0.0, 1.0, 0.5]
    assert first["quality_min"] == 0.7 and first["lost_share"] == 0.25
    assert first["behavior"] == "TribotsStrategy/NormalPlay/Attacker"
    assert eps[1]["duration_s"] == 0.4


def test_a_robot_on_a_lossy_uplink_is_given_longer_before_it_counts_as_gone():
    from shared.messages import LinkQualityMsg

    c = coach()
    for n, x in ((1, -8.0), (2, 0.0), (3, -4.0)):
        feed(c, n, "robot_state", state(n, x, 0.0))
        c.link.peers[n].addr = ("127.0.0.1", 40000 + n)
    # of every ten of robot 1's datagram numbers three arrive: 70 % loss
    link = c.link.peers[1]
    link.rx_seqs.extend(s for s in range(100) if s % 10 in (0, 4, 7))
    sent = []
    send_latest = c.link.send_latest
    c.link.send_latest = lambda peer, ch, typ, payload, flush=True: (sent.append((peer, ch, typ, payload)), send_latest(peer, ch, typ, payload, flush))
    c.exchange()
    assert c.robots[1].role == "goalkeeper"
    rec = c.robots[1]
    assert rec.up_loss == pytest.approx(0.7, abs=0.02)
    assert rec.quiet_limit_s == pytest.approx(19 / 15.0, abs=0.07)  # 19-20 losses in a row at the 15 Hz the robot will report at
    # the robot is told, so that it reports more often
    quality = [(peer, LinkQualityMsg.model_validate(p)) for peer, ch, typ, p in sent if ch == "quality" and typ == "link_quality"]
    told = dict(quality)[1]
    assert told.up_loss == 0.69 and told.inactive_after_s == 1.0 and told.quiet_limit_s == 1.25
    assert c.robots[2].quiet_limit_s == 1.0 and c.robots[2].up_loss is None  # nothing measured on the others
    c.clock.t0 -= 1.2  # 1.2 s of silence from everybody but robots 2 and 3
    for n, x in ((2, 0.0), (3, -4.0)):
        feed(c, n, "robot_state", state(n, x, 0.0))
    c.exchange()
    assert c.active(1) and c.robots[1].role == "goalkeeper"  # a run of losses, not a drop-out
    c.clock.t0 -= 0.5  # 1.7 s: gone after all
    for n, x in ((2, 0.0), (3, -4.0)):
        feed(c, n, "robot_state", state(n, x, 0.0))
    c.exchange()
    assert not c.active(1) and c.roles.roles == {2: "attacker", 3: "goalkeeper"}


def test_the_goal_is_handed_over_only_once_the_old_goalkeeper_has_its_new_role():
    def exchange_at(*xs):
        for n, x in enumerate(xs, start=1):
            feed(c, n, "robot_state", state(n, x, 0.0))
        c.exchange()

    def acknowledge(n):
        for m in c.link.peers[n].unacked.values():
            m.acked = True
        c.link.peers[n].unacked.clear()

    c = coach()
    exchange_at(-8.0, 0.0, -4.0)
    assert c.robots[1].role == "goalkeeper"
    acknowledge(1)  # robot 1 has its first role
    # the goalkeeper went far up the field; robot 3 stands in the goal now
    exchange_at(5.0, 0.0, -8.5)
    assert c.roles.roles[3] == "goalkeeper" and c.robots[1].role != "goalkeeper"
    assert pending(c, 1, "role")[-1]["role"] == c.robots[1].role  # robot 1 is told to leave the goal
    assert "goalkeeper" not in [p["role"] for p in pending(c, 3, "role")] and c.robots[3].keeper_waiting  # robot 3 waits
    exchange_at(5.0, 0.0, -8.5)
    assert c.robots[3].role != "goalkeeper"  # still not acknowledged: still waiting
    acknowledge(1)  # robot 1 acknowledges its new role
    exchange_at(5.0, 0.0, -8.5)
    assert c.robots[3].role == "goalkeeper" and pending(c, 3, "role")[-1]["role"] == "goalkeeper"
    assert c.keeper_handovers_waited == 1 and not c.robots[3].keeper_waiting


def test_at_start_up_roles_wait_for_every_robot_or_the_grace_time():
    c = coach()
    feed(c, 2, "robot_state", state(2, 0.0, 0.0))  # robots 1 and 3 are late (a slow link)
    c.exchange()
    assert c.roles.roles == {} and all(r.role == "" for r in c.robots.values())  # they play their own roles meanwhile
    c.clock.t0 -= 1.0
    for n, x in ((1, -8.0), (2, 0.0), (3, -4.0)):
        feed(c, n, "robot_state", state(n, x, 0.0))
    c.exchange()  # all heard: the coach takes over
    assert c.roles.roles == {1: "goalkeeper", 2: "attacker", 3: "defender"}
    # alone and after the grace time, a robot is assigned without the others
    d = coach()
    feed(d, 2, "robot_state", state(2, 0.0, 0.0))
    d.exchange()
    d.clock.t0 -= 2.1
    feed(d, 2, "robot_state", state(2, 0.0, 0.0))
    d.exchange()
    assert set(d.roles.roles) == {2}


async def test_a_stopping_coach_still_delivers_the_referee_commands_not_yet_acknowledged(caplog):
    """A game ends with STOP and END_GAME sent as the simulator exits: the coach, asked to stop,
    goes on retransmitting them until the robots acknowledge (at most its limit), and says which
    robots it gave up on."""
    c = coach()
    ct, caddr = await open_endpoint(c.link, "127.0.0.1", 0)
    robot = LinkEndpoint(key_bytes(c.tc.key), 1, WallClock(), accepted_senders=range(0, 1))
    rt, _ = await open_endpoint(robot, "127.0.0.1", 0)
    try:
        robot.add_peer(0, caddr)
        for _ in range(100):  # the coach learns the robot's address from its state
            robot.send_latest(0, "state", "robot_state", state(1, -8.0, 0.0))
            await asyncio.sleep(0.01)
            if c.link.peers[1].addr is not None:
                break
        down = c.link.peers[1].impairment
        down.configure(ImpairmentConfig(loss=1.0))  # the first tries are lost
        c.on_referee("END_GAME", "both", None)
        assert c.link.unacked_peers("referee") == [1]
        flush = asyncio.create_task(c._flush_referee(limit=30.0))
        await asyncio.sleep(0.2)
        assert not flush.done()  # still retransmitting
        down.configure(ImpairmentConfig())
        await asyncio.wait_for(flush, 30.0)
        assert [m.payload["command"] for m in robot.inbox if m.type == "referee"] == ["END_GAME"]
        assert c.link.unacked_peers("referee") == []
        # a robot that never answers: the coach gives up after its limit and says so
        down.configure(ImpairmentConfig(loss=1.0))
        c.on_referee("STOP", "both", None)
        with caplog.at_level(logging.WARNING, logger="coach_server.server"):
            await asyncio.wait_for(c._flush_referee(limit=0.2), 30.0)
        assert c.link.unacked_peers("referee") == [1]
        assert "not acknowledged by robots [1]" in caplog.text
    finally:
        ct.close()
        rt.close()

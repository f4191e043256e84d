"""The world state the coach sends to the RefBox is valid against the MSL schema
(`shared/msl/MSLWMD-schema.json`, as the league publishes it), in every situation the coach can be in."""

import json
from pathlib import Path

import jsonschema
import pytest

from coach_server.server import CoachServer
from shared.config import TribotsConfig
from shared.messages import BallMsg, RobotStateMsg, dump
from shared.transport import Message

SCHEMA = json.loads((Path(__file__).resolve().parents[2] / "shared" / "msl" / "MSLWMD-schema.json").read_text())


def coach():
    d = TribotsConfig().model_dump()
    d["game"]["team_size"] = 3
    return CoachServer(TribotsConfig.model_validate(d), "blue", use_sim=False, dashboard=False)


def feed_state(c, n, x, y, possession=False, ball=None):
    msg = RobotStateMsg(number=n, time=1.0, x=x, y=y, phi=0.3, vx=0.5, pose_quality=0.9, ball_possession=possession,
                        ball=ball, ball_seen=ball is not None, behavior="TribotsStrategy/NormalPlay/Attacker")
    c.link.inbox.append(Message(n, "robot_state", dump(msg), False, 0.0))


def test_the_schema_is_a_valid_json_schema():
    jsonschema.Draft7Validator.check_schema(SCHEMA)


@pytest.mark.parametrize("robots", [0, 1, 3])
def test_worldstate_is_valid(robots):
    c = coach()
    ball = BallMsg(x=1.0, y=-0.5, z=0.11, vx=0.3, confidence=0.8, age=0.1)
    for n in range(1, robots + 1):
        feed_state(c, n, -8.0 + 3 * n, 0.5 * n, possession=n == 2, ball=ball if n == 2 else None)
    c.exchange()
    ws = c.worldstate()
    jsonschema.validate(ws, SCHEMA)
    assert ws["type"] == "worldstate" and ws["teamName"] == "blue" and len(ws["robots"]) == robots
    assert (len(ws["balls"]) == 1) == (robots >= 2)
    # and what goes on the wire is that object, NUL-terminated
    from shared.refbox_protocol import encode_msg, parse_msg

    assert parse_msg(encode_msg(ws)[:-1]) == ws


def test_a_broken_worldstate_would_be_caught():
    c = coach()
    ws = c.worldstate()
    ws["robots"] = [{"id": "one", "pose": ["x", 0, 0]}]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(ws, SCHEMA)

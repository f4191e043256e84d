import pytest

from shared.config import TribotsConfig, dump_toml, load
from shared.messages import RefereeMsg, RobotStateMsg, dump, parse


def test_parse_round_trip():
    m = RobotStateMsg(number=2, time=1.0, x=1.0, y=-2.0, phi=0.5, pose_quality=0.9)
    assert parse("robot_state", dump(m)) == m


@pytest.mark.parametrize(
    "typ,payload,where",
    [
        ("robot_state", {"number": 0, "time": 0, "x": 0, "y": 0, "phi": 0, "pose_quality": 1}, "number"),
        ("robot_state", {"number": 1, "time": 0, "x": "far", "y": 0, "phi": 0, "pose_quality": 1}, "x"),
        ("robot_state", {"number": 1, "time": 0, "x": 0, "y": 0, "phi": 0, "pose_quality": 1, "evil": 1}, "evil"),
        ("referee", {"index": 0, "command": "START", "target": "somebody"}, "target"),
        ("nonsense", {}, "unknown"),
    ],
)
def test_bad_messages_say_what_is_wrong(typ, payload, where):
    with pytest.raises(ValueError) as e:
        parse(typ, payload)
    assert where in str(e.value)


def test_referee_message():
    m = parse("referee", {"index": 3, "command": "KICKOFF", "target": "own"})
    assert isinstance(m, RefereeMsg) and m.target == "own"


def test_config_toml_round_trip(tmp_path):
    cfg = TribotsConfig()
    p = tmp_path / "c.toml"
    p.write_text(dump_toml(cfg))
    assert load(p) == cfg


def test_config_refuses_unknown_keys(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[game]\nteam_sise = 3\n")
    with pytest.raises(ValueError):
        load(p)


def test_defaults_carry_the_papers_numbers():
    c = TribotsConfig()
    assert abs(c.robot.period_s - 1 / 30) < 1e-9
    assert 5 <= c.robot.exchange_hz <= 7 and 5 <= c.coach.exchange_hz <= 7
    # image to effect (paper 4.3: 150-200 ms): camera latency + one cycle + actuator latency
    total = c.sim.camera_latency_s + c.robot.period_s + c.sim.actuator_latency_s
    assert 0.15 <= total <= 0.2


def test_the_shipped_example_configuration_loads():
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "tribots.example.toml"
    assert load(example) == TribotsConfig()

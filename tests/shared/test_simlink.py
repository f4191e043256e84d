import pytest

from shared.simlink import CameraTruth, MonitorFrame, MotorCommand, RobotTruth, SensorFrame


def frame():
    return SensorFrame(3, 0.1, 0.09, (1.0, 2.0, 3.0), (0.1, 0.2, 0.3), (1.0, 1.0, 1.0), (5.0, 5.0, 5.0),
                       CameraTruth(0.05, (1.0, 2.0, 0.5), (0.0, 0.0, 0.11), ((3.0, 3.0, 0.0),)))


def test_round_trips():
    f = frame()
    assert SensorFrame.from_dict(f.to_dict()) == f
    m = MotorCommand("blue", 2, 7, "speed", (1.0, -2.0, 3.0), "flat", 5.0, False)
    assert MotorCommand.from_dict(m.to_dict()) == m
    mf = MonitorFrame(1, 0.1, (0, 0, 0.11, 0, 0, 0), (RobotTruth("yellow", 1, 1, 2, 3, 0, 0, 0),), {"blue": 1, "yellow": 0}, False, "START", "running")
    assert MonitorFrame.from_dict(mf.to_dict()).robots[0].number == 1


@pytest.mark.parametrize(
    "mangle",
    [
        lambda d: d.update(angle=[1, 2]),
        lambda d: d.update(angle=[1, 2, "x"]),
        lambda d: d.update(angle=[1, 2, True]),
        lambda d: d.update(step="1"),
        lambda d: d["camera"].update(robots=[[1, 2]]),
        lambda d: d["camera"].update(robots="many"),
        lambda d: d.update(camera=[]),
    ],
)
def test_bad_frames_raise_value_error(mangle):
    d = frame().to_dict()
    mangle(d)
    with pytest.raises(ValueError):
        SensorFrame.from_dict(d)


@pytest.mark.parametrize(
    "mangle",
    [
        lambda d: d.update(team="red"),
        lambda d: d.update(number=99),
        lambda d: d.update(kick="volley"),
        lambda d: d.update(kick_speed=100.0),
        lambda d: d.update(wheels=[float("inf"), 0, 0]),
        lambda d: d.update(dribbler="yes"),
    ],
)
def test_bad_commands_raise_value_error(mangle):
    d = MotorCommand("blue", 2, 7).to_dict()
    mangle(d)
    with pytest.raises(ValueError):
        MotorCommand.from_dict(d)

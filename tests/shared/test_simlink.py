import pytest

from shared.simlink import CameraTruth, MonitorFrame, MotorCommand, RobotTruth, SensorFrame


def frame():
    return SensorFrame(3, 0.1, 0.09, (1.0, 2.0, 3.0), (0.1, 0.2, 0.3), (1.0, 1.0, 1.0), (5.0, 5.0, 5.0),
                       CameraTruth(0.05, (1.0, 2.0, 0.5), (0.0, 0.0, 0.11), ((3.0, 3.0, 0.0),)))


def test_round_trips():
    f = frame()
    assert SensorFrame.from_dict(f.to_dict()) == f
    c = f.camera
    g = SensorFrame(f.step, f.time, f.encoder_time, f.wheel_angle, f.wheel_speed, f.current, f.voltage,
                    CameraTruth(c.capture_time, c.pose, c.ball, c.robots, own_goal_blue=False))
    assert g.to_dict()["g"] == -1 and SensorFrame.from_dict(g.to_dict()) == g
    m = MotorCommand("blue", 2, 7, "speed", (1.0, -2.0, 3.0), "flat", 5.0, False)
    assert MotorCommand.from_dict(m.to_dict()) == m
    mf = MonitorFrame(1, 0.1, (0, 0, 0.11, 0, 0, 0), (RobotTruth("yellow", 1, 1, 2, 3, 0, 0, 0),), {"blue": 1, "yellow": 0}, False, "START", "running")
    assert MonitorFrame.from_dict(mf.to_dict()).robots[0].number == 1


@pytest.mark.parametrize(
    "mangle",
    [
        lambda d: d.update(v=d["v"][:-1]),
        lambda d: d["v"].__setitem__(3, "x"),
        lambda d: d["v"].__setitem__(3, True),
        lambda d: d["v"].__setitem__(3, float("nan")),
        lambda d: d.update(step="1"),
        lambda d: d.update(step=True),
        lambda d: d["cam"].append(1.0),
        lambda d: d.update(cam="many"),
        lambda d: d.update(cam=[]),
        lambda d: d.update(cam=[0.0] * (7 + 3 * 41)),
        lambda d: d.update(g=0),
        lambda d: d.update(g=True),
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
        lambda d: d.__setitem__(0, "red"),
        lambda d: d.__setitem__(1, 99),
        lambda d: d.__setitem__(1, True),
        lambda d: d.__setitem__(2, 1.5),
        lambda d: d.__setitem__(3, "torque"),
        lambda d: d.__setitem__(7, "volley"),
        lambda d: d.__setitem__(8, 100.0),
        lambda d: d.__setitem__(4, float("inf")),
        lambda d: d.__setitem__(5, "fast"),
        lambda d: d.__setitem__(9, "yes"),
        lambda d: d.pop(),
        lambda d: d.append(0),
    ],
)
def test_bad_commands_raise_value_error(mangle):
    d = MotorCommand("blue", 2, 7).to_dict()
    mangle(d)
    with pytest.raises(ValueError):
        MotorCommand.from_dict(d)


@pytest.mark.parametrize("payload", [None, 3, "frame", {"step": 1}, {"v": [0.0] * 14}, [1, 2]])
def test_wrong_shapes_raise_value_error(payload):
    with pytest.raises(ValueError):
        SensorFrame.from_dict(payload)
    with pytest.raises(ValueError):
        MotorCommand.from_dict(payload)

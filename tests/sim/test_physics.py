"""Tests of the field physics (sim/physics.py): drive, motors, slip, ball, kicker, goals, dribbler."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shared.geometry import BALL, FIELD, ROBOT
from sim.physics import MotorParams, Physics, PhysicsParams, RobotCommand

DT = 1.0 / 30.0


def run(ph: Physics, seconds: float) -> list:
    events = []
    for _ in range(round(seconds / DT)):
        events += ph.step(DT)
    return events


def speed_cmd(ph: Physics, vx: float, vy: float, omega: float, **kw) -> RobotCommand:
    return RobotCommand(mode="speed", wheels=ph.kin.inverse(vx, vy, omega), **kw)


def voltage_for(ph: Physics, vx: float, vy: float, omega: float, volts: float) -> RobotCommand:
    """Voltages in the proportions of a motion, the largest being `volts`."""
    w = np.array(ph.kin.inverse(vx, vy, omega))
    v = volts * w / np.abs(w).max()
    return RobotCommand(mode="voltage", wheels=tuple(float(a) for a in v))


def mouth_point(ph: Physics, i: int) -> tuple[float, float]:
    x, y, phi = ph.pose[i]
    return x + ROBOT.mouth_distance * math.cos(phi), y + ROBOT.mouth_distance * math.sin(phi)


def quiet() -> PhysicsParams:
    return PhysicsParams(kick_speed_noise=0.0, kick_angle_noise=0.0)


# ----------------------------------------------------------------------------------------------
# drive


def test_motor_no_load_speed_is_about_90_rad_s() -> None:
    m = MotorParams()
    assert 85.0 < m.no_load_speed() < 95.0
    # the weakest direction (along one wheel's drive axis) needs 75 rad/s for 3 m/s
    assert m.no_load_speed() * ROBOT.wheel_radius > ROBOT.max_speed


@pytest.mark.parametrize("target", [(1.0, 0.5, 0.8), (-0.8, 1.2, -1.5), (2.0, 0.0, 0.0), (0.0, 0.0, 3.0)])
def test_speed_mode_reaches_commanded_robot_velocity(target: tuple[float, float, float]) -> None:
    ph = Physics(1)
    ph.place_robot(0, 0.0, 0.0, 0.3)
    ph.set_command(0, speed_cmd(ph, *target))
    run(ph, 1.0)
    got = ph.robot_velocity(0)
    assert got == pytest.approx(target, abs=0.06)
    # the measured wheel speeds agree with the commanded ones
    assert ph.mean_wheel_speed[0] == pytest.approx(np.array(ph.kin.inverse(*target)), abs=1.5)


def test_max_speed_about_3_m_s_in_every_direction() -> None:
    top = []
    for deg in range(0, 360, 30):
        a = math.radians(deg)
        # speed mode: 3 m/s is within reach in every direction
        ph = Physics(1)
        ph.place_robot(0, -3.0 * math.cos(a), -3.0 * math.sin(a), 0.0)
        ph.set_command(0, speed_cmd(ph, 3.0 * math.cos(a), 3.0 * math.sin(a), 0.0))
        speeds = []
        for _ in range(45):
            ph.step(DT)
            speeds.append(math.hypot(*ph.vel[0, :2]))
        assert speeds[-1] == pytest.approx(3.0, abs=0.08)
        assert max(speeds) < 3.3  # no large overshoot
        # full voltage (ramped up over 2 s, so that no current limit twists the path): the motors' top speed
        ph = Physics(1)
        ph.place_robot(0, -6.5 * math.cos(a), -6.5 * math.sin(a), 0.0)
        for k in range(90):
            ph.set_command(0, voltage_for(ph, math.cos(a), math.sin(a), 0.0, min(24.0, 24.0 * (k + 1) / 60)))
            ph.step(DT)
        vx, vy, om = ph.robot_velocity(0)
        assert abs(om) < 0.05
        assert abs(math.remainder(math.atan2(vy, vx) - a, 2 * math.pi)) < 0.03
        top.append(math.hypot(vx, vy))
    # weakest direction (a wheel's drive axis) just above 3 m/s, strongest bounded by the motors
    assert 3.0 < min(top) < 3.7
    assert max(top) < 4.3
    assert max(top) / min(top) == pytest.approx(2.0 / math.sqrt(3.0), rel=0.03)


def test_voltage_mode_speed_and_current() -> None:
    finals = []
    for volts in (6.0, 12.0):
        ph = Physics(1)
        ph.place_robot(0, -5.0, 0.0, 0.0)
        ph.set_command(0, voltage_for(ph, 1.0, 0.0, 0.0, volts))
        currents = []
        for _ in range(60):
            ph.step(DT)
            currents.append(float(np.abs(ph.current[0]).max()))
        assert ph.voltage[0] == pytest.approx(np.array(voltage_for(ph, 1.0, 0.0, 0.0, volts).wheels))
        finals.append(ph.robot_velocity(0)[0])
        # accelerating draws much more current than holding the speed (the load changes)
        assert max(currents[:5]) > 3.0 * currents[-1]
        assert currents[-1] < 1.0
    assert finals[1] > 1.8 * finals[0] > 0.5


def test_hard_acceleration_slips_gentle_does_not() -> None:
    def odometry_error(ramp: float) -> tuple[float, float]:
        ph = Physics(1)
        ph.place_robot(0, -6.0, 0.0, 0.0)
        ox, oy = -6.0, 0.0
        v = 0.0
        for _ in range(round(2.5 / DT)):
            v = min(2.5, v + ramp * DT)
            ph.set_command(0, speed_cmd(ph, v, 0.0, 0.0))
            phi0 = float(ph.pose[0, 2])
            ph.step(DT)
            vx, vy, om = ph.kin.forward(ph.mean_wheel_speed[0])
            phi = phi0 + 0.5 * om * DT
            ox += (vx * math.cos(phi) - vy * math.sin(phi)) * DT
            oy += (vx * math.sin(phi) + vy * math.cos(phi)) * DT
        return math.hypot(ox - ph.pose[0, 0], oy - ph.pose[0, 1]), float(ph.pose[0, 0] + 6.0)

    gentle, moved_g = odometry_error(1.0)
    hard, moved_h = odometry_error(1000.0)
    assert moved_g > 2.0 and moved_h > 2.0
    assert gentle < 0.015 * moved_g  # only the contact's creep
    assert hard > 0.3 and hard > 10.0 * gentle  # the wheels spun ahead of the robot


def test_integration_is_stable_for_extreme_commands() -> None:
    ph = Physics(2, rng=np.random.default_rng(3))
    ph.place_robot(0, 0.0, 0.0, 0.0)
    ph.place_robot(1, 2.0, 0.0, 0.0)
    rng = np.random.default_rng(4)
    for _ in range(60):
        ph.set_command(0, RobotCommand(mode="voltage", wheels=tuple(rng.choice([-1e6, 0.0, 1e6], 3))))
        ph.set_command(1, RobotCommand(mode="speed", wheels=tuple(rng.uniform(-1e4, 1e4, 3))))
        ph.step(DT)
        assert np.all(np.isfinite(ph.pose)) and np.all(np.isfinite(ph.wheel_speed))
        assert np.abs(ph.wheel_speed).max() < 100.0
        assert np.abs(ph.current).max() <= MotorParams().i_max + 1e-9
        assert np.abs(ph.voltage).max() <= MotorParams().v_max + 1e-9


# ----------------------------------------------------------------------------------------------
# ball


def test_ball_rolls_and_stops() -> None:
    ph = Physics(0)
    ph.place_ball(-3.0, 1.0, vx=2.0)
    run(ph, 1.0)
    v1 = float(ph.ball_vel[0])
    assert v1 == pytest.approx(2.0 - PhysicsParams().ball_rolling_decel, abs=0.02)
    run(ph, 6.0)
    assert np.all(ph.ball_vel == 0.0)
    assert ph.ball_pos[0] == pytest.approx(-3.0 + 2.0**2 / (2 * PhysicsParams().ball_rolling_decel), abs=0.05)
    assert ph.ball_pos[1] == 1.0 and ph.ball_pos[2] == 0.0


def _robot_with_ball(phi: float = 0.0, n: int = 1, params: PhysicsParams | None = None) -> Physics:
    ph = Physics(n, params=params or quiet(), rng=np.random.default_rng(7))
    ph.place_robot(0, 0.0, 0.0, phi)
    x, y = mouth_point(ph, 0)
    ph.place_ball(x, y)
    return ph


def test_flat_kick() -> None:
    phi = 0.6
    ph = _robot_with_ball(phi)
    assert ph.ball_in_mouth(0)
    ph.set_command(0, RobotCommand(kick="flat", kick_speed=9.0))  # clipped to 7 m/s
    events = ph.step(DT)
    kicks = [e for e in events if e.kind == "kick"]
    assert len(kicks) == 1 and kicks[0].robot == 0 and kicks[0].info == "flat"
    assert ph.last_touch == 0
    v = ph.ball_vel
    assert math.hypot(v[0], v[1]) == pytest.approx(7.0, abs=0.1)
    assert math.atan2(v[1], v[0]) == pytest.approx(phi, abs=0.01)
    assert v[2] == 0.0 and ph.ball_pos[2] == 0.0
    assert not ph.ball_in_mouth(0)
    # the kick command is spent: nothing more happens on the next steps
    assert not [e for e in run(ph, 0.3) if e.kind == "kick"]


def test_flat_kick_adds_robot_velocity_and_has_noise() -> None:
    ph = Physics(1, rng=np.random.default_rng(11))
    ph.place_robot(0, -2.0, 0.0, 0.0)
    ph.vel[0] = (1.0, 0.0, 0.0)
    x, y = mouth_point(ph, 0)
    ph.place_ball(x, y, vx=1.0)
    ph.set_command(0, RobotCommand(mode="voltage", kick="flat", kick_speed=5.0))
    ev = ph.step(DT)
    assert [e.kind for e in ev if e.kind == "kick"] == ["kick"]
    assert float(ph.ball_vel[0]) == pytest.approx(6.0, rel=0.08)
    assert float(ph.ball_vel[0]) != pytest.approx(6.0, rel=1e-6)  # kick noise from the rng


def test_kick_out_of_reach_does_nothing() -> None:
    ph = Physics(1, rng=np.random.default_rng(7))
    ph.place_robot(0, 0.0, 0.0, 0.0)
    ph.place_ball(1.0, 0.0)
    ph.set_command(0, RobotCommand(kick="flat", kick_speed=7.0))
    events = run(ph, 0.5)
    assert not events
    assert np.all(ph.ball_vel == 0.0) and ph.ball_pos[0] == 1.0
    # ball behind the robot is not in the mouth either
    ph.place_ball(-ROBOT.mouth_distance - 0.05, 0.0)
    assert not ph.ball_in_mouth(0)


def test_chip_kick_flies_and_bounces() -> None:
    ph = _robot_with_ball(0.0)
    ph.place_robot(0, -5.0, 0.0, 0.0)
    ph.place_ball(-5.0 + ROBOT.mouth_distance, 0.0)
    ph.set_command(0, RobotCommand(kick="chip", kick_speed=7.0))
    events = ph.step(DT)
    assert [e.info for e in events if e.kind == "kick"] == ["chip"]
    v = ph.ball_vel  # the ball has flown for one frame since the kick
    vz0 = v[2] + PhysicsParams().gravity * DT
    assert math.degrees(math.atan2(vz0, math.hypot(v[0], v[1]))) == pytest.approx(50.0, abs=0.5)
    assert math.hypot(vz0, math.hypot(v[0], v[1])) == pytest.approx(7.0, abs=0.05)
    peaks, bounces_x, peak, vz_prev = [], [], 0.0, float(v[2])
    for _ in range(150):
        ph.step(DT)
        peak = max(peak, float(ph.ball_pos[2]))
        vz = float(ph.ball_vel[2])
        if vz_prev < 0.0 and vz >= 0.0:  # landed (and bounced, or started rolling)
            peaks.append(peak)
            bounces_x.append(float(ph.ball_pos[0]))
            peak = 0.0
        vz_prev = vz
    assert peaks[0] > 1.0  # over a robot's height
    assert len(peaks) >= 3
    assert all(b < a for a, b in zip(peaks, peaks[1:]))
    flight = 7.0**2 * math.sin(2 * math.radians(50)) / 9.81
    assert bounces_x[0] == pytest.approx(-5.0 + ROBOT.mouth_distance + flight, abs=0.3)
    assert ph.ball_pos[2] == 0.0 and ph.ball_vel[2] == 0.0  # rolling at the end


def test_chip_flies_over_a_robot_flat_kick_does_not() -> None:
    for kind, over in (("chip", True), ("flat", False)):
        ph = _robot_with_ball(0.0, n=2)
        ph.place_robot(1, 1.5, 0.0, math.pi)
        ph.set_command(0, RobotCommand(kick=kind, kick_speed=7.0))
        events = run(ph, 0.6)
        touched = [e.robot for e in events if e.kind == "touch"]
        assert (1 not in touched) == over
        assert (ph.ball_pos[0] > 1.5) == over


# ----------------------------------------------------------------------------------------------
# goals, lines, posts, nets, walls


@pytest.mark.parametrize("side", [-1, 1])
def test_goal_event_once_with_side(side: int) -> None:
    ph = Physics(0)
    ph.place_ball(side * 7.0, 0.4, vx=side * 5.0)
    events = run(ph, 3.0)
    goals = [e for e in events if e.kind == "goal"]
    assert len(goals) == 1 and goals[0].side == side
    assert goals[0].y == pytest.approx(0.4, abs=0.01)
    assert not [e for e in events if e.kind == "out"]
    # the net stopped the ball inside the goal
    hl = FIELD.half_length
    assert hl < abs(ph.ball_pos[0]) < hl + FIELD.goal_depth
    assert abs(ph.ball_pos[1]) < FIELD.goal_width / 2
    assert np.linalg.norm(ph.ball_vel) < 0.2


def test_ball_stopped_by_net_bounces_little() -> None:
    ph = Physics(0)
    ph.place_ball(8.0, -0.3, vx=7.0, vy=0.5)
    max_back = 0.0
    for _ in range(60):
        ph.step(DT)
        assert ph.ball_pos[0] <= FIELD.half_length + FIELD.goal_depth - BALL.radius + 1e-9
        assert abs(ph.ball_pos[1]) <= FIELD.goal_width / 2 - BALL.radius + 1e-9
        max_back = max(max_back, -float(ph.ball_vel[0]))
    assert max_back < 1.0  # 7 m/s into the net, less than 1 m/s back out


def test_ball_over_touch_line_is_out_once() -> None:
    ph = Physics(0)
    ph.place_ball(2.0, 5.0, vx=0.3, vy=2.0)
    events = run(ph, 3.0)
    outs = [e for e in events if e.kind == "out"]
    assert len(outs) == 1
    assert outs[0].side == 0 and outs[0].info == "touch_line"
    assert outs[0].y == pytest.approx(FIELD.half_width + FIELD.line_width / 2 + BALL.radius)
    assert 2.0 < outs[0].x < 2.5
    # the ball stopped at the border wall
    assert ph.ball_pos[1] <= FIELD.half_width + FIELD.border - BALL.radius + 1e-9


def test_ball_over_goal_line_beside_goal_and_over_crossbar_is_out() -> None:
    ph = Physics(0)
    ph.place_ball(-7.0, 3.0, vx=-3.0)
    outs = [e for e in run(ph, 3.0) if e.kind in ("out", "goal")]
    assert [(e.kind, e.side, e.info) for e in outs] == [("out", -1, "goal_line")]
    ph = Physics(0)
    ph.place_ball(7.0, 0.0, z=1.3, vx=6.0, vz=1.0)  # well over the bar
    evs = [e for e in run(ph, 2.0) if e.kind in ("out", "goal")]
    assert [(e.kind, e.side) for e in evs] == [("out", 1)]


def test_ball_hits_post_and_bounces() -> None:
    px, py = FIELD.posts()[3]  # (+9, +1.0625)
    ph = Physics(0)
    ph.place_ball(7.0, py, vx=4.0)
    events = run(ph, 1.0)
    posts = [e for e in events if e.kind == "post"]
    assert len(posts) == 1 and posts[0].side == 1 and posts[0].info == "post"
    assert ph.ball_vel[0] < -1.5  # came back
    assert ph.ball_pos[0] < px - BALL.radius - FIELD.post_radius


def test_ball_hits_crossbar_from_the_front() -> None:
    ph = Physics(0)
    zc = FIELD.goal_height + FIELD.post_radius  # height of the bar's axis
    ph.place_ball(8.5, 0.0, z=zc - BALL.radius + 0.03, vx=5.0, vz=0.5)
    events = []
    for _ in range(30):
        events += ph.step(DT)
        if any(e.kind == "post" for e in events):
            break
    assert [e.info for e in events if e.kind == "post"] == ["crossbar"]
    assert ph.ball_vel[0] < 0.0


# ----------------------------------------------------------------------------------------------
# robot collisions


def test_robots_do_not_overlap_and_exchange_momentum() -> None:
    ph = Physics(2)
    ph.place_robot(0, -1.0, 0.0, 0.0)
    ph.place_robot(1, 1.0, 0.05, math.pi)
    ph.set_command(0, speed_cmd(ph, 2.0, 0.0, 0.0))
    ph.set_command(1, RobotCommand())  # stands
    min_d = 10.0
    for _ in range(60):
        ph.step(DT)
        min_d = min(min_d, math.hypot(*(ph.pose[0, :2] - ph.pose[1, :2])))
    assert min_d > 2 * ROBOT.radius - 0.005
    assert ph.pose[1, 0] > 1.2  # pushed away


def test_robots_cannot_enter_the_goal() -> None:
    hl, gw, gd = FIELD.half_length, FIELD.goal_width, FIELD.goal_depth
    y_box = gw / 2 + 2 * FIELD.post_radius
    starts = [((7.5, 0.0), (2.0, 0.0)), ((7.5, 0.4), (2.0, 0.3)), ((9.75, 2.5), (0.0, -2.0)),
              ((9.3, -2.5), (0.0, 2.0)), ((9.75, 0.5), (-2.0, 0.0))]
    for (x, y), (vx, vy) in starts:
        ph = Physics(1)
        ph.place_robot(0, x, y, 0.0)
        ph.set_command(0, speed_cmd(ph, vx, vy, 0.0))
        for _ in range(60):
            ph.step(DT)
            rx, ry = ph.pose[0, :2]
            qx = min(max(rx, hl), hl + gd)
            qy = min(max(ry, -y_box), y_box)
            assert math.hypot(rx - qx, ry - qy) > ROBOT.radius - 0.005, (x, y, rx, ry)
            assert abs(rx) <= hl + FIELD.border - ROBOT.radius + 1e-9
            assert abs(ry) <= FIELD.half_width + FIELD.border - ROBOT.radius + 1e-9
    # a goalkeeper can stand on its goal line in front of the goal; one placed into the goal is pushed out
    ph = Physics(1)
    ph.place_robot(0, -hl + ROBOT.radius, 0.3, 0.0)
    run(ph, 0.5)
    assert ph.pose[0, 0] == pytest.approx(-hl + ROBOT.radius, abs=1e-6)
    ph.place_robot(0, -hl + 0.1, 0.0, 0.0)
    ph.step(DT)
    assert ph.pose[0, 0] == pytest.approx(-hl + ROBOT.radius, abs=0.01)


def test_disabled_robot_is_off_the_field() -> None:
    ph = Physics(2)
    ph.place_robot(0, 0.0, 0.0, 0.0)
    ph.place_robot(1, 1.0, 0.0, 0.0)
    ph.enabled[1] = False
    ph.set_command(0, speed_cmd(ph, 1.5, 0.0, 0.0))
    ph.set_command(1, speed_cmd(ph, 1.0, 1.0, 1.0))
    run(ph, 2.0)
    assert ph.pose[0, 0] > 2.0  # drove through where robot 1 is
    assert tuple(ph.pose[1]) == (1.0, 0.0, 0.0)


def test_touch_events_once_per_contact() -> None:
    ph = Physics(1)
    ph.place_robot(0, 0.0, 0.0, 0.0)
    ph.place_ball(-2.0, 0.02, vx=1.5)  # rolls into the robot's back
    events = run(ph, 3.0)
    touches = [e for e in events if e.kind == "touch"]
    assert len(touches) == 1 and touches[0].robot == 0
    assert ph.last_touch == 0
    assert ph.ball_pos[0] < -0.5  # bounced off and rolled back


# ----------------------------------------------------------------------------------------------
# dribbling


def test_dribbling_keeps_ball_during_gentle_drive() -> None:
    ph = _robot_with_ball(0.0)
    events = []
    v = 0.0
    for k in range(round(4.0 / DT)):
        v = min(1.2, v + 0.8 * DT)
        omega = 0.4 if k > 45 else 0.0
        ph.set_command(0, speed_cmd(ph, v, 0.0, omega, dribbler=True))
        events += ph.step(DT)
        mx, my = mouth_point(ph, 0)
        assert math.hypot(ph.ball_pos[0] - mx, ph.ball_pos[1] - my) < 0.06
    assert ph.ball_in_mouth(0)
    assert ph.pose[0, 0] > 2.5
    assert len([e for e in events if e.kind == "touch"]) <= 1


def test_ball_lost_on_violent_turn_and_without_dribbler() -> None:
    ph = _robot_with_ball(0.0)
    ph.set_command(0, speed_cmd(ph, 0.3, 0.0, 0.0))
    run(ph, 0.5)
    assert ph.ball_in_mouth(0)
    ph.set_command(0, speed_cmd(ph, 0.3, 0.0, 8.0))
    run(ph, 1.5)
    mx, my = mouth_point(ph, 0)
    assert math.hypot(ph.ball_pos[0] - mx, ph.ball_pos[1] - my) > 0.3
    # a gentle curve loses the ball without the fingers, though not with them
    for drib, lost in ((True, False), (False, True)):
        ph = _robot_with_ball(0.0)
        v = 0.0
        for k in range(round(4.0 / DT)):
            v = min(1.2, v + 0.8 * DT)
            ph.set_command(0, speed_cmd(ph, v, 0.0, 0.5 if k > 45 else 0.0, dribbler=drib))
            ph.step(DT)
        mx, my = mouth_point(ph, 0)
        assert (math.hypot(ph.ball_pos[0] - mx, ph.ball_pos[1] - my) > 0.1) == lost


def test_dribbled_ball_lost_when_reversing_fast() -> None:
    ph = _robot_with_ball(0.0)
    ph.set_command(0, speed_cmd(ph, -1.5, 0.0, 0.0))
    run(ph, 1.5)
    mx, my = mouth_point(ph, 0)
    assert math.hypot(ph.ball_pos[0] - mx, ph.ball_pos[1] - my) > 0.3


# ----------------------------------------------------------------------------------------------
# determinism


def _scenario(seed: int) -> Physics:
    ph = Physics(4, rng=np.random.default_rng(seed))
    for i in range(4):
        ph.place_robot(i, -3.0 + 2.0 * i, 0.5 * i, 0.3 * i)
    x, y = mouth_point(ph, 0)
    ph.place_ball(x, y)
    for k in range(60):
        for i in range(4):
            ph.set_command(i, speed_cmd(ph, 1.0, 0.3 * (i - 1), 0.5 * math.sin(0.1 * k + i),
                                        kick="chip" if k == 10 and i == 0 else "none", kick_speed=6.0))
        ph.step(DT)
    return ph


def test_deterministic_given_seed() -> None:
    a, b, c = _scenario(5), _scenario(5), _scenario(6)
    for name in ("pose", "vel", "wheel_angle", "wheel_speed", "current", "voltage", "ball_pos", "ball_vel"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert not np.array_equal(a.ball_pos, c.ball_pos)  # the kick noise comes from the rng

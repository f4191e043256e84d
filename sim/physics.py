"""Rigid-body physics of the simulated field: robots with DC-motor wheels, the ball, goals, walls
(paper 2.2 for the hardware: three-wheel holonomic drive, kicker, ball guiding fingers; 3.1 for
the motor board the drivers talk to).

Everything is in the GLOBAL frame (origin at the centre spot, x along the length, y across,
counter-clockwise angles). Robot state is held in numpy arrays of shape (N, ...) and stepped
vectorised; the single ball is stepped with plain floats, against only the robots and goal parts
that a per-frame broad phase found near it.

Conventions:

- `pose[i] = (x, y, phi)`, `vel[i] = (vx, vy, omega)` with (vx, vy) in the global frame.
- `ball_pos = (x, y, z)` where **z is the height of the ball's lowest point above the floor**
  (0 = on the floor; the centre is at z + BallSpec.radius).
- Wheel i of a robot is the one of `RobotSpec.wheel_angles[i]`; positive wheel speed drives the
  robot along that wheel's drive direction (see `shared.kinematics`).
- A robot is a cylinder of `RobotSpec.radius` and `height`; towards the ball its front is cut flat
  (the mouth): the face lies at `mouth_distance - ball radius` ahead of the centre, so that a ball
  resting against it has its centre `mouth_distance` ahead (a D-shaped footprint). Against other
  robots, posts, goals and walls the full cylinder counts.
- A line is "fully crossed" when the whole ball is beyond the whole (line_width wide) marking:
  its centre is more than half the line width plus the ball radius beyond the line's centre.

Model per substep (frame of 1/30 s split into `PhysicsParams.substeps`):

1. motor board: in "speed" mode a PI(D) per wheel turns the set point into a voltage, clipped
   to +-v_max (conditional integration against wind-up); in "voltage" mode the command is the
   voltage;
2. motor: I = clip((V - k G w) / R, +-i_max); wheel torque k G I, viscous and (smoothed) coulomb
   friction;
3. traction at each wheel's contact: F = slip_stiffness * (r w - ground speed of the contact
   point along the drive direction), saturated at mu m g / 3. The wheel speeds, the body
   velocity and F are solved together semi-implicitly (backward Euler on the linear part, the
   matrices pre-inverted per current-limit pattern), so the stiff contact is stable at any
   command; saturation makes wheels slip;
4. body: force and torque of the three contacts (rollers make the sideways direction free);
5. collisions: robot-robot (impulse + separation), robot vs posts, goal boxes and border wall;
6. kicker, dribbling fingers, ball flight/bounce/rolling, ball vs robots, posts, crossbars,
   nets and walls; touch, kick, post, goal and out events at substep resolution.
"""

from __future__ import annotations

import logging
import math
import time as _time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from shared.geometry import BALL, FIELD, ROBOT, BallSpec, FieldGeometry, RobotSpec, wrap_angle
from shared.kinematics import HolonomicKinematics

log = logging.getLogger(__name__)

KICK_KINDS = ("none", "flat", "chip")
MOTOR_MODES = ("speed", "voltage")
EVENT_KINDS = ("touch", "kick", "goal", "out", "post")


@dataclass(frozen=True)
class MotorParams:
    """One DC motor + gearbox per wheel, and the motor board's speed controller.

    Values are those of a 24 V, ~90 W class motor with an 8:1 gear: k G = 0.26 V s/rad at the
    wheel gives a no-load wheel speed of ~89 rad/s at 24 V (`no_load_speed()`), i.e. 3.56 m/s
    of wheel surface speed, so the robot reaches 3 m/s in its weakest direction (a wheel's own
    drive direction) and ~4.1 m/s in the strongest. The controller's current limit gives a wheel
    force of k G i_max / r = 65 N, more than the traction limit mu m g / 3 (59 N for 30 kg and
    mu = 0.6): a hard acceleration makes the wheels slip.
    """

    resistance: float = 0.6  # armature (+ wiring, controller) resistance R, ohm
    torque_constant: float = 0.0325  # k, Nm/A = V s/rad (motor side)
    gear_ratio: float = 8.0  # G, motor turns per wheel turn
    v_max: float = 24.0  # supply voltage limit, V
    i_max: float = 10.0  # current limit of the motor controller, A
    inertia: float = 7.0e-4  # rotor (times G^2) + gear + omni wheel, seen at the wheel, kg m^2
    viscous_friction: float = 4.0e-3  # at the wheel, Nm s/rad
    coulomb_friction: float = 0.03  # at the wheel, Nm
    coulomb_smoothing: float = 1.0  # rad/s over which coulomb friction ramps in (no chatter at 0)
    # motor board PID for "speed" mode: V = kp e + ki int(e) - kd dw/dt, e = set point - w (rad/s)
    kp: float = 0.6  # V per rad/s
    ki: float = 8.0  # V per rad
    kd: float = 0.0  # V s^2/rad (derivative on the measurement)

    @property
    def kg(self) -> float:
        """Torque per ampere and back-EMF per rad/s, both at the wheel (k G)."""
        return self.torque_constant * self.gear_ratio

    def no_load_speed(self, voltage: float | None = None) -> float:
        """Steady wheel speed (rad/s) of a wheel turning freely at `voltage` (default v_max)."""
        v = self.v_max if voltage is None else voltage
        kg = self.kg
        w = (kg * v / self.resistance - self.coulomb_friction) / (kg * kg / self.resistance + self.viscous_friction)
        return max(w, 0.0)


@dataclass(frozen=True)
class PhysicsParams:
    substeps: int = 4  # a frame (1/30 s) is split into this many integration steps
    gravity: float = 9.81
    # --- robots
    traction_mu: float = 0.6  # wheel-carpet friction coefficient
    slip_stiffness: float = 2000.0  # N per m/s of slip: full traction at ~3 cm/s of slip
    robot_inertia_factor: float = 0.5  # body moment of inertia = factor * m * R^2
    robot_restitution: float = 0.2  # robot-robot bumps
    robot_wall_restitution: float = 0.1  # robot vs posts, goal boxes, border wall
    # --- ball
    ball_rolling_decel: float = 0.4  # m/s^2 on carpet
    ball_floor_restitution: float = 0.6  # vertical speed kept by a bounce
    ball_bounce_friction: float = 0.08  # fraction of horizontal speed lost in a bounce
    ball_min_bounce_speed: float = 0.3  # m/s: a slower vertical landing ends the bouncing
    ball_robot_restitution: float = 0.5
    ball_post_restitution: float = 0.6  # posts and crossbars
    ball_net_restitution: float = 0.1
    ball_net_friction: float = 0.3  # fraction of the tangential speed lost per substep in net contact
    ball_wall_restitution: float = 0.1  # the border wall: the ball stops there
    ball_wall_friction: float = 0.5
    # --- dribbling fingers (spring-damper towards the rest point in the mouth, force-limited)
    dribbler_stiffness: float = 60.0  # N/m
    dribbler_damping: float = 6.0  # N s/m (near critical for the 0.45 kg ball)
    dribbler_max_force: float = 1.2  # N: gentle, ~2.7 m/s^2 on the ball
    dribbler_capture_distance: float = 0.05  # m beyond the rest point at which the fingers still hold
    dribbler_capture_speed: float = 1.5  # m/s: a ball faster than this relative to the mouth escapes
    dribbler_max_backward_speed: float = 0.6  # m/s: driving backwards faster loses the ball
    dribbler_restitution: float = 0.1  # ball bouncing on the face while the fingers are on
    # --- kicker
    kick_reach: float = 0.04  # m beyond the rest point that the kicker plate reaches
    kick_max_height: float = 0.05  # m: a ball whose bottom is higher is not in the mouth
    chip_elevation: float = math.radians(50.0)
    kick_speed_noise: float = 0.02  # relative standard deviation of the kick speed
    kick_angle_noise: float = math.radians(0.5)  # standard deviation of the kick direction, rad
    # --- events
    touch_gap: float = 0.005  # m: a closer ball touches the robot
    touch_release_gap: float = 0.03  # m: the contact has ended once the ball is this far away
    line_hysteresis: float = 0.02  # m: a ball counts as back inside only this far inside the crossing limit


@dataclass
class RobotCommand:
    mode: str = "speed"  # "speed": wheel speed set points (rad/s) for the motor board's PID; "voltage": volts
    wheels: tuple[float, float, float] = (0.0, 0.0, 0.0)
    kick: str = "none"  # "none" | "flat" | "chip": armed for the next step() only, fires at most once
    kick_speed: float = 0.0  # m/s, clipped to RobotSpec.max_kick_speed
    dribbler: bool = True


@dataclass(frozen=True)
class PhysicsEvent:
    kind: str  # "touch", "kick", "goal", "out", "post"
    time: float
    robot: int | None = None  # robot index for touch/kick; for goal/out: last_touch at the crossing
    side: int = 0  # goal/out over a goal line: -1 = the x=-9 line, +1 = the x=+9 line; touch line: 0
    x: float = 0.0  # where the ball crossed the line (ball centre), or where it was
    y: float = 0.0
    info: str = ""  # "flat"/"chip" for a kick, "touch_line"/"goal_line" for out, "post"/"crossbar"


class Physics:
    """The field's rigid-body simulation; see the module docstring for the model."""

    def __init__(
        self,
        n_robots: int,
        field: FieldGeometry = FIELD,
        robot: RobotSpec = ROBOT,
        ball: BallSpec = BALL,
        params: PhysicsParams = PhysicsParams(),
        motor: MotorParams = MotorParams(),
        rng: np.random.Generator | None = None,
    ) -> None:
        if n_robots < 0:
            raise ValueError("n_robots must be >= 0")
        if params.substeps < 1:
            raise ValueError("substeps must be >= 1")
        self.n = n = int(n_robots)
        self.field, self.robot, self.ball, self.params, self.motor = field, robot, ball, params, motor
        # without a generator: a fixed seed, so that a run is reproducible anyway
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.kin = HolonomicKinematics(robot)

        self.time = 0.0
        self.pose = np.zeros((n, 3))
        self.vel = np.zeros((n, 3))
        self.wheel_angle = np.zeros((n, 3))
        self.wheel_speed = np.zeros((n, 3))
        self.mean_wheel_speed = np.zeros((n, 3))  # over the last frame (= encoder delta / frame)
        self.current = np.zeros((n, 3))  # mean over the last frame
        self.voltage = np.zeros((n, 3))  # mean over the last frame
        self.ball_pos = np.array([0.0, 0.0, 0.0])
        self.ball_vel = np.zeros(3)
        self.last_touch: int | None = None
        self.enabled = np.ones(n, dtype=bool)

        # commands
        self._speed_mode = np.ones(n, dtype=bool)
        self._setpoint = np.zeros((n, 3))
        self._vcmd = np.zeros((n, 3))
        self._dribbler = [True] * n
        self._kick: list[tuple[str, float] | None] = [None] * n
        # motor board state
        self._integ = np.zeros((n, 3))
        self._w_prev = np.zeros((n, 3))
        self._sat = np.zeros((n, 3), dtype=bool)  # current limited in the last substep
        # contact / event state
        self._touching = [False] * n
        self._post_contact = False
        self._ball_out = False

        # constants
        m = robot.mass
        self._iz = params.robot_inertia_factor * m * robot.radius**2
        self._A = robot.wheel_radius * self.kin.matrix  # (3,3): robot-frame motion -> contact speed
        self._minv = np.array([1.0 / m, 1.0 / m, 1.0 / self._iz])
        self._k_body = self._A @ np.diag(self._minv) @ self._A.T
        self._fmax = params.traction_mu * m * params.gravity / 3.0
        self._face = robot.mouth_distance - ball.radius
        self._face_half = math.sqrt(max(robot.radius**2 - self._face**2, 0.0))
        self._tan_mouth = math.tan(robot.mouth_half_angle)
        self._mats: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._bits = np.array([1, 2, 4])
        hl, hw = field.half_length, field.half_width
        self._x_cross = hl + field.line_width / 2.0 + ball.radius
        self._y_cross = hw + field.line_width / 2.0 + ball.radius
        self._posts = field.posts()

    # ------------------------------------------------------------------------------------------
    # commands and placement

    def set_command(self, i: int, cmd: RobotCommand) -> None:
        """Apply `cmd` to robot i from the next step on. A kick is armed for that step only."""
        if cmd.mode not in MOTOR_MODES:
            raise ValueError(f"mode: expected one of {MOTOR_MODES}, got {cmd.mode!r}")
        if cmd.kick not in KICK_KINDS:
            raise ValueError(f"kick: expected one of {KICK_KINDS}, got {cmd.kick!r}")
        w = cmd.wheels
        if len(w) != 3 or not all(map(math.isfinite, w)):
            raise ValueError("wheels: expected 3 finite numbers")
        speed = cmd.mode == "speed"
        if speed != bool(self._speed_mode[i]):
            self._integ[i] = 0.0  # the PID starts afresh when the board changes mode
        self._speed_mode[i] = speed
        if speed:
            self._setpoint[i] = w
        else:
            vm = self.motor.v_max
            self._vcmd[i] = [min(max(float(v), -vm), vm) for v in w]
        self._dribbler[i] = bool(cmd.dribbler)
        if cmd.kick != "none":
            ks = min(max(float(cmd.kick_speed), 0.0), self.robot.max_kick_speed)
            self._kick[i] = (cmd.kick, ks)
        else:
            self._kick[i] = None

    def place_robot(self, i: int, x: float, y: float, phi: float) -> None:
        """Teleport robot i; velocities, wheel speeds and the motor board's integrators are zeroed."""
        self.pose[i] = (x, y, wrap_angle(phi))
        self.vel[i] = 0.0
        self.wheel_speed[i] = 0.0
        self.mean_wheel_speed[i] = 0.0
        self.current[i] = 0.0
        self._integ[i] = 0.0
        self._w_prev[i] = 0.0
        self._sat[i] = False
        self._touching[i] = False

    def place_ball(
        self, x: float, y: float, z: float | None = None, vx: float = 0.0, vy: float = 0.0, vz: float = 0.0
    ) -> None:
        """Put the ball at (x, y), its lowest point z above the floor (default 0), with a velocity."""
        self.ball_pos[:] = (x, y, 0.0 if z is None else max(float(z), 0.0))
        self.ball_vel[:] = (vx, vy, vz)
        self._ball_out = abs(x) > self._x_cross or abs(y) > self._y_cross
        self._post_contact = False
        self._touching = [False] * self.n

    # ------------------------------------------------------------------------------------------
    # queries

    def robot_velocity(self, i: int) -> tuple[float, float, float]:
        """Robot i's velocity in its own frame (forward, left, omega)."""
        c, s = math.cos(self.pose[i, 2]), math.sin(self.pose[i, 2])
        vx, vy, om = self.vel[i].tolist()
        return c * vx + s * vy, -s * vx + c * vy, om

    def ball_in_mouth(self, i: int) -> bool:
        """Whether the ball rests against robot i's front, within the kicker's reach."""
        if not self.enabled[i]:
            return False
        x, y, phi = self.pose[i].tolist()
        bx, by, bz = self.ball_pos.tolist()
        return self._in_mouth(x, y, math.cos(phi), math.sin(phi), bx, by, bz)

    def ball_holders(self) -> Iterator[int]:
        """The robots that have the ball in the mouth (`ball_in_mouth`), lazily: the state is
        read when the first is asked for."""
        bx, by, bz = self.ball_pos.tolist()
        enabled = self.enabled.tolist()
        for i, (x, y, phi) in enumerate(self.pose.tolist()):
            if enabled[i] and self._in_mouth(x, y, math.cos(phi), math.sin(phi), bx, by, bz):
                yield i

    def _in_mouth(self, x: float, y: float, c: float, s: float, bx: float, by: float, bz: float) -> bool:
        if bz > self.params.kick_max_height:
            return False
        dx, dy = bx - x, by - y
        px, py = c * dx + s * dy, -s * dx + c * dy
        md = self.robot.mouth_distance
        return md - 0.02 <= px <= md + self.params.kick_reach and abs(py) <= px * self._tan_mouth

    # ------------------------------------------------------------------------------------------
    # stepping

    def _matrices(self, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per current-limit pattern (bit i set: wheel i's current saturated): the traction solve
        matrix, and the implicit wheel inertia for unsaturated / saturated wheels."""
        got = self._mats.get(h)
        if got is not None:
            return got
        mp, ps = self.motor, self.params
        r = self.robot.wheel_radius
        damp = mp.kg**2 / mp.resistance  # back-EMF damping of a wheel whose current is not limited
        jp_free = mp.inertia + h * (mp.viscous_friction + damp)
        jp_sat = mp.inertia + h * mp.viscous_friction
        mats = np.empty((8, 3, 3))
        for pattern in range(8):
            jp = np.array([jp_sat if pattern >> k & 1 else jp_free for k in range(3)])
            kk = np.diag(r * r / jp) + self._k_body
            mats[pattern] = np.linalg.inv(np.eye(3) + h * ps.slip_stiffness * kk) * ps.slip_stiffness
        # the motor board's PID is explicit: check that it is stable on a freely spinning wheel
        growth = abs(1.0 - h * mp.kg / mp.resistance * mp.kp / mp.inertia) / (jp_free / mp.inertia)
        if growth >= 1.0:
            log.warning("substep %.4f s too long for the motor board's PID (kp %.2f): use more substeps", h, mp.kp)
        got = (mats, np.full(3, jp_free), np.full(3, jp_sat))
        self._mats[h] = got
        return got

    def step(self, frame_dt: float = 1.0 / 30.0) -> list[PhysicsEvent]:
        """Advance by one frame; returns the events of the frame in time order."""
        if frame_dt <= 0.0:
            return []
        ps, mp, rs = self.params, self.motor, self.robot
        nsub = ps.substeps
        h = frame_dt / nsub
        mats, jp_free, jp_sat = self._matrices(h)
        n = self.n
        events: list[PhysicsEvent] = []

        enabled = self.enabled
        all_on = bool(enabled.all())
        if not all_on:
            off = ~enabled
            saved = (self.pose[off].copy(), self.vel[off].copy(), self.wheel_angle[off].copy(),
                     self.wheel_speed[off].copy(), self._integ[off].copy(), self._w_prev[off].copy())
        active = [i for i in range(n) if enabled[i]]

        # ---- per-frame broad phase
        pose, vel = self.pose, self.vel
        bx, by, bz = (float(v) for v in self.ball_pos)
        bvx, bvy, bvz = (float(v) for v in self.ball_vel)
        armed = [i for i in active if self._kick[i] is not None]
        r_rob, r_ball = rs.radius, self.ball.radius
        vmax = 0.0
        if active:
            sp = np.hypot(vel[:, 0], vel[:, 1]) + np.abs(vel[:, 2]) * r_rob
            vmax = float(sp[enabled].max())
        grow = frame_dt * (3.0 * vmax + 1.0) + 0.05  # motion bound within the frame (+ bumps)
        vball = math.sqrt(bvx * bvx + bvy * bvy + bvz * bvz) + (rs.max_kick_speed + vmax if armed else 0.0)
        if active:
            act = np.asarray(active)
            d_ball = np.hypot(pose[act, 0] - bx, pose[act, 1] - by)
            # robots the ball may reach within the frame (+0.3 m: the dribbler's and kicker's reach, slack)
            near = d_ball < r_rob + r_ball + grow + frame_dt * (vball + 2.0 * vmax) + 0.3
            ball_cands = act[near].tolist()
            fx_lim = self.field.half_length + self.field.border - r_rob - grow
            fy_lim = self.field.half_width + self.field.border - r_rob - grow
            gx_lim = self.field.half_length - r_rob - self.field.post_radius - grow
            gy_lim = self.field.goal_width / 2.0 + 2.0 * self.field.post_radius + r_rob + grow
            ax, ay = np.abs(pose[act, 0]), np.abs(pose[act, 1])
            wall_c = (ax > fx_lim) | (ay > fy_lim) | ((ax > gx_lim) & (ay < gy_lim))
            static_cands = act[wall_c].tolist()
            pair_cands: list[tuple[int, int]] = []
            if len(active) > 1:
                dx = pose[act, 0][:, None] - pose[act, 0][None, :]
                dy = pose[act, 1][:, None] - pose[act, 1][None, :]
                close = np.hypot(dx, dy) < 2.0 * r_rob + 2.0 * grow
                ii, jj = np.nonzero(np.triu(close, 1))
                pair_cands = [(active[a], active[b]) for a, b in zip(ii.tolist(), jj.tolist())]
        else:
            ball_cands, static_cands, pair_cands = [], [], []
        for i in range(n):
            if self._touching[i] and i not in ball_cands:
                self._touching[i] = False

        # ---- per-frame constants of the robots' dynamics
        kg, res, imax, vm = mp.kg, mp.resistance, mp.i_max, mp.v_max
        jw, tc, ceps = mp.inertia, mp.coulomb_friction, mp.coulomb_smoothing
        kp, ki, kd = mp.kp, mp.ki, mp.kd
        speed_mode = self._speed_mode[:, None]
        any_speed = bool(self._speed_mode.any())
        setpoint, vcmd = self._setpoint, self._vcmd
        A = self._A
        a0, a1, a2 = A[:, 0], A[:, 1], A[:, 2]
        rw = rs.wheel_radius
        fmax = self._fmax
        hm, hi = h / rs.mass, h / self._iz
        bits = self._bits
        w = self.wheel_speed
        acc_i = np.zeros((n, 3))
        acc_v = np.zeros((n, 3))
        angle0 = self.wheel_angle.copy()
        v_lim = vm / ki if ki > 0 else np.inf

        ball_state = [bx, by, bz, bvx, bvy, bvz]
        sat = self._sat
        for k in range(nsub):
            t = self.time + (k + 1) * h
            if n:
                # motor board
                if any_speed:
                    e = setpoint - w
                    integ_new = self._integ + e * h
                    vu = kp * e + ki * integ_new
                    if kd:
                        vu = vu - kd * (w - self._w_prev) / h
                    v_pid = np.minimum(np.maximum(vu, -vm), vm)
                    # conditional integration: not while the voltage or the current is at its limit
                    ok = ((v_pid == vu) & ~sat) | (np.abs(integ_new) < np.abs(self._integ))
                    self._integ = np.minimum(np.maximum(np.where(ok, integ_new, self._integ), -v_lim), v_lim)
                    volt = np.where(speed_mode, v_pid, vcmd)
                else:
                    volt = vcmd
                self._w_prev = w
                # motor currents: limited ones give constant torque, the others are implicit in w
                iu = (volt - kg * w) / res
                cur = np.minimum(np.maximum(iu, -imax), imax)
                sat = cur != iu
                tau = np.where(sat, kg * cur, (kg / res) * volt)
                tau -= tc * np.minimum(np.maximum(w * (1.0 / ceps), -1.0), 1.0)
                jp = np.where(sat, jp_sat, jp_free)
                w_free = (jw * w + h * tau) / jp
                # traction, solved with the wheels and the body semi-implicitly
                phi = pose[:, 2]
                c, s = np.cos(phi), np.sin(phi)
                vx, vy, om = vel[:, 0], vel[:, 1], vel[:, 2]
                vxr = c * vx + s * vy
                vyr = c * vy - s * vx
                u = vxr[:, None] * a0 + vyr[:, None] * a1 + om[:, None] * a2
                slip = rw * w_free - u
                f = (mats[sat @ bits] @ slip[:, :, None])[:, :, 0]
                f = np.minimum(np.maximum(f, -fmax), fmax)
                w = w_free - (h * rw) * f / jp
                fr = f @ A
                fxr, fyr = fr[:, 0], fr[:, 1]
                vel[:, 0] += hm * (c * fxr - s * fyr)
                vel[:, 1] += hm * (s * fxr + c * fyr)
                vel[:, 2] += hi * fr[:, 2]
                pose += h * vel
                self.wheel_angle += h * w
                acc_i += cur
                acc_v += volt
                # robot collisions
                if pair_cands:
                    self._robot_pairs(pair_cands)
                if static_cands:
                    self._robot_static(static_cands)
            # ball
            self._ball_substep(h, t, ball_state, ball_cands, armed, events)

        self.wheel_speed = w
        self._sat = sat
        self.mean_wheel_speed = (self.wheel_angle - angle0) / frame_dt
        self.current = acc_i / nsub
        self.voltage = acc_v / nsub
        pose[:, 2] = (pose[:, 2] + math.pi) % (2.0 * math.pi) - math.pi
        if not all_on:
            off = ~enabled
            (self.pose[off], self.vel[off], self.wheel_angle[off], self.wheel_speed[off],
             self._integ[off], self._w_prev[off]) = saved
            self.mean_wheel_speed[off] = 0.0
            self.current[off] = 0.0
            self.voltage[off] = 0.0
        for i in armed:
            self._kick[i] = None  # a kick command lasts one step
        self.ball_pos[:] = ball_state[0:3]
        self.ball_vel[:] = ball_state[3:6]
        self.time += frame_dt
        return events

    # ------------------------------------------------------------------------------------------
    # robot collisions

    def _robot_pairs(self, pairs: list[tuple[int, int]]) -> None:
        pose, vel = self.pose, self.vel
        d0 = 2.0 * self.robot.radius
        e = self.params.robot_restitution
        for i, j in pairs:
            xi, yi, _ = pose[i].tolist()
            xj, yj, _ = pose[j].tolist()
            dx, dy = xj - xi, yj - yi
            d2 = dx * dx + dy * dy
            if d2 >= d0 * d0:
                continue
            d = math.sqrt(d2)
            if d < 1e-9:
                nx, ny, d = 1.0, 0.0, 0.0
            else:
                nx, ny = dx / d, dy / d
            corr = 0.5 * (d0 - d)
            pose[i, 0] = xi - nx * corr
            pose[i, 1] = yi - ny * corr
            pose[j, 0] = xj + nx * corr
            pose[j, 1] = yj + ny * corr
            vxi, vyi, _ = vel[i].tolist()
            vxj, vyj, _ = vel[j].tolist()
            vn = (vxj - vxi) * nx + (vyj - vyi) * ny
            if vn < 0.0:  # approaching: equal masses, impulse along the normal
                jn = -0.5 * (1.0 + e) * vn
                vel[i, 0] = vxi - jn * nx
                vel[i, 1] = vyi - jn * ny
                vel[j, 0] = vxj + jn * nx
                vel[j, 1] = vyj + jn * ny

    def _robot_static(self, cands: list[int]) -> None:
        """Robots vs the border wall, the goal boxes (solid from all sides) and the posts."""
        fd = self.field
        pose, vel = self.pose, self.vel
        rr = self.robot.radius
        e = self.params.robot_wall_restitution
        xw = fd.half_length + fd.border - rr
        yw = fd.half_width + fd.border - rr
        hl = fd.half_length
        gy = fd.goal_width / 2.0 + 2.0 * fd.post_radius
        rp = fd.post_radius
        for i in cands:
            x, y, _ = pose[i].tolist()
            vx, vy, _ = vel[i].tolist()
            # goal boxes (the posts are inside their y extent) and the posts' fronts
            for sgn in (-1.0, 1.0):
                if x * sgn < hl - rr - rp - 0.01 or abs(y) > gy + rr:
                    continue
                x0, x1 = (hl, hl + fd.goal_depth) if sgn > 0 else (-hl - fd.goal_depth, -hl)
                x, y, vx, vy = _circle_out_of_box(x, y, vx, vy, rr, x0, x1, -gy, gy, e)
                for px, py in self._posts:
                    if px * sgn > 0:
                        x, y, vx, vy = _circle_out_of_circle(x, y, vx, vy, rr + rp, px, py, e)
            # border wall
            if x > xw:
                x = xw
                if vx > 0.0:
                    vx = -e * vx
            elif x < -xw:
                x = -xw
                if vx < 0.0:
                    vx = -e * vx
            if y > yw:
                y = yw
                if vy > 0.0:
                    vy = -e * vy
            elif y < -yw:
                y = -yw
                if vy < 0.0:
                    vy = -e * vy
            pose[i, 0] = x
            pose[i, 1] = y
            vel[i, 0] = vx
            vel[i, 1] = vy

    # ------------------------------------------------------------------------------------------
    # ball

    def _ball_substep(
        self, h: float, t: float, st: list[float], cands: list[int], armed: list[int], events: list[PhysicsEvent]
    ) -> None:
        ps, fd = self.params, self.field
        rb = self.ball.radius
        x, y, z, vx, vy, vz = st
        pose, vel = self.pose, self.vel

        # kicker and dribbling fingers act on the ball before it moves
        for i in cands:
            rx, ry, phi = pose[i].tolist()
            c, s = math.cos(phi), math.sin(phi)
            kick = self._kick[i] if i in armed else None
            if kick is not None and self._in_mouth(rx, ry, c, s, x, y, z):
                kind, ks = kick
                self._kick[i] = None
                if ps.kick_speed_noise > 0.0 or ps.kick_angle_noise > 0.0:
                    ks *= 1.0 + ps.kick_speed_noise * float(self.rng.standard_normal())
                    da = ps.kick_angle_noise * float(self.rng.standard_normal())
                    c, s = math.cos(phi + da), math.sin(phi + da)
                ks = max(ks, 0.0)
                rvx, rvy, _ = vel[i].tolist()
                if kind == "chip":
                    el = ps.chip_elevation
                    hor, vz = ks * math.cos(el), ks * math.sin(el)
                else:
                    hor = ks
                vx, vy = rvx + hor * c, rvy + hor * s
                self.last_touch = i
                events.append(PhysicsEvent("kick", t, robot=i, x=x, y=y, info=kind))
                log.debug("robot %d kicks %s at %.2f m/s", i, kind, ks)
                continue
            if self._dribbler[i] and z <= ps.kick_max_height:
                vx, vy = self._dribble(i, rx, ry, c, s, x, y, vx, vy, h)

        # flight, bounces, rolling
        z_before = z
        if z <= 0.0 and vz <= 0.0:
            z, vz = 0.0, 0.0
            sp = math.hypot(vx, vy)
            if sp > 0.0:
                dv = ps.ball_rolling_decel * h
                if sp <= dv:
                    vx = vy = 0.0
                else:
                    fac = (sp - dv) / sp
                    vx *= fac
                    vy *= fac
        else:
            vz -= ps.gravity * h
            z += vz * h
            if z < 0.0:
                z = 0.0
                if vz < 0.0:
                    vz = -vz * ps.ball_floor_restitution
                    keep = 1.0 - ps.ball_bounce_friction
                    vx *= keep
                    vy *= keep
                    if vz < ps.ball_min_bounce_speed:
                        vz = 0.0
        x_before, y_before = x, y
        x += vx * h
        y += vy * h

        # robots
        for i in cands:
            x, y, z, vx, vy, vz = self._ball_robot(i, x, y, z, vx, vy, vz, z_before, t, events)

        # goals: posts, crossbars, nets
        hl = fd.half_length
        if abs(x) > hl - 0.5:
            x, y, z, vx, vy, vz = self._ball_goal(x, y, z, vx, vy, vz, t, events)
        elif self._post_contact:
            self._post_contact = False

        # border wall: the ball stops there
        xw = hl + fd.border - rb
        yw = fd.half_width + fd.border - rb
        ew, kw = ps.ball_wall_restitution, 1.0 - ps.ball_wall_friction
        if abs(x) > xw:
            x = math.copysign(xw, x)
            if vx * x > 0.0:
                vx, vy, vz = -ew * vx, kw * vy, kw * vz
        if abs(y) > yw:
            y = math.copysign(yw, y)
            if vy * y > 0.0:
                vx, vy, vz = kw * vx, -ew * vy, kw * vz

        self._lines(x_before, y_before, z_before, x, y, z, t, events)
        st[:] = (x, y, z, vx, vy, vz)

    def _dribble(
        self, i: int, rx: float, ry: float, c: float, s: float, x: float, y: float, vx: float, vy: float, h: float
    ) -> tuple[float, float]:
        """Dribbling fingers: a force-limited spring-damper holding the ball at the mouth's rest point."""
        ps = self.params
        md = self.robot.mouth_distance
        dx, dy = x - rx, y - ry
        px, py = c * dx + s * dy, -s * dx + c * dy
        if not (md - 0.02 <= px <= md + ps.dribbler_capture_distance and abs(py) <= px * self._tan_mouth):
            return vx, vy
        rvx, rvy, om = self.vel[i].tolist()
        if c * rvx + s * rvy < -ps.dribbler_max_backward_speed:
            return vx, vy
        # velocity of the rest point and of the ball relative to it, robot frame
        mvx, mvy = rvx - om * md * s, rvy + om * md * c
        ux, uy = vx - mvx, vy - mvy
        uf, ul = c * ux + s * uy, -s * ux + c * uy
        if uf * uf + ul * ul > ps.dribbler_capture_speed**2:
            return vx, vy
        ff = -ps.dribbler_stiffness * (px - md) - ps.dribbler_damping * uf
        fl = -ps.dribbler_stiffness * py - ps.dribbler_damping * ul
        fm = math.hypot(ff, fl)
        if fm > ps.dribbler_max_force:
            ff *= ps.dribbler_max_force / fm
            fl *= ps.dribbler_max_force / fm
        a = h / self.ball.mass
        return vx + a * (c * ff - s * fl), vy + a * (s * ff + c * fl)

    def _ball_robot(
        self, i: int, x: float, y: float, z: float, vx: float, vy: float, vz: float,
        z_before: float, t: float, events: list[PhysicsEvent],
    ) -> tuple[float, float, float, float, float, float]:
        rs, ps = self.robot, self.params
        rb = self.ball.radius
        rx, ry, phi = self.pose[i].tolist()
        if z >= rs.height:
            if self._touching[i]:
                self._touching[i] = False
            return x, y, z, vx, vy, vz
        c, s = math.cos(phi), math.sin(phi)
        dx, dy = x - rx, y - ry
        px, py = c * dx + s * dy, -s * dx + c * dy
        rr = rs.radius
        # landing on the robot's top
        if z_before >= rs.height and px * px + py * py < rr * rr:
            z = rs.height
            if vz < 0.0:
                vz = -vz * ps.ball_robot_restitution
            self._touch(i, t, x, y, events)
            return x, y, z, vx, vy, vz
        # closest point of the D-shaped footprint (robot frame), normal and depth of the contact
        f, hc = self._face, self._face_half
        dist = math.hypot(px, py)
        in_face = px > f and abs(py) <= hc
        if px <= f and dist < rr:  # centre inside the body (only after a teleport): shortest way out
            if px > 0.0 and abs(py) <= hc and f - px < rr - dist:
                qx, qy, lnx, lny, gap = f, py, 1.0, 0.0, px - f - rb
                in_face = True
            else:
                lnx, lny = (px / dist, py / dist) if dist > 1e-9 else (1.0, 0.0)
                qx, qy, gap = rr * lnx, rr * lny, dist - rr - rb
        else:
            if in_face:
                qx, qy = f, py
            elif px <= f or rr * px <= f * dist:
                qx, qy = rr * px / dist, rr * py / dist
            else:
                qx, qy = f, math.copysign(hc, py)
            gx, gy = px - qx, py - qy
            gd = math.hypot(gx, gy)
            lnx, lny = (gx / gd, gy / gd) if gd > 1e-12 else (1.0, 0.0)
            gap = gd - rb
        if gap >= ps.touch_gap:
            if self._touching[i] and gap > ps.touch_release_gap:
                self._touching[i] = False
            return x, y, z, vx, vy, vz
        nx, ny = c * lnx - s * lny, s * lnx + c * lny
        cx, cy = c * qx - s * qy, s * qx + c * qy
        if gap < 0.0:
            x -= nx * gap
            y -= ny * gap
        rvx, rvy, om = self.vel[i].tolist()
        pvx, pvy = rvx - om * cy, rvy + om * cx
        vn = (vx - pvx) * nx + (vy - pvy) * ny
        if vn < 0.0:
            e = ps.ball_robot_restitution
            if in_face and self._dribbler[i]:
                e = ps.dribbler_restitution
            rxn = cx * ny - cy * nx
            mb, mr = self.ball.mass, rs.mass
            jn = -(1.0 + e) * vn / (1.0 / mb + 1.0 / mr + rxn * rxn / self._iz)
            vx += jn * nx / mb
            vy += jn * ny / mb
            self.vel[i, 0] = rvx - jn * nx / mr
            self.vel[i, 1] = rvy - jn * ny / mr
            self.vel[i, 2] = om - jn * rxn / self._iz
        self._touch(i, t, x, y, events)
        return x, y, z, vx, vy, vz

    def _touch(self, i: int, t: float, x: float, y: float, events: list[PhysicsEvent]) -> None:
        if not self._touching[i]:
            self._touching[i] = True
            self.last_touch = i
            events.append(PhysicsEvent("touch", t, robot=i, x=x, y=y))

    def _ball_goal(
        self, x: float, y: float, z: float, vx: float, vy: float, vz: float, t: float, events: list[PhysicsEvent]
    ) -> tuple[float, float, float, float, float, float]:
        """Posts (vertical cylinders), crossbars (horizontal cylinders) and nets (thin walls)."""
        fd, ps = self.field, self.params
        rb = self.ball.radius
        hl, rp = fd.half_length, fd.post_radius
        gw2, gh, gd = fd.goal_width / 2.0, fd.goal_height, fd.goal_depth
        sgn = 1.0 if x > 0.0 else -1.0
        zc = z + rb
        hit = ""
        ep = ps.ball_post_restitution
        # posts
        if z < gh + 2.0 * rp:
            for px, py in self._posts:
                if px * sgn <= 0.0:
                    continue
                dx, dy = x - px, y - py
                d2 = dx * dx + dy * dy
                lim = rb + rp
                if d2 < lim * lim:
                    d = math.sqrt(d2) or 1e-9
                    nx, ny = dx / d, dy / d
                    x, y = px + nx * lim, py + ny * lim
                    vn = vx * nx + vy * ny
                    if vn < 0.0:
                        vx -= (1.0 + ep) * vn * nx
                        vy -= (1.0 + ep) * vn * ny
                    hit = "post"
        # crossbar: axis along y at x = sgn*hl, height gh + rp
        if abs(y) <= gw2 + 2.0 * rp:
            bxc, bzc = sgn * hl, gh + rp
            dx, dz = x - bxc, zc - bzc
            d2 = dx * dx + dz * dz
            lim = rb + rp
            if d2 < lim * lim:
                d = math.sqrt(d2) or 1e-9
                nx, nz = dx / d, dz / d
                x, zc = bxc + nx * lim, bzc + nz * lim
                vn = vx * nx + vz * nz
                if vn < 0.0:
                    vx -= (1.0 + ep) * vn * nx
                    vz -= (1.0 + ep) * vn * nz
                hit = "crossbar"
        # nets: back, two sides, roof (thin walls, solid from both sides)
        x0, x1 = sorted((sgn * hl, sgn * (hl + gd)))
        en, kt = ps.ball_net_restitution, 1.0 - ps.ball_net_friction
        xb = sgn * (hl + gd)
        for wall in range(4):
            if wall == 0:  # back: plane x = xb
                qx, qy, qz = xb, min(max(y, -gw2), gw2), min(max(zc, 0.0), gh)
            elif wall == 1:
                qx, qy, qz = min(max(x, x0), x1), gw2, min(max(zc, 0.0), gh)
            elif wall == 2:
                qx, qy, qz = min(max(x, x0), x1), -gw2, min(max(zc, 0.0), gh)
            else:  # roof
                qx, qy, qz = min(max(x, x0), x1), min(max(y, -gw2), gw2), gh
            dx, dy, dz = x - qx, y - qy, zc - qz
            d2 = dx * dx + dy * dy + dz * dz
            if d2 >= rb * rb:
                continue
            d = math.sqrt(d2)
            if d < 1e-9:  # exactly on the net: push back the way the ball came
                sp = math.sqrt(vx * vx + vy * vy + vz * vz) or 1.0
                nx, ny, nz = -vx / sp, -vy / sp, -vz / sp
            else:
                nx, ny, nz = dx / d, dy / d, dz / d
            x, y, zc = qx + nx * rb, qy + ny * rb, qz + nz * rb
            vn = vx * nx + vy * ny + vz * nz
            if vn < 0.0:
                vx -= (1.0 + en) * vn * nx
                vy -= (1.0 + en) * vn * ny
                vz -= (1.0 + en) * vn * nz
            vn = vx * nx + vy * ny + vz * nz
            vx = vn * nx + kt * (vx - vn * nx)
            vy = vn * ny + kt * (vy - vn * ny)
            vz = vn * nz + kt * (vz - vn * nz)
        z = zc - rb
        if z < 0.0:
            z = 0.0
            if vz < 0.0:
                vz = 0.0
        if hit:
            if not self._post_contact:
                self._post_contact = True
                events.append(PhysicsEvent("post", t, side=int(sgn), x=x, y=y, info=hit))
        elif self._post_contact and self._clear_of_posts(x, y, zc):
            self._post_contact = False
        return x, y, z, vx, vy, vz

    def _clear_of_posts(self, x: float, y: float, zc: float) -> bool:
        """Whether the ball (centre x, y, zc) is 5 cm clear of every post and crossbar."""
        fd = self.field
        lim = self.ball.radius + fd.post_radius + 0.05
        if any(math.hypot(x - px, y - py) < lim for px, py in self._posts):
            return False
        if abs(y) > fd.goal_width / 2.0 + 2.0 * fd.post_radius + lim:
            return True
        bar = fd.goal_height + fd.post_radius
        return math.hypot(abs(x) - fd.half_length, zc - bar) >= lim

    def _lines(
        self, x0: float, y0: float, z0: float, x1: float, y1: float, z1: float, t: float, events: list[PhysicsEvent]
    ) -> None:
        """Goal and out events: once per full crossing of a goal line or touch line."""
        xc, yc = self._x_cross, self._y_cross
        if self._ball_out:
            hy = self.params.line_hysteresis
            if abs(x1) < xc - hy and abs(y1) < yc - hy:
                self._ball_out = False
            return
        ox, oy = abs(x1) > xc, abs(y1) > yc
        if not (ox or oy):
            return
        fx = (xc - abs(x0)) / (abs(x1) - abs(x0)) if ox and abs(x1) != abs(x0) else (0.0 if ox else 2.0)
        fy = (yc - abs(y0)) / (abs(y1) - abs(y0)) if oy and abs(y1) != abs(y0) else (0.0 if oy else 2.0)
        self._ball_out = True
        fd = self.field
        if fx <= fy:
            f = min(max(fx, 0.0), 1.0)
            cy, cz = y0 + f * (y1 - y0), z0 + f * (z1 - z0)
            side = 1 if x1 > 0.0 else -1
            cx = side * xc
            if abs(cy) < fd.goal_width / 2.0 and cz + 2.0 * self.ball.radius <= fd.goal_height + 0.02:
                events.append(PhysicsEvent("goal", t, robot=self.last_touch, side=side, x=cx, y=cy))
                log.info("goal on side %+d at y=%.2f", side, cy)
            else:
                events.append(PhysicsEvent("out", t, robot=self.last_touch, side=side, x=cx, y=cy, info="goal_line"))
        else:
            f = min(max(fy, 0.0), 1.0)
            cx = x0 + f * (x1 - x0)
            cy = math.copysign(yc, y1)
            events.append(PhysicsEvent("out", t, robot=self.last_touch, side=0, x=cx, y=cy, info="touch_line"))


def _circle_out_of_box(
    x: float, y: float, vx: float, vy: float, r: float, x0: float, x1: float, y0: float, y1: float, e: float
) -> tuple[float, float, float, float]:
    """Push a disc of radius r (centre x, y) out of the box [x0, x1] x [y0, y1]."""
    qx, qy = min(max(x, x0), x1), min(max(y, y0), y1)
    dx, dy = x - qx, y - qy
    d2 = dx * dx + dy * dy
    if d2 >= r * r:
        return x, y, vx, vy
    if d2 > 1e-18:
        d = math.sqrt(d2)
        nx, ny = dx / d, dy / d
        x, y = qx + nx * r, qy + ny * r
    else:  # centre inside: out through the nearest side
        pen = ((x - x0, -1.0, 0.0), (x1 - x, 1.0, 0.0), (y - y0, 0.0, -1.0), (y1 - y, 0.0, 1.0))
        _, nx, ny = min(pen)
        if nx:
            x = (x1 + r) if nx > 0 else (x0 - r)
        else:
            y = (y1 + r) if ny > 0 else (y0 - r)
    vn = vx * nx + vy * ny
    if vn < 0.0:
        vx -= (1.0 + e) * vn * nx
        vy -= (1.0 + e) * vn * ny
    return x, y, vx, vy


def _circle_out_of_circle(
    x: float, y: float, vx: float, vy: float, dmin: float, cx: float, cy: float, e: float
) -> tuple[float, float, float, float]:
    dx, dy = x - cx, y - cy
    d2 = dx * dx + dy * dy
    if d2 >= dmin * dmin:
        return x, y, vx, vy
    d = math.sqrt(d2) or 1e-9
    nx, ny = dx / d, dy / d
    x, y = cx + nx * dmin, cy + ny * dmin
    vn = vx * nx + vy * ny
    if vn < 0.0:
        vx -= (1.0 + e) * vn * nx
        vy -= (1.0 + e) * vn * ny
    return x, y, vx, vy


def benchmark_step(n_robots: int = 10, frames: int = 300, seed: int = 1) -> float:
    """CPU milliseconds per 1/30 s frame with `n_robots` driving about and the ball in play."""
    rng = np.random.default_rng(seed)
    ph = Physics(n_robots, rng=np.random.default_rng(seed))
    kin = ph.kin
    for i in range(n_robots):
        ph.place_robot(i, -7.0 + 1.5 * i, (-1.0) ** i * 2.0, 0.0)
    ph.place_ball(0.0, 0.0, vx=1.5, vy=0.7)
    cmds = []
    for i in range(n_robots):
        v = rng.uniform(-2.0, 2.0, size=2)
        cmds.append(RobotCommand(wheels=kin.inverse(float(v[0]), float(v[1]), float(rng.uniform(-2, 2)))))
    t0 = _time.process_time()
    for f in range(frames):
        if f % 30 == 0:
            for i in range(n_robots):
                ph.set_command(i, cmds[(i + f // 30) % n_robots])
        ph.step()
    return (_time.process_time() - t0) / frames * 1000.0


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO)
    log.info("%.3f ms CPU per frame with 10 robots", benchmark_step())

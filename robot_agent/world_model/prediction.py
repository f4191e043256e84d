"""Prediction to the time a decision takes effect (paper 4.3), shared by the world models.

- `own_motion`: the robot's pose and velocity `h` seconds ahead from the last commanded
  velocity, reached through a first-order lag of the drive whose translation changes by at
  most `max_accel` (an approximate motion model: the wheels' traction limits it, some 3.5
  m/s^2 in the simulator, where the lag alone would have the robot stop from 2 m/s within
  0.3 s), integrated in `steps` midpoint steps.
- `roll`: the ball's motion with constant rolling deceleration (it stops, it does not reverse).
- `predict_teammates`: the team-mates the coach relayed, carried on to the belief's time.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

TEAMMATE_MAX_PREDICTION_S = 0.5  # s: an older team-mate is carried on this far at most


def limit_change(vx: float, vy: float, tx: float, ty: float, dv_max: float) -> tuple[float, float]:
    """(vx, vy) moved towards (tx, ty), by at most `dv_max` (the vector's length)."""
    dx, dy = tx - vx, ty - vy
    d = math.hypot(dx, dy)
    if d > dv_max:
        dx, dy = dx * dv_max / d, dy * dv_max / d
    return vx + dx, vy + dy


def own_motion(
    x: float, y: float, phi: float, v: tuple[float, float, float], cmd: tuple[float, float, float], h: float, steps: int, lag_s: float,
    max_accel: float = math.inf,
) -> tuple[float, float, float, float, float, float]:
    """(x, y, phi, vx, vy, omega) after h seconds; v and cmd are robot-frame (vx, vy, omega),
    the returned velocity too; phi is not wrapped. The translation's change is at most
    `max_accel` (m/s^2)."""
    vx, vy, om = v
    cx, cy, cw = cmd
    if h <= 0.0:
        return x, y, phi, vx, vy, om
    dt = h / steps
    lag = math.exp(-dt / lag_s)
    dv_max = max_accel * dt
    for _ in range(steps):
        nvx, nvy = limit_change(vx, vy, cx + (vx - cx) * lag, cy + (vy - cy) * lag, dv_max)
        nom = cw + (om - cw) * lag
        mvx, mvy, mom = 0.5 * (vx + nvx), 0.5 * (vy + nvy), 0.5 * (om + nom)
        ph = phi + 0.5 * mom * dt
        c, s = math.cos(ph), math.sin(ph)
        x += (c * mvx - s * mvy) * dt
        y += (s * mvx + c * mvy) * dt
        phi += mom * dt
        vx, vy, om = nvx, nvy, nom
    return x, y, phi, vx, vy, om


def roll(x: float, y: float, vx: float, vy: float, dt: float, decel: float) -> tuple[float, float, float, float]:
    """Ball position and velocity after dt with constant rolling deceleration `decel` (m/s^2)."""
    sp = math.hypot(vx, vy)
    if sp < 1e-9 or dt <= 0.0:
        return x, y, vx, vy
    tau = min(dt, sp / decel) if decel > 0 else dt
    dist = sp * tau - 0.5 * decel * tau * tau
    ns = sp - decel * tau
    ux, uy = vx / sp, vy / sp
    return x + ux * dist, y + uy * dist, ux * ns, uy * ns


def predict_teammates(team: Any, number: int, time: float) -> tuple[Any, ...]:
    """The other robots of the team as the coach relayed them (`TeamInfo`), each carried on at
    its velocity to `time` from when it measured itself (its `age` when the message arrived,
    plus the time since), for `TEAMMATE_MAX_PREDICTION_S` at most; `age` then says how old
    the measurement is. A team-mate crossing the field at 1.5 m/s is 0.3-0.5 m from where the
    coach's news put it: the behaviour took the obstacle it sees there for an opponent in the
    way of the pass to it."""
    mates = team.teammates
    if not mates:
        return ()
    since = time - team.received_time if team.received_time is not None else 0.0
    out = []
    for m in mates:
        if m.number == number:
            continue
        old = max(m.age + since, 0.0)
        h = min(old, TEAMMATE_MAX_PREDICTION_S)
        out.append(dataclasses.replace(m, x=m.x + m.vx * h, y=m.y + m.vy * h, age=old) if h > 0.0 else m)
    return tuple(out)

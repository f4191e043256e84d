"""Prediction to the time a decision takes effect (paper 4.3), shared by the world models.

- `own_motion`: the robot's pose and velocity `h` seconds ahead from the last commanded
  velocity, reached through a first-order lag of the drive (an approximate motion model),
  integrated in `steps` midpoint steps.
- `roll`: the ball's motion with constant rolling deceleration (it stops, it does not reverse).
"""

from __future__ import annotations

import math


def own_motion(
    x: float, y: float, phi: float, v: tuple[float, float, float], cmd: tuple[float, float, float], h: float, steps: int, lag_s: float
) -> tuple[float, float, float, float, float, float]:
    """(x, y, phi, vx, vy, omega) after h seconds; v and cmd are robot-frame (vx, vy, omega),
    the returned velocity too; phi is not wrapped."""
    vx, vy, om = v
    cx, cy, cw = cmd
    if h <= 0.0:
        return x, y, phi, vx, vy, om
    dt = h / steps
    lag = math.exp(-dt / lag_s)
    for _ in range(steps):
        nvx, nvy, nom = cx + (vx - cx) * lag, cy + (vy - cy) * lag, cw + (om - cw) * lag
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

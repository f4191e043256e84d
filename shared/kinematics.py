"""Kinematic model of the three-wheel holonomic drive (paper 2.2, 3.1).

Wheel i sits at angle theta_i from the heading, at distance L from the centre; it drives along
d_i = (-sin theta_i, cos theta_i). Its surface speed for a robot-frame motion (vx, vy, omega) is

    u_i = -sin(theta_i) vx + cos(theta_i) vy + L omega,     wheel speed w_i = u_i / r.

`inverse` maps robot motion to wheel speeds, `forward` maps measured wheel speeds back.
"""

from __future__ import annotations

import numpy as np

from shared.geometry import ROBOT, RobotSpec


class HolonomicKinematics:
    def __init__(self, spec: RobotSpec = ROBOT) -> None:
        th = np.asarray(spec.wheel_angles, dtype=float)
        self.spec = spec
        # rows: wheels; columns: vx, vy, omega -> wheel angular speed (rad/s)
        self.matrix = np.stack([-np.sin(th), np.cos(th), np.full(3, spec.wheel_distance)], axis=1) / spec.wheel_radius
        self.inverse_matrix = np.linalg.inv(self.matrix)
        self.drive_dirs = np.stack([-np.sin(th), np.cos(th)], axis=1)  # (3, 2) robot frame
        self.positions = spec.wheel_distance * np.stack([np.cos(th), np.sin(th)], axis=1)
        # the same matrices as tuples of floats: 3-vectors are cheaper in plain Python than in
        # numpy, and these run every cycle of every robot
        self._m = tuple(tuple(float(v) for v in row) for row in self.matrix)
        self._mi = tuple(tuple(float(v) for v in row) for row in self.inverse_matrix)

    @staticmethod
    def _mul(m: tuple[tuple[float, ...], ...], a: float, b: float, c: float) -> tuple[float, float, float]:
        r0, r1, r2 = m
        return (r0[0] * a + r0[1] * b + r0[2] * c, r1[0] * a + r1[1] * b + r1[2] * c, r2[0] * a + r2[1] * b + r2[2] * c)

    def inverse(self, vx: float, vy: float, omega: float) -> tuple[float, float, float]:
        """Robot-frame velocity -> wheel angular speeds (rad/s)."""
        return self._mul(self._m, vx, vy, omega)

    def forward(self, w: tuple[float, float, float] | np.ndarray) -> tuple[float, float, float]:
        """Wheel angular speeds (rad/s) -> robot-frame velocity (vx, vy, omega)."""
        return self._mul(self._mi, float(w[0]), float(w[1]), float(w[2]))

    def limit(self, vx: float, vy: float, omega: float, max_wheel_speed: float) -> tuple[float, float, float]:
        """Scale a motion down uniformly so that no wheel exceeds `max_wheel_speed`."""
        m = max(abs(w) for w in self._mul(self._m, vx, vy, omega))
        if m <= max_wheel_speed or m == 0.0:
            return vx, vy, omega
        s = max_wheel_speed / m
        return vx * s, vy * s, omega * s


KINEMATICS = HolonomicKinematics()

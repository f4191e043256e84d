"""Where robots stand when a person puts them on the field: the start of each half, in the team
frame (own goal at x = -9). The simulator places robots here and each robot is told the same
pose by its configuration, as a human would place a real robot on a marked spot."""

from __future__ import annotations

import math

from shared.geometry import FIELD, FieldGeometry

# Team frame positions for up to 6 robots: number 1 is the goalkeeper by convention.
_START = [
    (-FIELD.half_length + 0.5, 0.0),
    (-1.5, 0.0),
    (-4.0, 2.5),
    (-4.0, -2.5),
    (-6.5, 0.0),
    (-3.0, 4.5),
]


def start_pose(number: int, field: FieldGeometry = FIELD) -> tuple[float, float, float]:
    """Start pose (x, y, phi) of robot `number` (1-based), facing the opponent goal."""
    if number < 1:
        raise ValueError("robot numbers start at 1")
    if number <= len(_START):
        x, y = _START[number - 1]
    else:  # more robots than spots: a row along the half-way line of the own half
        k = number - len(_START)
        x, y = -2.0, -field.half_width + 1.0 + 1.2 * k
    return (x, y, 0.0 if x > -field.half_length + 1.0 else 0.0 * math.pi)

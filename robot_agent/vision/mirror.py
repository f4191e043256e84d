"""The geometric model of the catadioptric (omnidirectional) camera (paper 4.1): a camera looking
up into a curved mirror, seen as one viewpoint at `height` above the floor.

A pixel (u, v) of the 640 x 480 image has polar coordinates about the mirror centre (cx, cy):
radius rho and image angle. The robot-frame azimuth (x forward, y left, counter-clockwise) is

    alpha = atan2(-(u - cx), -(v - cy)) + theta0          (forward is up in the image)

and the ground distance of the floor point that the pixel sees is a rational function of rho,

    d(rho) = a rho / (rho_h - rho),      rho < rho_h      (the horizon is at rho_h)

which is what a hyperbolic mirror gives to a good approximation: linear near the centre,
compressed towards the rim, so that the resolution on the floor falls with distance (about 1.6 cm
a pixel at 1 m, 10 cm a pixel at 5 m with the shipped mirror). A viewing ray of radius rho leaves
the viewpoint at the angle beta(rho) = atan(d(rho) / height) from the vertical; a point at
horizontal distance D and height z is seen at rho with d(rho) = D height / (height - z).

The five parameters (cx, cy, theta0, a, rho_h) are what `tribots calibrate` estimates from
images of markers at known places (`robot_agent.vision.calibration`); the vision uses the
calibrated model, the camera driver renders with the true mirror of the robot.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from shared.geometry import ROBOT

WIDTH, HEIGHT = 640, 480


@dataclass(frozen=True)
class MirrorModel:
    cx: float = 320.0  # mirror centre in the image, px
    cy: float = 240.0
    theta0: float = 0.0  # rotation of the mirror mount, rad
    a: float = 1.715  # m: scale of the distance function
    rho_h: float = 268.6  # px: the horizon's image radius
    rho_max: float = 236.0  # px: the rim of the mirror (nothing beyond)
    rho_min: float = 30.0  # px: the robot's own body and the camera's reflection inside this
    height: float = ROBOT.camera_height  # m: viewpoint above the floor

    # -- radial mapping ----------------------------------------------------------------------
    def distance(self, rho: np.ndarray | float) -> np.ndarray | float:
        """Ground distance seen at image radius rho (inf at and beyond the horizon)."""
        if isinstance(rho, (float, int)):  # one value: plain arithmetic, ten times cheaper
            return self.a * rho / (self.rho_h - rho) if rho < self.rho_h else math.inf
        r = np.asarray(rho, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(r < self.rho_h, self.a * r / (self.rho_h - r), np.inf)
        return float(d) if np.ndim(rho) == 0 else d

    def radius(self, distance: np.ndarray | float) -> np.ndarray | float:
        """Image radius of a floor point at the given ground distance (the inverse of `distance`)."""
        if isinstance(distance, (float, int)):
            return self.rho_h * distance / (self.a + distance)
        d = np.asarray(distance, dtype=float)
        r = self.rho_h * d / (self.a + d)
        return float(r) if np.ndim(distance) == 0 else r

    def radius_of(self, distance: float, z: float) -> float:
        """Image radius of a point at horizontal distance `distance` and height z (< height)."""
        return float(self.radius(distance * self.height / max(self.height - z, 1e-6)))

    def metres_per_pixel(self, rho: float) -> float:
        """Radial ground resolution at image radius rho: d d / d rho."""
        return self.a * self.rho_h / (self.rho_h - rho) ** 2

    @property
    def max_distance(self) -> float:
        return float(self.distance(self.rho_max))

    # -- pixels <-> robot frame ----------------------------------------------------------------
    def pixel(self, x: np.ndarray | float, y: np.ndarray | float, z: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Image coordinates (u, v) of robot-frame points (x forward, y left, z up), z < height."""
        x, y, z = np.asarray(x, float), np.asarray(y, float), np.asarray(z, float)
        dist = np.hypot(x, y)
        rho = self.radius(dist * self.height / np.maximum(self.height - z, 1e-6))
        img = np.arctan2(y, x) - self.theta0
        return self.cx - rho * np.sin(img), self.cy - rho * np.cos(img)

    def ground(self, u: np.ndarray | float, v: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Robot-frame floor point (x, y) seen at pixel (u, v) (inf beyond the horizon)."""
        du, dv = np.asarray(u, float) - self.cx, np.asarray(v, float) - self.cy
        rho = np.hypot(du, dv)
        alpha = np.arctan2(-du, -dv) + self.theta0
        d = self.distance(rho)
        return d * np.cos(alpha), d * np.sin(alpha)

    def azimuth(self, u: np.ndarray | float, v: np.ndarray | float) -> np.ndarray:
        return np.arctan2(-(np.asarray(u, float) - self.cx), -(np.asarray(v, float) - self.cy)) + self.theta0

    def ray_pixels(self, alpha: float, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels along the radial scan line of robot-frame azimuth alpha at radii rho."""
        img = alpha - self.theta0
        return self.cx - rho * math.sin(img), self.cy - rho * math.cos(img)

    # -- files ---------------------------------------------------------------------------------
    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1)

    @staticmethod
    def load(path: str | Path) -> "MirrorModel":
        d = json.loads(Path(path).read_text())
        known = set(MirrorModel.__dataclass_fields__)
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"{path}: unknown mirror parameters {sorted(unknown)}")
        return MirrorModel(**{k: float(v) for k, v in d.items()})


# The mirror the simulated robots really carry: mounted a little off centre and turned, with a
# scale that differs from the nominal one; the vision knows it only through calibration.
TRUE_MIRROR = MirrorModel(cx=323.4, cy=237.1, theta0=math.radians(1.5), a=1.742, rho_h=270.3)

# What the vision assumes before any calibration: the nominal design values.
NOMINAL_MIRROR = MirrorModel()

CALIBRATION_FILE = Path(__file__).with_name("mirror_calibration.json")


def calibrated_mirror() -> MirrorModel:
    """The shipped calibration (written by `tribots calibrate`), or the nominal mirror."""
    if CALIBRATION_FILE.exists():
        return MirrorModel.load(CALIBRATION_FILE)
    return NOMINAL_MIRROR

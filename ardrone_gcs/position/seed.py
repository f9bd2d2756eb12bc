"""The seed's position calculator (thesis 4.2), kept as it was designed, for comparison.

With a tag: the tag nearest the picture centre, its centre pixel's angles alpha, beta, the
distances ``Hd = c tan(alpha + roll)``, ``Vd = c tan(beta + pitch)``, rotated by the tag's
angle mu on the picture (black circle -> top-right circle); yaw = -mu. Without a tag: the
odometry since the last fix, rotated by the "AxisDifference". It uses the latest navdata, not
that of the capture, and corrects neither the odometry scale nor the yaw drift between tags.

Signs in our frames (position/camera.py): alpha is the angle right of the optical axis, beta
above it (toward the nose); the seed's roll is positive left side down, so with the drone's
phi (right side down) ``Hd = c tan(alpha - phi)``; pitch theta < 0 (nose down) makes the camera
look backward: ``Vd = c tan(beta + theta)``. mu is measured on the picture with its y axis
down (clockwise on screen), so the drone's clockwise heading is -mu as the seed says.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from ardrone_gcs.position import camera
from ardrone_gcs.position.odometry import NavSample, Odometer, sample_from_navdata
from ardrone_gcs.position.tagfix import SightingLike, wrap_deg


def seed_offset(u: float, v: float, altitude_mm: float, roll_deg: float, pitch_deg: float) -> tuple[float, float]:
    """The seed's (Hd, Vd): floor offset (right, forward) in mm of pixel (u, v) (small angles)."""
    alpha = math.atan((u - camera.CX) / camera.FX)
    beta = math.atan((camera.CY - v) / camera.FY)
    hd = altitude_mm * math.tan(alpha - math.radians(roll_deg))
    vd = altitude_mm * math.tan(beta + math.radians(pitch_deg))
    return hd, vd


def seed_mu_deg(black: tuple[float, float], top_right: tuple[float, float]) -> float:
    """The seed's mu: angle of the line black -> top-right circle on the picture (y down)."""
    return math.degrees(math.atan2(top_right[1] - black[1], top_right[0] - black[0]))


def seed_rotate(hd: float, vd: float, mu_deg: float) -> tuple[float, float]:
    """The seed's DeltaX, DeltaY: (Hd, Vd) turned by mu into the tag frame."""
    r = math.hypot(hd, vd)
    angle = math.atan2(vd, hd) + math.radians(mu_deg)
    return r * math.cos(angle), r * math.sin(angle)


class SeedPositionCalculator:
    """Seed 4.2.1 and 4.2.2: a tag fix replaces the position; between tags, rotated odometry."""

    def __init__(self, table: Mapping[int, tuple[float, float]] | Any) -> None:
        self.tags: Mapping[int, tuple[float, float]] = getattr(table, "tags", table)
        self.odometer = Odometer()
        self.last: NavSample | None = None
        self.x = 0.0
        self.y = 0.0
        self.yaw_deg = 0.0
        self._fix: tuple[float, float, float, float, float, float] | None = None  # X, Y, yaw, ox, oy, psi

    @property
    def anchored(self) -> bool:
        """True once a tag fix was made (before, x, y, yaw are the raw odometry)."""
        return self._fix is not None

    def on_navdata(self, nav: Any, now: float) -> None:
        """Integrate the drone's odometry and, after a first fix, move the estimate with it."""
        sample = sample_from_navdata(nav, now)
        if sample is not None:
            self.on_sample(sample)

    def on_sample(self, sample: NavSample) -> None:
        """One navdata sample (the unit of ``on_navdata``)."""
        self.odometer.update(sample)
        self.last = sample
        if self._fix is None:
            self.x, self.y, self.yaw_deg = self.odometer.x, self.odometer.y, sample.psi_deg
            return
        tag_x, tag_y, yaw0, ox0, oy0, psi0 = self._fix
        dx, dy = self.odometer.x - ox0, self.odometer.y - oy0
        axis_difference = yaw0 - psi0
        r = math.hypot(dx, dy)
        angle = math.atan2(dy, dx) - math.radians(axis_difference)
        self.x = tag_x + r * math.cos(angle)
        self.y = tag_y + r * math.sin(angle)
        self.yaw_deg = wrap_deg(sample.psi_deg - psi0 + yaw0)

    def on_sightings(self, sightings: Sequence[SightingLike], nav_at_capture: Any | None = None,
                     t_capture: float | None = None, now: float | None = None) -> bool:
        """Fix on the known tag nearest the picture centre, with the *latest* navdata (as the seed)."""
        del nav_at_capture, t_capture, now
        known = [s for s in sightings if int(s.value) in self.tags and len(s.circles) == 4]
        if not known or self.last is None or self.last.altitude_mm <= 0:
            return False
        s = min(known, key=lambda k: math.hypot(k.center[0] - camera.CX, k.center[1] - camera.CY))
        nav = self.last
        hd, vd = seed_offset(s.center[0], s.center[1], nav.altitude_mm, nav.phi_deg, nav.theta_deg)
        mu = seed_mu_deg(s.circles[0], s.circles[1])
        delta_x, delta_y = seed_rotate(hd, vd, mu)
        tag_x, tag_y = self.tags[int(s.value)]
        self.x, self.y, self.yaw_deg = tag_x - delta_x, tag_y - delta_y, wrap_deg(-mu)
        self._fix = (self.x, self.y, self.yaw_deg, self.odometer.x, self.odometer.y, nav.psi_deg)
        return True

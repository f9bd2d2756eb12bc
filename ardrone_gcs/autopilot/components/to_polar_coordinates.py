"""To Polar Coordinates: each difference vector as a distance and a bearing (clockwise from +Y)."""

from __future__ import annotations

import math

from ardrone_gcs.autopilot.datatypes import Differences, Polar, PolarDifferences, Vector
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


def to_polar(v: Vector) -> Polar:
    """Horizontal module and bearing in degrees, 0 = +Y, 90 = +X, in (-180, 180]."""
    angle = math.degrees(math.atan2(v.dx, v.dy))
    if angle <= -180.0:
        angle += 360.0
    return Polar(module=math.hypot(v.dx, v.dy), angle=angle, dz=v.dz)


class ToPolarCoordinates(Context):
    """Pure conversion, published on every activation."""

    spec_name = "ToPolarCoordinates"

    def on_cartesian_difference(self, diff: Differences, discover: Discover) -> PolarDifferences:
        return PolarDifferences(
            current=to_polar(diff.to_current),
            next=to_polar(diff.to_next),
            current_valid=diff.current_valid,
            next_valid=diff.next_valid,
            hold=diff.hold,
        )

"""Angle Difference: each destination's bearing relative to the drone's nose (psi)."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import Polar, PolarDifferences, Relative, RelativeDifferences
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


def wrap_deg(angle: float) -> float:
    """The same angle in (-180, 180]."""
    a = (angle + 180.0) % 360.0 - 180.0
    return 180.0 if a == -180.0 else a


def relative(p: Polar, psi_deg: float) -> Relative:
    """Distance and ``bearing - psi`` wrapped: + = the destination is to the right (turn clockwise)."""
    return Relative(distance=p.module, angle=wrap_deg(p.angle - psi_deg), dz=p.dz)


class AngleDifference(Context):
    """Activated by the polar differences; pulls the heading."""

    spec_name = "AngleDifference"

    def on_to_polar_coordinates(self, polar: PolarDifferences, discover: Discover) -> RelativeDifferences:
        psi = discover.source("psi", "Drone")
        return RelativeDifferences(
            current=relative(polar.current, psi),
            next=relative(polar.next, psi),
            current_valid=polar.current_valid,
            next_valid=polar.next_valid,
            hold=polar.hold,
        )

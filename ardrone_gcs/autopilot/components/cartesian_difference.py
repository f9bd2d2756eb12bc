"""Cartesian Difference: world-frame vectors from the drone to the current and next destinations."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import Destination, Differences, Position, Vector
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


def difference(pos: Position, dest: Destination) -> Vector:
    """``dest - pos``; dz is 0 when the destination has no height."""
    dz = dest.z - pos.z if dest.has_z else 0.0
    return Vector(dest.x - pos.x, dest.y - pos.y, dz)


def differences(pos: Position, current: Destination, nxt: Destination,
                current_valid: bool, next_valid: bool) -> Differences:
    """Both difference vectors; an invalid destination gives a zero vector and False."""
    return Differences(
        to_current=difference(pos, current) if current_valid else Vector(),
        to_next=difference(pos, nxt) if next_valid else Vector(),
        current_valid=current_valid,
        next_valid=next_valid,
        hold=current.hold if current_valid else 0.0,
    )


class CartesianDifference(Context):
    """Activated by every position; pulls the route (validity travels in the value)."""

    spec_name = "CartesianDifference"

    def on_xyz_from_drone(self, xyz: Position, discover: Discover) -> Differences:
        return differences(
            xyz,
            discover.source("currDest", "FlightRoute"),
            discover.source("nextDest", "FlightRoute"),
            discover.source("validCD", "FlightRoute"),
            discover.source("validND", "FlightRoute"),
        )

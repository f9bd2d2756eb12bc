"""Helpers of the vision tests: the 64-tag grid, the in-flight video path, true rotations."""

from __future__ import annotations

import math

import numpy as np

from ardrone_gcs.position.camera import CameraPose, floor_to_pixel

GRID_SPACING = 500.0
#: all 64 values on an 8x8 grid at 500 mm, value v at column v % 8, row v // 8
ALL_TAGS = {v: ((v % 8) * GRID_SPACING, (v // 8) * GRID_SPACING) for v in range(64)}


def as_in_flight(bgr: np.ndarray, frame: int = 1) -> np.ndarray:
    """The picture after the drone's UVLC encoder and the ground station's decoder."""
    from ardrone_gcs.protocol import uvlc

    return uvlc.to_bgr(uvlc.decode_picture(uvlc.encode_bgr(bgr, frame)))


def true_rotation(x: float, y: float, pose: CameraPose) -> float:
    """Clockwise angle on the picture from 'up' to the tag's +Y axis at floor point (x, y)."""
    u0, v0 = floor_to_pixel(x, y - 50, pose)
    u1, v1 = floor_to_pixel(x, y + 50, pose)
    return math.degrees(math.atan2(u1 - u0, -(v1 - v0)))


def angle_diff(a: float, b: float) -> float:
    """|a - b| in degrees, wrapped to 0..180."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def random_pose(rng: np.random.Generator, x: float, y: float, altitude: float,
                max_tilt: float = 12.0, reach: float = 0.3) -> CameraPose:
    """A pose at ``altitude`` near (x, y): any heading, tilt up to ``max_tilt`` in any direction."""
    tilt = rng.uniform(0, max_tilt)
    az = rng.uniform(0, 2 * math.pi)
    return CameraPose(x + rng.uniform(-reach, reach) * altitude, y + rng.uniform(-reach, reach) * altitude,
                      altitude, rng.uniform(-180, 180), tilt * math.cos(az), tilt * math.sin(az))
